"""Benchmark of the in-process core (issue: core): compiled DOP853 loop vs scipy's solve_ivp.

Prints, for the Landsat transfer (5 segments) and orbit raising (5 segments), the wall time of the
flight with the compiled integrator, the right-hand-side evaluations per orbit, and the same
segment schedule flown with ``scipy.integrate.solve_ivp(method="DOP853")`` and a plain Python
right-hand side at the same tolerance, with the difference of the final elements. The JIT's
first-call time (compile, or load from numba's cache) is reported separately.

Run: ``./edt bench-core`` or ``python benchmarks/bench_core.py`` with the project on the path.
"""

import math
import time

import numpy as np
from edt_core.physics import constants
from edt_core.physics.elements import cartesian_to_elements, elements_to_cartesian
from edt_tools.flight.engine import fly
from edt_tools.inputs.scenario import load_scenario
from scipy.integrate import solve_ivp

MU = constants.MU_EARTH_KM3_S2


def python_rhs(params: tuple, x_a: np.ndarray):
    """A plain-Python right-hand side of Eq. 17 with the continuous law of Eq. 11."""
    mass, length, limit = params
    e_m = np.array([0.0, 0.0, -1.0])

    def rhs(_t: float, y: np.ndarray) -> np.ndarray:
        r, v = y[:3], y[3:]
        rn = np.linalg.norm(r)
        h = np.cross(r, v)
        e_vec = np.cross(v, h) / MU - r / rn
        node = np.cross([0.0, 0.0, 1.0], h)
        node /= np.linalg.norm(node)
        h_hat = h / np.linalg.norm(h)
        u = math.atan2(np.dot(np.cross(node, r), h_hat), np.dot(node, r))
        nu = math.atan2(np.dot(np.cross(e_vec, r), h_hat), np.dot(e_vec, r))
        current = (x_a[0] + x_a[1] * math.cos(nu) + x_a[2] * math.sin(nu)
                   + x_a[3] * math.cos(2 * u) + x_a[4] * math.sin(2 * u))
        current = min(max(current, -limit), limit)
        acc = -MU * r / rn**3 + length * current * constants.MU_MAGNETIC_T_KM3 / (
            mass * rn**4) * np.cross(r, e_m)
        return np.concatenate([v, acc])

    return rhs


def scipy_flight(name: str, laws: list) -> tuple[np.ndarray, float, int]:
    scenario = load_scenario(name)
    veh = scenario.vehicle
    r, v = elements_to_cartesian(scenario.initial, MU)
    y = np.concatenate([r, v])
    nfev = 0
    wall0 = time.perf_counter()
    t = 0.0
    for law in laws:
        sol = solve_ivp(python_rhs((veh.mass_kg, veh.tether_length_km, veh.current_limit_a),
                                   np.array(law.x_a)),
                        (t, t + law.duration_s), y, method="DOP853", rtol=1e-10, atol=1e-10)
        y = sol.y[:, -1]
        t += law.duration_s
        nfev += sol.nfev
    return cartesian_to_elements(y[:3], y[3:], MU), time.perf_counter() - wall0, nfev


def main() -> None:
    t0 = time.perf_counter()
    fly(load_scenario("orbit_raising"), segments=1)
    print(f"JIT first call (compile or cache load) + first flight: {time.perf_counter() - t0:.3f} s")
    print(f"{'case':<16}{'compiled s':>11}{'scipy s':>10}{'speed-up':>10}{'rhs/orbit':>11}"
          f"{'scipy rhs/orbit':>16}{'|da| km':>10}{'max|d angle| deg':>18}")
    for name in ("landsat", "orbit_raising"):
        scenario = load_scenario(name)
        runs = [fly(scenario, segments=5) for _ in range(5)]
        best = min(r.wall_s for r in runs)
        result = runs[0]
        period = 2 * math.pi * math.sqrt(scenario.initial[0] ** 3 / MU)
        orbits = result.flight_time_s / period
        final_sp, wall_sp, nfev_sp = scipy_flight(name, result.laws)
        d_angles = np.degrees(np.abs((result.final[2:] - final_sp[2:] + math.pi) % (2 * math.pi)
                                     - math.pi))
        print(f"{name:<16}{best:11.4f}{wall_sp:10.2f}{wall_sp / best:10.0f}"
              f"{result.rhs_evaluations / orbits:11.0f}{nfev_sp / orbits:16.0f}"
              f"{abs(result.final[0] - final_sp[0]):10.2e}{d_angles.max():18.2e}")


if __name__ == "__main__":
    main()
