"""Newton's method damped by a halving line search: the solver of the guidance's nonlinear
equations (the clipped law's exact averages, ``paper.clipped_law``; the power overdrive's,
``aware.power_overdrive``)."""

from collections.abc import Callable
from typing import Any

import numpy as np


def lstsq_step(jac: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """The least-squares solution of ``jac s = rhs``."""
    return np.linalg.lstsq(jac, rhs, rcond=None)[0]


def solve_step(jac: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """The solution of ``jac s = rhs`` (least squares where ``jac`` is singular)."""
    try:
        return np.linalg.solve(jac, rhs)
    except np.linalg.LinAlgError:
        return lstsq_step(jac, rhs)


def damped_newton(residual: Callable[[Any], tuple[np.ndarray, np.ndarray]], point: Any,
                  trial: Callable[[Any, np.ndarray, float], Any], tol: float, max_iter: int,
                  min_lam: float, step: Callable[[np.ndarray, np.ndarray], np.ndarray] = lstsq_step
                  ) -> tuple[Any, float]:
    """Newton's method from ``point``: ``residual(point)`` gives (f, J), the step s solves
    J s = -f (``step``), and the next point is the first ``trial(point, s, lam)`` for
    lam = 1, 1/2, ... down to ``min_lam`` whose max |f| is below the current one (a trial of None
    is no point: halve on). Stops when max |f| < ``tol``, after ``max_iter`` steps, at a step that
    is not finite, or when no lam lowers max |f|. Returns the last point and its max |f|."""
    f, jac = residual(point)
    norm = float(np.max(np.abs(f)))
    for _ in range(max_iter):
        if norm < tol:
            break
        s = step(jac, -f)
        if not np.all(np.isfinite(s)):
            break
        lam = 1.0
        better = None
        while lam >= min_lam:
            candidate = trial(point, s, lam)
            if candidate is not None:
                f_try, jac_try = residual(candidate)
                norm_try = float(np.max(np.abs(f_try)))
                if norm_try < norm:
                    better = candidate
                    break
            lam *= 0.5
        if better is None:
            break
        point, f, jac, norm = better, f_try, jac_try, norm_try
    return point, norm
