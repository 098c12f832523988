"""The power-limited overdrive: orbit averages of the law clipped into the current *and* power bounds.

Why. The power-aware TOF (Eq. 16 generalised, ``aware.solve.scaled_tof_s``) scales the law X = Y / TOF
until it is within both limits at *every* point of the enumeration grid, the Earth's rotation
included. The tightest point (the thrust side at the peak EMF) then sets the law everywhere, while
on most of the orbit the power allows more: the law so scaled draws far less than the supply's
limit on average and is on the power bound at few points. The overdrive flies

    I = clip(law(nu, u), I_lo, I_hi),  [I_lo, I_hi] = {|I| <= I_limit} and {I (I R - V_emf) <= P_max}

at every point, which is what the controller does with any command (``tether_circuit.clip_current``),
with a law K times larger than the one that fits everywhere: the current sits at the bound where the
bound is tight and follows the law where it is not. Clipping makes the averages nonlinear in X, so
Eq. 14 is replaced by the exact average of the clipped current on the grid of the numerical average
(``numerical_average``: the Gauss equations of f = (L / m) e_r x B per ampere, weighted by
r^2 / h dnu, at ``n_nu`` anomalies and ``n_phase`` Earth rotation angles), with V_emf at the same
points:

    rates(X) = sum_{j,k} D_jk clip(b_k . X, lo_jk, hi_jk),   dRates/dX = sum_{unclipped} D_jk b_k^T

(D_jk the density of the averaged rates per ampere at anomaly k and Earth angle j, b_k the basis
(1, cos nu, sin nu, cos 2u, sin 2u) or its nodal form). For a TOF T the law solves
T rates(X) = Delta by Newton's method (piecewise linear: a few steps); the overdrive K of a law is
its largest ratio to the bound on the grid, max law / hi (law > 0) or law / lo (law < 0), so K = 1 is
the law of the power-aware TOF, and the TOF of a given K is found by the secant method in log T.
Units: km, s, A, V, W, rad.
"""

import math

import numpy as np
from numba import njit

from edt_core.guidance.damped_newton import damped_newton, solve_step
from edt_core.physics.numerical_average import force_grid, gauss_rates

MIN_LAM: float = 2.0**-13
"""Least step fraction of the line search [-]."""


@njit(cache=True)
def density_grid(elements: np.ndarray, t_s: float, params: np.ndarray, env: np.ndarray, n_nu: int,
                 n_phase: int, nodal: bool) -> tuple:
    """(D, B, V): D[j, k, row] the density of the averaged rates per ampere (``sum_jk D_jk I_jk`` is
    the averaged rate of the currents I_jk; rows as ``averaged_matrix_numeric``), B[k, col] the
    basis currents at anomaly k, V[j, k] the motional EMF [V] there at Earth rotation angle j.

    ``sum_jk D_jk B_k^T`` is ``averaged_matrix_numeric(elements, t_s, params, env, n_nu, n_phase,
    nodal)`` (the same nodes, times and Gauss equations)."""
    geo, weight, basis, force, emf = force_grid(elements, t_s, params, env, n_nu, n_phase, nodal, True)
    dens = gauss_rates(elements, params[0], geo, force, nodal)
    for k in range(n_nu):
        weight_k = weight[k] / n_phase
        for j in range(n_phase):
            for row in range(5):
                dens[j, k, row] *= weight_k
    return dens, basis, emf


