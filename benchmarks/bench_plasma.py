"""Plasma plant benchmark: the cost of the plasma step against the realistic step, and the
current the ionosphere delivers by day and by night.

    python benchmarks/bench_plasma.py [--steps N] [--period S] [--power-limit-w W]

Flies landsat_realistic and landsat_plasma's truths (in one process, after a warm-up) for N
control periods, asking 5 A along the motional EMF (the drag mode the plasma bounds, the supply
aiding the EMF within its power limit: the scenarios' none, or W of ``--power-limit-w`` on both;
0 leaves the passive tether), and prints the wall time per control step of each, their ratio,
the RHS evaluations per step, and the delivered current's and the supply power's statistics on
the day side and the night side (the sun's elevation at the sub-satellite point above or below 0;
the epoch's day repeating).
"""

import argparse
import dataclasses
import datetime as _dt
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
for package in ("edt_core", "edt_ros", "edt_sim", "edt_guidance", "edt_tools"):
    sys.path.insert(0, str(ROOT / "src" / package))

from edt_core.physics.lockstep import LockstepPlant  # noqa: E402
from edt_core.physics.plant import TetherPlant  # noqa: E402
from edt_tools.inputs.scenario import load_scenario  # noqa: E402


def _sun_up(state: np.ndarray, t_s: float, epoch) -> bool:
    """Whether the sun is above the horizon below the vehicle (the low-precision solar ephemeris:
    mean longitude and anomaly from J2000, obliquity 23.44 deg; enough to split day and night)."""
    d = (epoch - _dt.datetime(2000, 1, 1, 12)).total_seconds() / 86400.0 + t_s / 86400.0
    g = math.radians(357.529 + 0.98560028 * d)
    lam = math.radians(280.459 + 0.98564736 * d + 1.915 * math.sin(g) + 0.020 * math.sin(2 * g))
    eps = math.radians(23.44)
    sun = np.array([math.cos(lam), math.sin(lam) * math.cos(eps), math.sin(lam) * math.sin(eps)])
    return float(state[:3] @ sun) > 0.0


def fly(name: str, steps: int, period_s: float, power_limit_w: float | None) -> tuple[float, float, list]:
    scenario = load_scenario(name)
    vehicle = scenario.vehicle
    if power_limit_w is not None:
        vehicle = dataclasses.replace(vehicle, power_limit_w=power_limit_w)
    plant = TetherPlant(scenario.initial, vehicle, environment=scenario.environment)
    plant.warm_up()
    lockstep = LockstepPlant(plant, int(round(period_s * 1e9)))
    rows = []
    evals0 = plant.rhs_evaluations
    wall0 = time.perf_counter()
    for _ in range(steps):
        up = _sun_up(plant.state, plant.t_s, scenario.environment.epoch)
        ask = math.copysign(5.0, plant.emf_v())
        lockstep.command(lockstep.step, ask)
        rows.append((up, abs(ask), abs(lockstep.flown_current_a), lockstep.flown_power_w))
    wall = time.perf_counter() - wall0
    return wall / steps, (plant.rhs_evaluations - evals0) / steps, rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1200)
    parser.add_argument("--period", type=float, default=10.0)
    parser.add_argument("--power-limit-w", type=float, default=None,
                        help="the supply's power limit of both truths [W] (default: the scenarios')")
    args = parser.parse_args()
    realistic_s, realistic_n, _ = fly("landsat_realistic", args.steps, args.period, args.power_limit_w)
    plasma_s, plasma_n, rows = fly("landsat_plasma", args.steps, args.period, args.power_limit_w)
    print(f"landsat_realistic: {realistic_s * 1e3:.3f} ms per {args.period:g} s step, "
          f"{realistic_n:.1f} RHS evaluations per step")
    print(f"landsat_plasma:    {plasma_s * 1e3:.3f} ms per step, {plasma_n:.1f} RHS evaluations per step")
    print(f"cost ratio plasma/realistic: {plasma_s / realistic_s:.3f}")
    for label, want in (("day", True), ("night", False)):
        got = np.array([d for up, _, d, _ in rows if up == want])
        asked = np.array([a for up, a, _, _ in rows if up == want])
        power = np.array([p for up, _, _, p in rows if up == want])
        if got.size == 0:
            continue
        short = np.mean(got < asked - 1e-9)
        print(f"{label:5s} ({got.size} steps): delivered |I| mean {got.mean():.2f} A, "
              f"p10 {np.percentile(got, 10):.2f} A, p50 {np.percentile(got, 50):.2f} A, "
              f"p90 {np.percentile(got, 90):.2f} A, min {got.min():.2f} A; share below 5 A asked "
              f"{short:.2f}; supply power mean {power.mean() / 1e3:.2f} kW, max {power.max() / 1e3:.2f} kW")


if __name__ == "__main__":
    main()
