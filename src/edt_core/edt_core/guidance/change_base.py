"""What a requested change is added to: the initial mean elements, or the osculating ones.

The environment-aware (precise) guidance reaches its target as mean elements. On a J2 plant the
osculating elements differ from the mean ones by J2's short-period terms (several km of a, some
1e-3 of e), which depend on where in the orbit the vehicle starts; a change added to the osculating
elements would then ask for a different mean change at every start phase. So a precise request's
change is added to the initial mean elements (``mean_elements``, the measure of its final errors);
the paper's scheme keeps the paper's meaning (the osculating elements; without J2 the two agree).
"""

import math

import numpy as np

from edt_core.physics.mean_elements import mean_elements


def changes_mean_elements(gravity: str, mode: str) -> bool:
    """Whether a change is added to the mean elements (J2 gravity and the precise guidance)."""
    return gravity == "j2" and mode == "precise"


def mean_change_base(state: np.ndarray, t_s: float, params: np.ndarray, env: np.ndarray,
                     osculating: np.ndarray) -> np.ndarray:
    """The mean elements [a, e, i, Omega, omega] (rad) of the inertial ``state`` [km, km/s] at
    ``t_s`` on the model ``params``/``env``, each angle taken next to its ``osculating`` value
    (so that a change of an angle is added without a wrap)."""
    mean = mean_elements(np.asarray(state, dtype=float), t_s, params, env)
    out = np.array(mean[:5], dtype=float)
    for k in (2, 3, 4):
        out[k] = osculating[k] + math.remainder(mean[k] - osculating[k], 2.0 * math.pi)
    return out
