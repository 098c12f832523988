"""Batch orbit determination over a coast: the inertial state that best fits the navigation fixes.

While the current is off the orbit follows the onboard gravity model alone (the tether exerts no
force), so every fix of a coast measures the same trajectory. The fit finds the state x0 at the
first fix whose propagated trajectory (``dop853.integrate`` on the onboard model, no current)
minimises the weighted squared residuals of all fixes, position and velocity:

    min_(x0, b)  sum_k |r_k - r(t_k; x0) - b|^2 / sigma_r^2 + |v_k - v(t_k; x0)|^2 / sigma_v^2

with b a constant bias of the measured positions (a receiver's or an antenna offset's): a displaced
orbit is no orbit of the Earth's gravity (a circle moved by b has radial and along-track terms in
the ratio 1:1, an ellipse 1:2) and the velocities are unbiased, so b is observable over a
revolution and kept out of the fitted state, which a bias would otherwise move by about b / a in e

by Gauss-Newton with the trajectory's sensitivity to x0 taken by forward differences (six extra
propagations per iteration; the problem is nearly linear at navigation-noise scale, so three
iterations converge to well below the noise). The weights are the fixes' own scatter about the
previous iteration's fit, position and velocity apart (the first iteration assumes GPS-grade
10 m and 0.05 m/s), so the flight software needs no sensor specification.

Why it beats averaging each fix's osculating elements (``estimation.window_mean``): a GPS-grade
fix's elements are set by its velocity noise (0.05 m/s is ~1e-5 in e), while the trajectory's shape
is fixed by all the positions together (10 m over 580 fixes of a revolution); measured against the
closed form in ``tests/core/test_orbit_fit.py``. Units: km, km/s, s.
"""

from collections.abc import Sequence

import numpy as np
from numba import njit

from edt_core.physics import dop853
from edt_core.physics.navigation import Fix

RTOL: float = 1e-12
ATOL: float = 1e-12
ITERATIONS: int = 3
FIRST_SIGMA: tuple[float, float] = (0.01, 5.0e-5)
"""The first iteration's (position km, velocity km/s) sigma: GPS-grade [km, km/s]."""
STEP: tuple[float, float] = (1.0e-3, 1.0e-6)
"""The forward-difference steps in position and velocity [km, km/s]."""
MIN_FIXES: int = 8


@njit(cache=True)
def coast_trajectory(x0: np.ndarray, t0_s: float, times_s: np.ndarray, params: np.ndarray,
                     env: np.ndarray) -> np.ndarray:
    """The states [km, km/s] at ``times_s`` (ascending, >= ``t0_s``) of the orbit through ``x0`` at
    ``t0_s`` with the current off, one row per time."""
    law = np.zeros(5)
    rotation = np.eye(3)
    out = np.empty((times_s.size, 6))
    y = x0.astype(np.float64)
    t = t0_s
    h = 0.0
    for k in range(times_s.size):
        t_next = times_s[k]
        if t_next > t:
            y, h, _, _, _ = dop853.integrate(y, t, t_next, h, RTOL, ATOL, params, law,
                                             dop853.MODE_SAMPLED, 0.0, rotation, 1.0, env)
            t = t_next
        out[k] = y
    return out


def fitted_state(fixes: Sequence[Fix], t_s: float, params: np.ndarray, env: np.ndarray) -> np.ndarray:
    """The inertial state at ``t_s`` (at or after the last fix) of the coast orbit fitted to
    ``fixes`` (all taken with the current off, see the module docstring)."""
    return fitted_state_and_covariance(fixes, t_s, params, env)[0]


def fitted_state_and_covariance(fixes: Sequence[Fix], t_s: float, params: np.ndarray,
                                env: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(:func:`fitted_state`, its 6 x 6 covariance [km, km/s]): the least-squares covariance
    (J^T W J)^-1 of the fit's nine unknowns (the state at the first fix and the position bias)
    with the weights of the fixes' own scatter, the state's block carried to ``t_s`` by the
    trajectory's sensitivity Phi there: Phi C Phi^T."""
    if len(fixes) < MIN_FIXES:
        raise ValueError(f"fixes: need at least {MIN_FIXES}, got {len(fixes)}")
    times = np.array([f.t_s for f in fixes])
    measured = np.array([f.state for f in fixes])
    if np.any(np.diff(times) <= 0.0) or t_s < times[-1]:
        raise ValueError("fixes: their times must rise and end at or before t_s")
    t0 = float(times[0])
    n = times.size
    times_out = np.append(times, t_s)  # the fixes' times, then t_s
    steps = np.array([STEP[0]] * 3 + [STEP[1]] * 3)
    sigma = np.array([FIRST_SIGMA[0]] * 3 + [FIRST_SIGMA[1]] * 3)
    x0 = measured[0].copy()
    bias = np.zeros(6)  # the position bias b in the first three, the velocity rows unbiased
    for _ in range(ITERATIONS):
        nominal = coast_trajectory(x0, t0, times_out, params, env)
        residual = measured - nominal[:n] - bias
        jacobian = np.zeros((n + 1, 6, 9))
        for j in range(6):
            moved = x0.copy()
            moved[j] += steps[j]
            jacobian[:, :, j] = (coast_trajectory(moved, t0, times_out, params, env) - nominal) / steps[j]
        for j in range(3):
            jacobian[:n, j, 6 + j] = 1.0
        weighted = (jacobian[:n] / sigma[None, :, None]).reshape(-1, 9)
        delta = np.linalg.lstsq(weighted, (residual / sigma).reshape(-1), rcond=None)[0]
        x0 = x0 + delta[:6]
        bias[:3] += delta[6:]
        scatter = measured - coast_trajectory(x0, t0, times, params, env) - bias
        sigma = np.repeat([np.sqrt(np.mean(scatter[:, :3] ** 2)), np.sqrt(np.mean(scatter[:, 3:] ** 2))], 3)
    # the last iteration's sensitivities with the weights of the final scatter
    weighted = (jacobian[:n] / sigma[None, :, None]).reshape(-1, 9)
    unknowns = np.linalg.pinv(weighted.T @ weighted)
    phi = jacobian[n, :, :6]
    return coast_trajectory(x0, t0, np.array([t_s]), params, env)[0], phi @ unknowns[:6, :6] @ phi.T
