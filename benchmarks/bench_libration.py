"""Librating-tether benchmark: the cost of the libration step and the envelope on a few runs.

    python benchmarks/bench_libration.py [--days D] [--runs N] [--seed S]

Prints (1) the wall time and right-hand-side evaluations of ``--days`` of 10 s control steps on
``landsat_libration``'s truth against the same steps on ``landsat_realistic``'s (the rigid tether),
both flying the same commanded current (the shaped law's sign pattern: 5 A times the sign of
cos 2u, held per step), and their ratio (the issue's goal: at most 1.5x); (2) with ``--runs N``
(0: none), N runs of ``landsat_libration_campaign`` flown in-process (each also with the rigid
tether, the TOF reference): max |pitch|, max |roll|, inside the envelope, the share withheld, the
TOF ratio and whether the run landed within the goals.
"""

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
for package in ("edt_core", "edt_ros", "edt_sim", "edt_guidance", "edt_tools"):
    sys.path.insert(0, str(ROOT / "src" / package))

from edt_core.physics.elements import orbit_angles  # noqa: E402
from edt_core.physics.plant import TetherPlant  # noqa: E402
from edt_tools.campaign.run import run_row  # noqa: E402
from edt_tools.inputs.scenario import load_scenario, load_scenario_data  # noqa: E402

STEP_S = 10.0


def _steps(name: str, days: float) -> tuple[float, int, int]:
    """(wall [s], rhs evaluations, steps) of ``days`` of control steps on the scenario's truth."""
    sc = load_scenario(name)
    plant = TetherPlant(sc.initial, sc.vehicle, environment=sc.environment, libration=sc.libration)
    plant.warm_up()
    steps = int(days * 86400.0 / STEP_S)
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, cos_u, sin_u = orbit_angles(*plant.state, plant.params[0])
        plant.step_sampled(STEP_S, 5.0 if cos_u * cos_u - sin_u * sin_u >= 0.0 else -5.0)
    return time.perf_counter() - t0, plant.rhs_evaluations, steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--days", type=float, default=1.0)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    rigid = _steps("landsat_realistic", args.days)
    librating = _steps("landsat_libration", args.days)
    print(f"{rigid[2]} steps of {STEP_S:g} s ({args.days:g} days):")
    for label, (wall, nfev, steps) in (("rigid (landsat_realistic)", rigid),
                                       ("librating (landsat_libration)", librating)):
        print(f"  {label:32s} {1e6 * wall / steps:8.1f} us/step  {nfev / steps:6.1f} rhs/step")
    print(f"  cost ratio librating / rigid: wall {librating[0] / rigid[0]:.3f}x, "
          f"rhs evaluations {librating[1] / rigid[1]:.3f}x (goal <= 1.5x)")
    if args.runs <= 0:
        return
    data, name = load_scenario_data("landsat_libration_campaign")
    rows = []
    for run in range(args.runs):
        row = run_row(data, name, args.seed, run, 10.0)
        rows.append(row)
        print(f"run {run}: max |pitch| {row['max_abs_pitch_deg']:.2f} deg, max |roll| "
              f"{row['max_abs_roll_deg']:.2f} deg, inside {bool(row['inside_envelope'] == 1.0)}, withheld "
              f"{row['withheld_share']:.3f}, TOF {row['tof_h']:.1f} h (rigid {row['tof_free_h']:.1f} h, "
              f"ratio {row['tof_ratio']:.3f}), succeeded {row['succeeded']}, {row['error'] or row['missed']}",
              flush=True)
    roll = np.array([r["max_abs_roll_deg"] for r in rows], dtype=float)
    pitch = np.array([r["max_abs_pitch_deg"] for r in rows], dtype=float)
    print(f"{len(rows)} runs: max |pitch| {np.nanmax(pitch):.2f} deg, |roll| max {np.nanmax(roll):.2f} deg, "
          f"inside {sum(r['inside_envelope'] == 1.0 for r in rows)}/{len(rows)}, succeeded "
          f"{sum(bool(r['succeeded']) for r in rows)}/{len(rows)}, withheld mean "
          f"{np.nanmean([r['withheld_share'] for r in rows]):.3f}, TOF ratio max "
          f"{np.nanmax([r['tof_ratio'] for r in rows]):.3f}" if rows else "", flush=True)
    if not all(math.isfinite(r["tof_h"]) for r in rows):
        print("some runs failed: see their error column")


if __name__ == "__main__":
    main()
