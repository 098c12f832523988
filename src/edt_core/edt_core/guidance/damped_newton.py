"""Newton's method damped by a halving line search: the solver of the guidance's nonlinear
equations (the clipped law's exact averages, ``paper.clipped_law``; the power overdrive's,
``aware.power_overdrive``; the costate law's finite gain, ``costate.planner``)."""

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


def damped_newton(residual: Callable[[Any], tuple[np.ndarray, Any]], point: Any,
                  trial: Callable[[Any, np.ndarray, float], Any], tol: float, max_iter: int,
                  min_lam: float, step: Callable[[np.ndarray, np.ndarray], np.ndarray] = lstsq_step,
                  jacobian: Callable[[Any, np.ndarray, Any], np.ndarray] | None = None
                  ) -> tuple[Any, float, int]:
    """Newton's method from ``point``: ``residual(point)`` gives (f, J), or (f, anything) with
    ``jacobian(point, f, anything)`` giving J at the points taken; the step s solves J s = -f
    (``step``), and the next point is the first ``trial(point, s, lam)`` for lam = 1, 1/2, ...
    down to ``min_lam`` whose max |f| is below the current one (a trial of None is no point: halve
    on). Stops when max |f| < ``tol``, after ``max_iter`` steps, at a step that is not finite, or
    when no lam lowers max |f|. Returns the last point, its max |f| and the steps taken."""
    f, aux = residual(point)
    norm = float(np.max(np.abs(f)))
    steps = 0
    for _ in range(max_iter):
        if norm < tol:
            break
        jac = aux if jacobian is None else jacobian(point, f, aux)
        s = step(jac, -f)
        if not np.all(np.isfinite(s)):
            break
        lam = 1.0
        better = None
        while lam >= min_lam:
            candidate = trial(point, s, lam)
            if candidate is not None:
                f_try, aux_try = residual(candidate)
                norm_try = float(np.max(np.abs(f_try)))
                if norm_try < norm:
                    better = candidate
                    break
            lam *= 0.5
        if better is None:
            break
        point, f, aux, norm = better, f_try, aux_try, norm_try
        steps += 1
    return point, norm, steps
