"""The costate law against the LP bound and Eq. 11 on the realistic scenarios (issue 13's goals).

For each scenario: the LP bound (``edt bound``), the flight time of the precise guidance with the
costate law (K = inf and a finite K) and, with ``--eq11``, with Eq. 11; next to each the final
mean-element errors, the energy drawn (the mean sampled supply power times the flight time) and the
mean power, and the segments flown (kind, duration).

    python benchmarks/bench_costate.py [--scenarios a,b] [--gains inf,4] [--segments N] [--eq11]
"""

import argparse
import dataclasses
import math
import time

from edt_core.guidance.costate.least_tof import BoundGrid
from edt_tools.cli.bound_command import scenario_bound
from edt_tools.flight.engine import fly
from edt_tools.inputs.scenario import load_scenario

SCENARIOS = ("landsat_realistic_5kw", "landsat_realistic", "orbit_raising_realistic_2kw",
             "inclination_change_realistic_2kw")
GOALS_H = {"landsat_realistic_5kw": 1100.0, "landsat_realistic": 780.0}
"""Issue 13's flight-time goals [h]; the others: 1.2 x their bound."""


def _flight_line(label: str, scenario, segments: int | None, bound_h: float) -> str:
    t0 = time.perf_counter()
    result = fly(scenario, segments or scenario.segments, None)
    hours = result.flight_time_s / 3600.0
    mean_w = result.power.sum_power_w / max(result.power.samples, 1)
    err = result.mean_errors  # [a, e, i, Omega, omega]
    free = set(scenario.free)
    errs = [f"a {err[0]:+.1e} km", f"e {err[1]:+.1e}", f"i {math.degrees(err[2]):+.1e} deg"]
    errs += [] if "raan" in free else [f"Omega {math.degrees(err[3]):+.1e} deg"]
    errs += [] if "argp" in free else [f"omega {math.degrees(err[4]):+.1e} deg"]
    segs = " ".join(f"{law.kind[0]}{law.duration_s / 3600.0:.0f}" for law in result.laws)
    return (f"  {label:<16} {hours:8.1f} h  {hours / bound_h:5.2f}x bound  energy "
            f"{mean_w * result.flight_time_s / 3.6e6:7.1f} kWh  mean P {mean_w / 1e3:6.2f} kW  "
            f"peak {result.power.max_power_w / 1e3:5.2f} kW  |I| {result.max_abs_current_a:.3f} A\n"
            f"  {'':<16} errors {', '.join(errs)}{'  STOPPED ' + result.stopped if result.stopped else ''}"
            f"\n  {'':<16} segments (h) {segs}  wall {time.perf_counter() - t0:.0f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", default=",".join(SCENARIOS))
    parser.add_argument("--gains", default="inf,4", help="K of the costate law, comma-separated")
    parser.add_argument("--segments", type=int, default=None)
    parser.add_argument("--eq11", action="store_true", help="also fly Eq. 11 (slow on the 5 kW case)")
    args = parser.parse_args()
    for name in args.scenarios.split(","):
        scenario = load_scenario(name=name)
        bound_h = scenario_bound(scenario, BoundGrid()).variants["bound"].tof_s / 3600.0
        goal = GOALS_H.get(name, 1.2 * bound_h)
        print(f"{name}: bound {bound_h:.1f} h, goal <= {goal:.0f} h")
        laws = [("costate", float(k)) for k in args.gains.split(",")]
        laws += [("eq11", scenario.options.overdrive)] if args.eq11 else []
        for law, gain in laws:
            options = dataclasses.replace(scenario.options, mode="precise", law=law, overdrive=gain)
            label = f"{law} K={gain:g}"
            print(_flight_line(label, dataclasses.replace(scenario, options=options), args.segments,
                               bound_h), flush=True)


if __name__ == "__main__":
    main()
