"""Result formatting shared by ``edt plan``, ``edt simulate`` and ``edt transfer``: JSON and tables.

JSON conventions: lengths in km, angles in degrees, times in s; errors are final minus target with
angles wrapped to (-180, 180].
"""

import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
from edt_core.guidance.request import GuidanceOptions, LawKind
from edt_core.guidance.target import Target

from edt_tools.inputs.scenario import Scenario


def elements_json(elements: np.ndarray, with_nu: bool = True) -> dict[str, float]:
    """[a, e, i, Omega, omega(, nu)] (rad) -> the JSON element object (deg)."""
    out = {"a_km": float(elements[0]), "e": float(elements[1]),
           "i_deg": math.degrees(elements[2]), "raan_deg": math.degrees(elements[3]),
           "argp_deg": math.degrees(elements[4])}
    if with_nu:
        out["nu_deg"] = math.degrees(elements[5])
    return out


def errors_json(errors: np.ndarray) -> dict[str, float]:
    """[a, e, i, Omega, omega] errors (rad) -> JSON, in the issue's key order."""
    return {"a_km": float(errors[0]), "e": float(errors[1]), "argp_deg": math.degrees(errors[4]),
            "i_deg": math.degrees(errors[2]), "raan_deg": math.degrees(errors[3])}


def overdrive_json(overdrive: float) -> float | str:
    """K for JSON: the number, or the string "inf" for the sign law (JSON has no infinity)."""
    return "inf" if math.isinf(overdrive) else float(overdrive)


def guidance_json(options: GuidanceOptions) -> dict[str, Any]:
    """The guidance mode and overdrive of a result."""
    out = {"guidance": options.mode, "overdrive": overdrive_json(options.overdrive)}
    if options.law != LawKind.EQ11:  # the paper's law: the output of the paper's flights
        out["law"] = options.law
    return out


def base_json(scenario: Scenario, segments: int, control_period_s: float | None) -> dict[str, Any]:
    return {"scenario": scenario.name, "segments": segments, "control_period_s": control_period_s,
            "initial": elements_json(scenario.initial),
            "target": elements_json(target_with_nu(scenario.target), with_nu=False),
            "target_epoch_utc": scenario.target_epoch_utc or scenario.environment.epoch_utc,
            "change_from": scenario.change_from}


def target_with_nu(target: Target) -> np.ndarray:
    return np.append(target.elements, 0.0)


class OutputError(RuntimeError):
    """A result that could not be written (the path was checked before the work: a full disk)."""


def write_json(data: dict[str, Any], destination: str) -> None:
    """Write to a file, or to stdout for ``-``; OutputError naming ``--json`` if it fails."""
    text = json.dumps(data, indent=2)
    if destination == "-":
        sys.stdout.write(text + "\n")
        return
    try:
        Path(destination).write_text(text + "\n")
    except OSError as err:
        raise OutputError(f"--json: cannot write {destination}: {err.strerror}") from None


def hours_minutes(seconds: float) -> str:
    minutes = seconds / 60.0
    return f"{int(minutes // 60)} h {minutes % 60:04.1f} min"


def law_table(x_a: list[float]) -> str:
    names = ("X1 (DC)", "X2 cos(nu)", "X3 sin(nu)", "X4 cos 2u", "X5 sin 2u")
    return "\n".join(f"  {n:<11} {x:+9.4f} A" for n, x in zip(names, x_a, strict=False))


def result_table(data: dict[str, Any]) -> str:
    """Human-readable summary of a simulate/transfer JSON result."""
    lines = [f"scenario {data['scenario']}: {data['segments']} segment(s), "
             + ("continuous current" if data["control_period_s"] is None
                else f"control period {data['control_period_s']:g} s")]
    lines.append(f"{'element':<10}{'initial':>14}{'target':>14}{'final':>14}{'error':>14}")
    for key, fmt in (("a_km", "{:14.4f}"), ("e", "{:14.6f}"), ("i_deg", "{:14.5f}"),
                     ("raan_deg", "{:14.5f}"), ("argp_deg", "{:14.4f}")):
        lines.append(f"{key:<10}" + fmt.format(data["initial"][key]) + fmt.format(data["target"][key])
                     + fmt.format(data["final"][key]) + fmt.format(data["error"][key]))
    lines.append(f"flight time {hours_minutes(data['tof_s'])}   max |I| {data['max_abs_current_A']:.4f} A"
                 f"   wall {data['wall_s']:.3f} s")
    if "guidance" in data:
        energy = data.get("ohmic_energy_A2s")
        lines.append(f"guidance {data['guidance']}, overdrive {data['overdrive']}"
                     + ("" if energy is None else f"   integral I^2 dt {energy:.4g} A^2 s"))
    return "\n".join(lines)
