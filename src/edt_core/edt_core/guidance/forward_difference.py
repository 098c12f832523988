"""The forward-difference Jacobian of the guidance's nonlinear solves: the costate law's finite
gain and clipped trims (``costate.planner``, by ``damped_newton``) and the trims' shooting
(``aware.trim_shooting``, ``costate.trim_shooting``)."""

from collections.abc import Callable, Sequence

import numpy as np


def forward_difference_jacobian(residual: Callable[[np.ndarray], np.ndarray], point: np.ndarray,
                                f: np.ndarray, increments: Sequence[float],
                                indices: Sequence[int] | None = None,
                                spans: Sequence[float] | None = None) -> np.ndarray:
    """The Jacobian of ``residual`` at ``point``, where it is ``f``, by forward differences: column
    ``col`` is (residual(point + increments[col] e_k) - f) / span, k = ``indices[col]`` (by
    default ``col``), span ``spans[col]`` (by default the increment as the probe holds it,
    (point[k] + increments[col]) - point[k])."""
    columns = range(len(increments)) if indices is None else indices
    jac = np.empty((f.size, len(increments)))
    for col, k in enumerate(columns):
        probe = point.copy()
        probe[k] += increments[col]
        span = probe[k] - point[k] if spans is None else spans[col]
        jac[:, col] = (residual(probe) - f) / span
    return jac