class ClippedAverage:
    """The averaged rates of the clipped law on one density grid (see the module docstring)."""

    def __init__(self, dens: np.ndarray, basis: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                 row_map: np.ndarray | None = None) -> None:
        self.dens = dens.reshape(-1, 5)
        if row_map is not None:  # a linear map of the rows (the e-vector's J2 rotation)
            self.dens = self.dens @ row_map.T
        n_phase, n_nu = lo.shape
        self.basis = np.tile(basis, (n_phase, 1))
        self.lo = lo.reshape(-1)
        self.hi = hi.reshape(-1)

    def matrix(self) -> np.ndarray:
        """The unclipped averaged matrix (Eq. 14 on this grid) [per A]."""
        return self.dens.T @ self.basis

    def rates(self, x_a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(averaged rates of clip(law, lo, hi), their Jacobian with respect to X)."""
        law = self.basis @ x_a
        current = np.clip(law, self.lo, self.hi)
        free = (law > self.lo) & (law < self.hi)
        return self.dens.T @ current, (self.dens[free]).T @ self.basis[free]

    def overdrive(self, x_a: np.ndarray) -> float:
        """K of the law: its largest ratio to the bound on the grid (1: it just fits) [-]."""
        law = self.basis @ x_a
        ratio = np.where(law > 0.0, law / self.hi, law / self.lo)
        return float(np.max(ratio))


class PowerOverdriveError(ArithmeticError):
    """No clipped law achieves the change in the given time."""


def solve_fixed(avg: ClippedAverage, delta: np.ndarray, keep: list[int], tof_s: float,
                x0_a: np.ndarray, tol: float = 1e-10, max_iter: int = 60) -> np.ndarray:
    """X with ``tof_s * rates(X) = delta`` on the rows ``keep`` (the other terms 0): Newton's method
    from ``x0_a`` with a backtracking line search. Raises :class:`PowerOverdriveError` if it fails."""
    x = np.zeros(5)
    x[keep] = np.asarray(x0_a, dtype=float)[keep]
    scale = np.maximum(np.abs(avg.matrix()[np.ix_(keep, keep)]).max(axis=1) * tof_s, 1e-300)

    def resid(xv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        rates, jac = avg.rates(xv)
        return ((tof_s * rates[keep] - delta[keep]) / scale,
                tof_s * jac[np.ix_(keep, keep)] / scale[:, None])

    def trial(xv: np.ndarray, step: np.ndarray, lam: float) -> np.ndarray:
        out = xv.copy()
        out[keep] += lam * step
        return out

    x, norm, _ = damped_newton(resid, x, trial, tol, max_iter, MIN_LAM, solve_step)
    if norm < 1e-7:
        return x
    raise PowerOverdriveError(f"no clipped law for this change in {tof_s:.6g} s (residual {norm:.3g})")


def solve_overdrive(avg: ClippedAverage, delta: np.ndarray, keep: list[int], overdrive: float,
                    tof_linear_s: float, x_linear_a: np.ndarray, fold_margin: float = 0.02,
                    rel_tol: float = 1e-6, max_tries: int = 40,
                    guess: tuple[np.ndarray, float] | None = None) -> tuple[np.ndarray, float]:
    """(X, TOF) of the clipped law with overdrive K = ``overdrive`` for the change ``delta``,
    walking down in TOF from the linear law (K = 1 at ``tof_linear_s``, X = ``x_linear_a``).

    The TOF is bracketed in log T between a law found with K below the target (above) and a TOF
    that overshoots K or has no clipped law at all (below), by the secant method in (log T, log K)
    where both ends are laws and by bisection otherwise; every Newton solve starts from the law at
    the upper end (continuation). The family of clipped laws has a shortest TOF (a fold: the
    Jacobian of the averages turns singular): if K is not
    reached before it, the TOF is the fold's times (1 + ``fold_margin``), where the law still
    responds to the re-planning. ``guess`` (X, TOF), a solution for a nearby change (the previous
    iteration of the caller's fixed point), is tried first."""
    x_lin = np.asarray(x_linear_a, dtype=float)
    if overdrive <= 1.0 or not avg.overdrive(x_lin) > 0.0:
        return x_lin, tof_linear_s
    log_target = math.log(overdrive)
    hi_t, hi_x, hi_k = math.log(tof_linear_s), x_lin, math.log(avg.overdrive(x_lin))
    lo_t, lo_k = -math.inf, math.nan  # lo_k nan: no law there (below the fold)
    t_try = hi_t - log_target
    start = None
    if guess is not None and guess[1] < tof_linear_s:
        t_try, start = math.log(guess[1]), np.asarray(guess[0], dtype=float)
    for _ in range(max_tries):
        x0 = start if start is not None else hi_x * math.exp(hi_t - t_try)
        start = None
        try:
            x = solve_fixed(avg, delta, keep, math.exp(t_try), x0)
            k = math.log(avg.overdrive(x))
        except PowerOverdriveError:
            x, k = None, math.nan
        if x is not None and abs(k - log_target) < rel_tol:
            return x, math.exp(t_try)
        if x is not None and k < log_target:
            hi_t, hi_x, hi_k = t_try, x, k
        else:
            lo_t, lo_k = t_try, k
        if math.isnan(lo_k) and hi_t - lo_t < math.log1p(1e-3):
            break  # the fold lies within 0.1 % below hi_t
        if lo_t == -math.inf:  # nothing below yet: K ~ 1 / TOF while little clips
            t_try = hi_t - max(log_target - hi_k, rel_tol)
        elif math.isnan(lo_k):
            t_try = 0.5 * (hi_t + lo_t)
        else:
            t_try = hi_t + (log_target - hi_k) * (lo_t - hi_t) / (lo_k - hi_k)
            t_try = min(max(t_try, lo_t + 0.05 * (hi_t - lo_t)), hi_t - 0.05 * (hi_t - lo_t))
    tof = math.exp(hi_t) * (1.0 + fold_margin)
    return solve_fixed(avg, delta, keep, tof, hi_x * math.exp(hi_t) / tof), tof


def solve_fixed_continued(avg: ClippedAverage, delta: np.ndarray, keep: list[int], tof_s: float,
                          tof_linear_s: float, x_linear_a: np.ndarray, steps: int = 8) -> np.ndarray:
    """:func:`solve_fixed` for ``tof_s`` reached from the linear law at ``tof_linear_s`` in
    ``steps`` geometric steps of the TOF (continuation); raises :class:`PowerOverdriveError`."""
    x = np.asarray(x_linear_a, dtype=float)
    t_prev = tof_linear_s
    for j in range(1, steps + 1):
        t = tof_linear_s * (tof_s / tof_linear_s) ** (j / steps)
        x = solve_fixed(avg, delta, keep, t, x * t_prev / t)
        t_prev = t
    return x
