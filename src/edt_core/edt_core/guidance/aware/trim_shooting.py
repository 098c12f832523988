"""The environment-aware trims' law refined by shooting on the guidance's own model of the plant.

After the main segments, short trim segments (two revolutions or more, within
1 / ``aware.schedule.TRIM_MARGIN`` of the limits) land the remainder: their law is the averaged one
refined by **shooting** (:func:`shoot_trim`): the guidance's own model of the plant is flown over
the trim and X corrected by Newton's method until the final current-off mean elements are on the
target (:func:`targeted_difference`). The orbit average alone leaves the response to the field's
daily (longitude) structure, which a finite segment does not average out. :func:`within_limits`
checks that the shot law still keeps both limits.

Units: km, s, A, rad.
"""

import math

import numpy as np

from edt_core.guidance.aware.drift import advance_mean
from edt_core.guidance.aware.options import AwareOptions
from edt_core.guidance.aware.plan import AwarePlan, law_vector
from edt_core.guidance.aware.solve import scaled_tof_s
from edt_core.guidance.forward_difference import forward_difference_jacobian
from edt_core.guidance.onboard_model import MovingTarget, PlantModel
from edt_core.physics.elements import wrap_pi
from edt_core.physics.mean_elements import mean_elements


def targeted_difference(mean: np.ndarray, goal: np.ndarray, nodal: bool) -> np.ndarray:
    """Mean elements minus the goal in the paper's order (a, e, omega, i, Omega), angles wrapped;
    ``nodal``: (a, e cos omega, e sin omega, i, Omega), the near-circular form."""
    out = np.array([mean[0] - goal[0], mean[1] - goal[1], wrap_pi(mean[4] - goal[4]),
                    mean[2] - goal[2], wrap_pi(mean[3] - goal[3])])
    if nodal:
        out[1] = mean[1] * math.cos(mean[4]) - goal[1] * math.cos(goal[4])
        out[2] = mean[1] * math.sin(mean[4]) - goal[1] * math.sin(goal[4])
    return out


def shoot_trim(state: np.ndarray, t_s: float, plan: AwarePlan, keep: tuple[int, ...],
               target: MovingTarget, model: PlantModel, options: AwareOptions,
               step_a: float | None = None) -> np.ndarray:
    """The trim's law X (the kept terms) refined by shooting: the plant model (its gravity, field
    and circuit: the guidance's own model) is flown from ``state`` for the trim's duration with the
    law, and the final current-off mean elements (the measure the transfer is judged by) are
    compared with the target there. F(X) = mean(T; X) - target(T) in the steered rows; chord
    Newton with the finite-difference Jacobian at the averaged-law guess ``plan.x_a``.

    Why: the orbit average (Eq. 14 computed numerically, ``averaged_matrix_numeric``) is the
    secular rate only. Over a finite segment the law's periodic response, at the orbit's and at
    the Earth's rotation frequency relative to the orbit plane (the IGRF's longitude structure),
    does not return to its start value, and the mean e-vector of a 1e-3 eccentricity orbit is
    moved by it by a part of the trim's e-vector change. Flown, it is included to the model's
    accuracy."""
    if options.shooting_iterations <= 0:
        return np.asarray(plan.x_a, dtype=float)
    from edt_core.physics import dop853
    from edt_core.physics.constants import DEFAULT_ATOL, DEFAULT_RTOL

    template = law_vector(plan)
    t_end = t_s + plan.duration_s
    goal = target.at(t_end, model)
    y0 = np.asarray(state, dtype=float)

    def residual(x: np.ndarray) -> np.ndarray:
        law = template.copy()
        law[:5] = x
        y, _, _, _, _ = dop853.integrate(y0, t_s, t_end, 0.0, DEFAULT_RTOL, DEFAULT_ATOL,
                                         model.params, law, dop853.MODE_MEAN_PERIGEE, 0.0,
                                         np.eye(3), 1.0, model.env)
        m = mean_elements(y, t_end, model.params, model.env)
        return targeted_difference(m, goal, plan.nodal)[list(keep)]

    x = np.array(plan.x_a, dtype=float)
    h = 0.02 * model.current_limit_a if step_a is None else step_a
    f = residual(x)
    increments = [h] * len(keep)
    jac = forward_difference_jacobian(residual, x, f, increments, indices=keep, spans=increments)
    for iteration in range(options.shooting_iterations):
        step = np.linalg.lstsq(jac, -f, rcond=None)[0]  # solve, also if a row has no authority
        x[list(keep)] += step
        if float(np.max(np.abs(step))) < 1e-9 * model.current_limit_a:
            break
        if iteration < options.shooting_iterations - 1:
            f = residual(x)
    return x


def shot_within_gain(x_shot: np.ndarray, x_averaged: np.ndarray, model: PlantModel,
                     options: AwareOptions) -> bool:
    """False if the shot law's largest term exceeds ``options.shot_gain_cap`` times the averaged
    law's largest term plus 1 % of the current limit (``AwareOptions.shot_gain_cap``); True for a
    law that is not finite, which the limits' check refuses."""
    shot = float(np.max(np.abs(x_shot)))
    if not math.isfinite(shot) or math.isinf(options.shot_gain_cap):
        return True
    averaged = float(np.max(np.abs(x_averaged)))
    return shot <= options.shot_gain_cap * averaged + 0.01 * model.current_limit_a


def within_limits(x_a: np.ndarray, plan: AwarePlan, t_s: float, model: PlantModel,
                  options: AwareOptions) -> bool:
    """True if the law X keeps both limits on the enumeration grid of ``aware.solve.scaled_tof_s``."""
    y = np.asarray(x_a, dtype=float) * plan.duration_s
    mid = advance_mean(plan.mean_start, plan.delta, 0.5, 0.5 * plan.duration_s, model)
    if plan.nodal:
        mid[4] = 0.0
        need, _ = scaled_tof_s(y, mid, 0.0, 0.0, t_s + 0.5 * plan.duration_s, model, options)
    else:
        need, _ = scaled_tof_s(y, mid, float(plan.mean_start[4]), float(plan.delta[2]),
                               t_s + 0.5 * plan.duration_s, model, options)
    return need <= plan.duration_s * (1.0 + 1e-9)
