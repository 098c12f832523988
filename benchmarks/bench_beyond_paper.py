"""Beyond the paper (issue 6): the precise guidance mode and the overdrive current law, measured.

For each of the paper's three cases: the paper's published TOF and 5-segment errors, this
project's ``paper`` mode (5 segments), ``precise``, ``precise`` with overdrive K = 2 and with the
sign law (K = inf): flight time, final osculating errors, max |I| and the integral of I^2 dt (the
ohmic energy per ohm of tether); the planned TOF of ``edt plan`` for K = 1, 2, inf; and, at the 12
start phases nu0 = 0, 30, ..., 330 deg, the worst-case errors of the precise mode in continuous
mode and in sampled mode (the graph's algorithm, identical step for step) at 10, 30 and 60 s
control periods, as a fraction of the goal. With ``--graph`` it also flies orbit raising through
the ROS 2 graph (``edt transfer``) at 10 and 60 s and reports its wall time and errors.

Run: ``python benchmarks/bench_beyond_paper.py`` (writes ``docs/results_beyond_paper.md``;
``--quick`` uses 4 phases, ``--output -`` prints only).
"""

import argparse
import dataclasses
import math
import sys
import time
from pathlib import Path

import numpy as np
from edt_core.guidance.paper.segments import SegmentSchedule
from edt_tools.flight.engine import FlightResult, fly
from edt_tools.inputs.scenario import Scenario, load_scenario

CASES = ("orbit_raising", "inclination_change", "landsat")
DEG = 180.0 / math.pi
TO_PRINTED = np.array([1.0, 1.0, DEG, DEG, DEG])  # element_errors order [a, e, i, Omega, omega]
GOAL = np.array([0.01, 1e-6, 1e-4, 1e-4, 0.01])
# Published (Tragesser & San 2003): one-segment TOF (Eqs. 19, 23, 28) and 5-segment errors
# (Eqs. 21, 25, 29) in the paper's order (a km, e, omega deg, i deg, Omega deg).
PUBLISHED = {
    "orbit_raising": ("58 h 10 min", (-0.24, 0.0, 0.05, 0.0005, -0.0004)),
    "inclination_change": ("803 h 32 min", (0.54, 0.0, -0.16, 0.02, 0.0003)),
    "landsat": ("825 h 02 min", (0.28, 0.0, 1.2, -0.002, -0.003)),
}
ROOT = Path(__file__).resolve().parents[1]


def goal(name: str) -> np.ndarray:
    out = GOAL.copy()
    if name == "landsat":
        out[4] = 0.05
    return out


def variant(name: str, mode: str, overdrive: float = 1.0, nu0_deg: float | None = None) -> Scenario:
    sc = load_scenario(name)
    sc = dataclasses.replace(sc, options=dataclasses.replace(sc.options, mode=mode,
                                                             overdrive=overdrive))
    if nu0_deg is not None:
        initial = sc.initial.copy()
        initial[5] = math.radians(nu0_deg)
        sc = dataclasses.replace(sc, initial=initial)
    return sc


def planned_tof_s(sc: Scenario) -> float:
    veh = sc.vehicle
    schedule = SegmentSchedule(sc.target, sc.segments, veh.current_limit_a, veh.mass_kg,
                               veh.tether_length_km, sc.options)
    return schedule.update(0, sc.initial).solution.tof_s


def hm(seconds: float) -> str:
    minutes = seconds / 60.0
    return f"{int(minutes // 60)} h {minutes % 60:02.0f} min"


def errors_paper_order(result: FlightResult) -> list[float]:
    e = result.errors * TO_PRINTED
    return [e[0], e[1], e[4], e[2], e[3]]


def fmt_errors(values) -> str:
    a, e, w, i, o = values
    return f"{a:+.4f} | {e:+.1e} | {w:+.4f} | {i:+.6f} | {o:+.6f}"


def case_table(name: str, lines: list[str]) -> dict:
    tof_text, published = PUBLISHED[name]
    flights = {"paper mode, 5 segments": fly(variant(name, "paper"))}
    for label, k in (("precise", 1.0), ("precise, K = 2", 2.0), ("precise, K = inf", math.inf)):
        flights[label] = fly(variant(name, "precise", k))
    base = flights["paper mode, 5 segments"]
    lines += [f"### {name}", "",
              "| run | flight time | vs paper mode | a [km] | e | omega [deg] | i [deg] | Omega [deg] "
              "| max abs I [A] | integral I^2 dt [A^2 s] |",
              "|---|---|---|---|---|---|---|---|---|---|",
              f"| paper, published | {tof_text} (1 segment; 5-segment time not given) | | "
              f"{fmt_errors(published)} | 5 | |"]
    for label, result in flights.items():
        change = result.flight_time_s / base.flight_time_s - 1.0
        energy = result.ohmic_energy_a2s / base.ohmic_energy_a2s
        lines.append(f"| {label} | {hm(result.flight_time_s)} ({result.flight_time_s / 3600:.2f} h) "
                     f"| {change:+.1%} | {fmt_errors(errors_paper_order(result))} "
                     f"| {result.max_abs_current_a:.4f} | {result.ohmic_energy_a2s:.4g} "
                     f"({energy:.2f}x) |")
    plans = {k: planned_tof_s(variant(name, "paper", k)) for k in (1.0, 2.0, math.inf)}
    lines += ["", f"Planned TOF (`edt plan`, paper mode): K = 1 {hm(plans[1.0])}, "
              f"K = 2 {hm(plans[2.0])} ({1 - plans[2.0] / plans[1.0]:.1%} shorter), "
              f"K = inf {hm(plans[math.inf])} ({1 - plans[math.inf] / plans[1.0]:.1%} shorter). "
              f"Flown (precise vs paper mode): K = 2 "
              f"{1 - flights['precise, K = 2'].flight_time_s / base.flight_time_s:.1%}, K = inf "
              f"{1 - flights['precise, K = inf'].flight_time_s / base.flight_time_s:.1%} shorter.",
              ""]
    return {"plans": plans, "flights": flights}


