"""The clipped, overdriven law that achieves a change: Newton's method on the exact averages.

For the overdrive K of ``clip(K law, -limit, limit)`` (``paper.dipole_average``), X and the TOF
solve ``TOF * averaged_rates(X) = Delta`` with the law scaled as the paper scales it (Eq. 16), or X
alone for a fixed TOF; the overdrive is walked from a solved one in steps (:func:`overdrive_path`).

Units: km, s, kg, A, rad; rates in the paper's order.
"""

import math

import numpy as np

from edt_core.guidance.damped_newton import damped_newton
from edt_core.guidance.law.current_law import enumeration_grid, law_current_grid_a
from edt_core.guidance.paper.averaged_matrix import averaged_matrix
from edt_core.guidance.paper.dipole_average import averaged_rates, basis, is_sign_law

MIN_LAM: float = 2.0**-10
"""Least step fraction of the line search [-]."""


def enumerated_max(x_a: np.ndarray, argp_rad: float, delta_argp_rad: float,
                   step_rad: float) -> tuple[float, np.ndarray]:
    """I_max of Eq. 16 on the paper's enumeration grid, and its gradient with respect to X."""
    nu, argp = enumeration_grid(argp_rad, delta_argp_rad, step_rad)
    values = law_current_grid_a(x_a, nu, argp)
    j, k = np.unravel_index(int(np.argmax(np.abs(values))), values.shape)
    sign = 1.0 if values[j, k] >= 0.0 else -1.0
    return float(abs(values[j, k])), sign * basis(np.array([nu[k]]), float(argp[j]))[:, 0]


def overdrive_path(overdrive: float, start: float = 1.0, ratio: float = 1.6,
                   finite_max: float = 64.0) -> list[float]:
    """The values of K a continuation walks from ``start`` to ``overdrive`` (geometric steps; the
    sign law is reached from K = ``finite_max``)."""
    if start == overdrive:
        return [overdrive]
    end = finite_max if is_sign_law(overdrive) else overdrive
    path = []
    k = start
    while k * ratio < end:
        k *= ratio
        path.append(k)
    if not path or path[-1] != end:
        path.append(end)
    if is_sign_law(overdrive):
        path.append(math.inf)
    return path


class ClippedLawError(ArithmeticError):
    """Newton's method did not find X for the requested change."""


def solve_clipped(delta: np.ndarray, elements: np.ndarray, keep: list[int], overdrive: float,
                  limit_a: float, mass_kg: float, tether_length_km: float, x0_a: np.ndarray,
                  tof0_s: float, argp_rad: float, delta_argp_rad: float, step_rad: float,
                  fixed_tof_s: float | None = None, start_overdrive: float = 1.0,
                  tol: float = 1e-11, max_iter: int = 40) -> tuple[np.ndarray, float]:
    """X and TOF with ``TOF * averaged_rates(X) = delta`` (rows ``keep``) for the clipped law.

    With ``fixed_tof_s`` None the law is scaled as the paper scales it (its enumerated maximum,
    over nu and omega in [argp, argp + delta_argp], equals the limit) and the TOF is an unknown:
    the time those averages give with that law, the shortest they allow for that scaling.
    Otherwise the TOF is fixed and X is the only unknown. Newton's method from (x0_a, tof0_s),
    a solution at ``start_overdrive`` (1: the paper's, unclipped), with a backtracking line search,
    walking the overdrive to ``overdrive`` (see :func:`overdrive_path`). ``elements``
    ``[a, e, i, Omega, omega]`` are where the averages are taken. Returns (X, TOF).
    """
    delta = np.asarray(delta, dtype=float)
    keep = list(keep)
    n = len(keep)
    a_km, e, inc, _, argp = (float(v) for v in elements[:5])
    unit = averaged_matrix(a_km, e, inc, argp, mass_kg, tether_length_km, "exact")
    row_scale = np.maximum(np.abs(unit).max(axis=1)[keep] * limit_a * tof0_s, 1e-300)
    free_tof = fixed_tof_s is None
    x = np.zeros(5)
    x[keep] = np.asarray(x0_a, dtype=float)[keep]
    tof = tof0_s if free_tof else float(fixed_tof_s)

    def residual(x_full: np.ndarray, tof_s: float, k: float) -> tuple[np.ndarray, np.ndarray]:
        rates, jac = averaged_rates(x_full, elements, k, limit_a, mass_kg, tether_length_km)
        f = (tof_s * rates[keep] - delta[keep]) / row_scale
        dfx = tof_s * jac[np.ix_(keep, keep)] / row_scale[:, None] * limit_a
        if not free_tof:
            return f, dfx
        peak, grad = enumerated_max(x_full, argp_rad, delta_argp_rad, step_rad)
        jac_full = np.zeros((n + 1, n + 1))
        jac_full[:n, :n] = dfx
        jac_full[:n, n] = rates[keep] * tof0_s / row_scale
        jac_full[n, :n] = grad[keep]
        return np.concatenate([f, [(peak - limit_a) / limit_a]]), jac_full

    def trial(point: tuple[np.ndarray, float], step: np.ndarray, lam: float) -> tuple | None:
        x_try = point[0].copy()
        x_try[keep] += lam * limit_a * step[:n]
        tof_try = point[1] + lam * tof0_s * step[n] if free_tof else point[1]
        return (x_try, tof_try) if tof_try > 0.0 else None

    path = overdrive_path(overdrive, start_overdrive)
    for k in path:
        # stops where no step makes progress (the enumerated maximum switched node)
        (x, tof), norm, _ = damped_newton(lambda point, k=k: residual(point[0], point[1], k), (x, tof), trial,
                                       tol, max_iter, MIN_LAM)
        if k == path[-1] and not norm < 1e-7:
            raise ClippedLawError(f"overdrive {overdrive}: Newton's method did not converge "
                                      f"(residual {norm:.3g})")
    return x, tof
