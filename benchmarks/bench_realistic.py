"""Realistic plant benchmark: compiled field evaluation and one realistic transfer in-process.

    python benchmarks/bench_realistic.py [--scenario NAME] [--control-period S]

Prints the cost of one IGRF-14 evaluation (degree 13 and 1, compiled loop, per call), of one
right-hand-side evaluation of the realistic plant against the paper's, the wall time of the
transfer with the environment-aware guidance and that of each of its plans (mean elements,
solve, power overdrive, shot trims: what the guidance node spends at a segment change).
"""

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
for package in ("edt_core", "edt_ros", "edt_sim", "edt_guidance", "edt_tools"):
    sys.path.insert(0, str(ROOT / "src" / package))

from edt_core.guidance.aware import schedule as aware_schedule  # noqa: E402
from edt_core.physics.elements import elements_from_degrees  # noqa: E402
from edt_core.physics.environment import Environment, environment_array, field_t  # noqa: E402
from edt_core.physics.plant import TetherPlant, Vehicle  # noqa: E402
from edt_tools.flight.engine import fly  # noqa: E402
from edt_tools.inputs.scenario import load_scenario  # noqa: E402
from numba import njit  # noqa: E402


@njit(cache=True)
def _field_loop(n: int, params: np.ndarray, env: np.ndarray) -> float:
    acc = 0.0
    for k in range(n):
        b = field_t(6000.0 + 0.01 * k, 2500.0 - 0.02 * k, 3000.0, 7.0 * k, params, env)
        acc += b[0]
    return acc


def field_cost_us(degree: int, n: int = 200_000) -> float:
    params = np.array([398600.4418, 8e6, 15.0, 1000.0, 5.0, 0.0, 0.0, -1.0])
    env = environment_array(Environment(field="igrf", igrf_degree=degree))
    _field_loop(10, params, env)
    t0 = time.perf_counter()
    _field_loop(n, params, env)
    return (time.perf_counter() - t0) / n * 1e6


def rhs_cost_us(environment: Environment, hours: float = 200.0) -> float:
    plant = TetherPlant(elements_from_degrees(6961.0, 0.001, 98.2, 90.4, 4.7, 0.0), Vehicle(),
                        environment=environment)
    law = np.array([0.4, 0.4, 0.0, -0.8, -4.2])
    plant.fly_law(600.0, law)
    n0 = plant.rhs_evaluations
    t0 = time.perf_counter()
    plant.fly_law(hours * 3600.0, law)
    return (time.perf_counter() - t0) / (plant.rhs_evaluations - n0) * 1e6


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--scenario", default="landsat_realistic")
    parser.add_argument("--control-period", type=float, default=None)
    args = parser.parse_args()
    for degree in (13, 1):
        print(f"IGRF-14 degree {degree:2d}: {field_cost_us(degree):.2f} us per evaluation (compiled)")
    paper = rhs_cost_us(Environment())
    real = rhs_cost_us(Environment(gravity="j2", field="igrf", plasma="corotating"))
    print(f"right-hand side: paper {paper:.2f} us, J2 + IGRF-13 {real:.2f} us per evaluation")
    scenario = load_scenario(args.scenario)
    fly(scenario, control_period_s=args.control_period)  # warm-up (compilation, caches)
    plan_walls: list[tuple[str, float]] = []
    inner = aware_schedule.plan_aware

    def timed_plan(*plan_args, **plan_kwargs):
        start = time.perf_counter()
        plan = inner(*plan_args, **plan_kwargs)
        plan_walls.append((plan.kind, time.perf_counter() - start))
        return plan

    aware_schedule.plan_aware = timed_plan  # AwareSchedule.update looks it up in the module
    try:
        t0 = time.perf_counter()
        result = fly(scenario, control_period_s=args.control_period)
        wall = time.perf_counter() - t0
    finally:
        aware_schedule.plan_aware = inner
    err = result.extra_json()["mean_error"]
    print(f"{scenario.name}: flight {result.flight_time_s / 3600:.1f} h in {wall:.2f} s wall, "
          f"{result.rhs_evaluations} rhs evaluations; mean errors "
          + ", ".join(f"{k} {v:.3g}" for k, v in err.items()))
    if plan_walls:
        print("plans: " + ", ".join(f"{kind} {t:.2f} s" for kind, t in plan_walls))
    return 0


if __name__ == "__main__":
    sys.exit(main())
