"""One run of a campaign: the dispersed scenario of run K, flown in-process, as one result row.

Each run is flown twice: with the campaign's errors (the onboard model and the navigation), and as
the same dispersed truth flown without them (:func:`without_errors`), whose TOF is the reference of
the run's TOF ratio (the campaign's time goal, judged per run).

The flight is :func:`edt_tools.flight.engine.fly` (the one in-process engine), so ``edt simulate
--run K --seed S`` and a campaign's worker fly run K alike, to the bit.
"""

import math
import time
from typing import Any

import numpy as np

from edt_tools.flight.result import main_and_landing_s
from edt_tools.inputs.dispersions import GOALS, dispersed_data, within_goals
from edt_tools.inputs.limits import printable
from edt_tools.inputs.scenario import Scenario, scenario_from_dict

INPUT_COLUMNS = ("a_km", "e", "i_deg", "raan_deg", "argp_deg", "nu_deg", "tether_length_km",
                 "tether_resistance_ohm", "mass_kg", "epoch_shift_h", "onboard_igrf_degree")
LIBRATION_INPUT_COLUMNS = ("libration_pitch_deg", "libration_roll_deg", "libration_pitch_rate_deg_s",
                           "libration_roll_rate_deg_s", "tip_mass_kg", "tether_mass_kg")
"""The librating truth's drawn initial attitude and masses (NaN for a rigid tether)."""
LIBRATION_COLUMNS = ("max_abs_pitch_deg", "max_abs_roll_deg", "withheld_share", "inside_envelope")
"""The librating truth's largest |pitch| and |roll| over the transfer, the share of the law's
current the shaping withheld, 1 if the libration stayed inside the envelope (NaN: rigid tether)."""
POWER_COLUMNS = ("max_power_w", "power_at_limit_share", "power_above_limit_steps")
"""The truth's supply figures of a run: its maximum P [W], the share of steps flown at the limit,
the steps above it (the truth forbids them)."""
ERROR_NAMES = tuple(GOALS)
"""The error columns: ``err_<name>`` on the truth, ``est_err_<name>`` as the software estimates."""


ERROR_SOURCES = ("onboard", "navigation")
"""The keys of a scenario mapping that make the flight software differ from the truth."""


def without_errors(data: dict) -> dict:
    """The scenario mapping flown without errors: the flight software's model is the truth (no
    ``onboard:``) and it sees the true state (no ``navigation:``); no dispersion."""
    return {key: value for key, value in data.items() if key not in (*ERROR_SOURCES, "dispersions")}


def rigid(data: dict) -> dict:
    """The scenario mapping with the rigid tether: no ``environment.libration``, no envelope, no
    mass distribution; the rest (errors included) as given."""
    out = {key: value for key, value in data.items() if key not in ("libration", "dispersions")}
    if isinstance(out.get("environment"), dict):
        out["environment"] = {k: v for k, v in out["environment"].items() if k != "libration"}
    if isinstance(out.get("vehicle"), dict):
        out["vehicle"] = {k: v for k, v in out["vehicle"].items()
                          if k not in ("tip_mass_kg", "tether_mass_kg")}
    if isinstance(out.get("navigation"), dict):
        out["navigation"] = {k: v for k, v in out["navigation"].items() if not k.startswith("libration_")}
    return out


def run_data(data: dict, default_name: str, seed: int, run: int) -> tuple[dict, dict]:
    """(run ``run``'s dispersed scenario mapping, its drawn inputs) of the nominal mapping ``data``."""
    nominal = scenario_from_dict(data, default_name)
    if nominal.dispersions is None:
        raise ValueError("--run: the scenario has no dispersions block")
    return dispersed_data(data, nominal, nominal.dispersions, seed, run)


def run_scenario(data: dict, default_name: str, seed: int, run: int) -> tuple[Scenario, dict]:
    """(run ``run``'s dispersed Scenario, its drawn inputs) of the nominal mapping ``data``."""
    dispersed, inputs = run_data(data, default_name, seed, run)
    return scenario_from_dict(dispersed, default_name), inputs


def _errors_deg(errors: Any) -> dict[str, float]:
    """[a, e, i, Omega, omega] (rad) as the named errors (deg)."""
    a, e, i, raan, argp = (float(x) for x in np.asarray(errors, dtype=float)[:5])
    return {"a_km": a, "e": e, "i_deg": math.degrees(i), "raan_deg": math.degrees(raan),
            "argp_deg": math.degrees(argp)}