def phase_sweep(phases: list[float], configs: list[tuple[str, float, float | None]],
                lines: list[str]) -> bool:
    lines += ["### Worst case over the start phases", "",
              f"Start phases nu0 = {', '.join(f'{p:g}' for p in phases)} deg. Each error is the "
              "largest |final - target| over the phases, and in brackets that as a fraction of the "
              "goal (0.01 km, 1e-6, 0.01 deg (Landsat 0.05 deg), 1e-4 deg, 1e-4 deg). Flight time: "
              "range over the phases.", "",
              "| case | mode | current | a [km] | e | omega [deg] | i [deg] | Omega [deg] | "
              "flight time [h] | all within goal |", "|---|---|---|---|---|---|---|---|---|---|"]
    all_ok = True
    for label, k, dt in configs:
        for name in CASES:
            worst = np.zeros(5)
            times = []
            for nu0 in phases:
                result = fly(variant(name, "precise", k, nu0), control_period_s=dt)
                worst = np.maximum(worst, np.abs(result.errors * TO_PRINTED))
                times.append(result.flight_time_s / 3600.0)
            ratio = worst / goal(name)
            ok = bool(np.all(ratio <= 1.0))
            all_ok &= ok
            cells = [f"{worst[j]:.2g} ({ratio[j]:.2f})" for j in (0, 1, 4, 2, 3)]
            current = "continuous" if dt is None else f"sampled {dt:g} s"
            lines.append(f"| {name} | {label} | {current} | " + " | ".join(cells)
                         + f" | {min(times):.2f}-{max(times):.2f} | {'yes' if ok else 'NO'} |")
            print(f"  swept {name} {label} {current}", file=sys.stderr, flush=True)
    lines.append("")
    return all_ok


def graph_runs(lines: list[str]) -> None:
    import tempfile

    from edt_tools.graph.transfer import fly_graph

    lines += ["### Through the ROS 2 graph (orbit raising, precise)", "",
              "| control period | steps | wall [s] | steps/s | a [km] | e | omega [deg] | i [deg] "
              "| Omega [deg] | same as in-process |", "|---|---|---|---|---|---|---|---|---|---|"]
    for dt in (10.0, 60.0):
        sc = variant("orbit_raising", "precise")
        with tempfile.TemporaryDirectory(prefix="edt_bench_") as tmp:
            data = fly_graph(sc, sc.segments, dt, None, Path(tmp), quiet=True)
        local = fly(sc, control_period_s=dt)
        err = data["error"]
        same = bool(np.allclose([err["a_km"], err["e"]], local.errors[:2], rtol=0, atol=1e-12))
        lines.append(f"| {dt:g} s | {data['steps']} | {data['wall_s']:.1f} | {data['steps_per_s']:.0f} "
                     f"| {err['a_km']:+.4f} | {err['e']:+.1e} | {err['argp_deg']:+.4f} "
                     f"| {err['i_deg']:+.6f} | {err['raan_deg']:+.6f} | {'yes' if same else 'NO'} |")
    lines.append("")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="4 start phases instead of 12")
    parser.add_argument("--graph", action="store_true", help="also fly through the ROS 2 graph")
    parser.add_argument("--output", default=str(ROOT / "docs" / "results_beyond_paper.md"),
                        help="Markdown file to write (- for stdout only)")
    args = parser.parse_args(argv)
    wall0 = time.perf_counter()
    phases = [0.0, 90.0, 180.0, 270.0] if args.quick else [float(p) for p in range(0, 360, 30)]
    lines = ["# Results beyond the paper: precise guidance and the overdrive current law", "",
             "Generated by `python benchmarks/bench_beyond_paper.py`. Vehicle of the paper (1000 kg, "
             "15 km, 5 A limit), errors final osculating minus target (the paper's Eqs. 20-29), "
             "start phase nu0 = 0 unless stated, continuous current unless stated. Precise mode: "
             "5 main segments of whole revolutions and a trim revolution (see "
             "`src/edt_core/edt_core/guidance/paper/precise.py`). Overdrive K: the flown current is "
             "clip(K law, -5 A, 5 A), K = inf the sign law; the integral of I^2 dt times the tether "
             "resistance is the ohmic loss.", "", "## The paper's three cases", ""]
    for name in CASES:
        case_table(name, lines)
        print(f"  case {name} done", file=sys.stderr, flush=True)
    lines += ["## Accuracy at every start phase", ""]
    configs = [("precise", 1.0, None), ("precise", 1.0, 10.0), ("precise", 1.0, 30.0),
               ("precise", 1.0, 60.0), ("precise, K = 2", 2.0, None),
               ("precise, K = inf", math.inf, None), ("precise, K = 2", 2.0, 60.0),
               ("precise, K = inf", math.inf, 60.0)]
    all_ok = phase_sweep(phases, configs, lines)
    if args.graph:
        graph_runs(lines)
    lines.append(f"All precise runs within the goal: {'yes' if all_ok else 'NO'}. "
                 f"Benchmark wall time {time.perf_counter() - wall0:.0f} s.")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.output != "-":
        out = Path(args.output)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(text)
        print(f"written to {out}", file=sys.stderr)
    return 0 if all_ok else 1


if __name__ == "__main__":
    sys.exit(main())