def empty_row(run: int, seed: int) -> dict:
    """A row with every measured value missing (a run that failed before it flew)."""
    row: dict[str, Any] = {"run": run, "seed": seed}
    row.update(dict.fromkeys(INPUT_COLUMNS, math.nan))
    row.update(dict.fromkeys(LIBRATION_INPUT_COLUMNS, math.nan))
    row.update(dict.fromkeys(LIBRATION_COLUMNS, math.nan))
    row["tof_h"] = math.nan
    row["main_segments_h"] = math.nan
    row["landing_h"] = math.nan
    row["tof_free_h"] = math.nan
    row["tof_ratio"] = math.nan
    row.update(dict.fromkeys(POWER_COLUMNS, math.nan))
    row.update({f"err_{k}": math.nan for k in ERROR_NAMES})
    row.update({f"est_err_{k}": math.nan for k in ERROR_NAMES})
    row.update({"converged": False, "succeeded": False, "trims": 0, "wall_s": 0.0, "error": "",
                "missed": ""})
    return row


def run_row(data: dict, default_name: str, seed: int, run: int, control_period_s: float | None) -> dict:
    """Fly run ``run`` and return its row; a failure is a row (``error`` says why), never raised."""
    from edt_tools.flight.engine import fly

    wall0 = time.perf_counter()
    row = empty_row(run, seed)
    try:
        dispersed, inputs = run_data(data, default_name, seed, run)
        scenario = scenario_from_dict(dispersed, default_name)
        row.update({k: float(v) for k, v in inputs.items()})
        result = fly(scenario, control_period_s=control_period_s)
        row["tof_h"] = result.flight_time_s / 3600.0
        main_s, landing_s = main_and_landing_s(result.laws, result.flight_time_s)
        row["main_segments_h"], row["landing_h"] = main_s / 3600.0, landing_s / 3600.0
        if scenario.libration is not None:  # the reference: the same truth with the rigid tether
            free = fly(scenario_from_dict(rigid(dispersed), default_name), control_period_s=control_period_s)
            row["tof_free_h"] = free.flight_time_s / 3600.0
        elif any(key in dispersed for key in ERROR_SOURCES):
            free = fly(scenario_from_dict(without_errors(dispersed), default_name),
                       control_period_s=control_period_s)
            row["tof_free_h"] = free.flight_time_s / 3600.0
        else:  # the run is its own truth without errors
            row["tof_free_h"] = row["tof_h"]
        row["tof_ratio"] = row["tof_h"] / row["tof_free_h"]
        power = getattr(result, "power", None)  # the truth's supply (a realistic plant)
        if power is not None and power.samples:
            figures = power.json()
            row.update({"max_power_w": figures["max_power_W"],
                        "power_at_limit_share": figures["at_limit_share"],
                        "power_above_limit_steps": float(figures["above_limit_steps"])})
        errors = _errors_deg(result.errors)
        row.update({f"err_{k}": v for k, v in errors.items()})
        estimated = getattr(result, "estimated_errors", None)  # onboard estimation, when flown
        if estimated is not None:
            row.update({f"est_err_{k}": v for k, v in _errors_deg(estimated).items()})
        row["trims"] = sum(1 for law in result.laws if law.kind == "trim")
        stopped = getattr(result, "stopped", "")
        # converged: the flight ended on its own and its terminal phase (if flown) believed itself
        # within the goals; succeeded: it did not miss by its own judgement (``missed``) and the
        # truth is within them
        terminal = getattr(result, "navigation", {}) or {}
        row["converged"] = not result.missed and bool(terminal.get("converged", True))
        row["missed"] = result.missed
        row["error"] = stopped
        goals = scenario.dispersions.goals if scenario.dispersions is not None else GOALS
        row["succeeded"] = bool(not result.missed and within_goals(errors, goals, scenario.free))
        if result.libration is not None:
            lib = result.libration
            row.update({key: lib[key] for key in ("max_abs_pitch_deg", "max_abs_roll_deg", "withheld_share")})
            if lib["inside_envelope"] is not None:
                row["inside_envelope"] = float(lib["inside_envelope"])
                row["succeeded"] = row["succeeded"] and bool(lib["inside_envelope"])
    except Exception as err:  # a failed run is a row of the campaign, never its crash
        row["error"] = printable(f"{type(err).__name__}: {err}")
    row["wall_s"] = time.perf_counter() - wall0
    return row
