"""A costate trim's law refined by shooting on the guidance's own model of the plant.

The clipped costate law of a trim (``costate.planner.plan_costate_trim``) is solved on the LP's
grid, an average over every rotation angle of the Earth; a trim of a few revolutions sees a part of
a day only, and the field's longitude structure moves its change by tens of percent. As the Eq. 11
trims are (``trim_shooting``), it is flown on the onboard model, one control period at a time as
the controller commands it, and lambda corrected by Newton's method until the final current-off mean
elements are on the target in the kept rows. Units: km, s, A, rad.
"""

import numpy as np
from numba import njit

from edt_core.guidance.aware.trim_shooting import targeted_difference
from edt_core.guidance.forward_difference import forward_difference_jacobian
from edt_core.guidance.law.costate_law import OSCULATING_PERIGEE, costate_current_a
from edt_core.guidance.onboard_model import MovingTarget, PlantModel
from edt_core.physics import dop853
from edt_core.physics.constants import DEFAULT_ATOL, DEFAULT_RTOL
from edt_core.physics.mean_elements import mean_elements

SHOOTING_ITERATIONS: int = 8
"""Newton steps of :func:`shoot_costates` at most [-]."""
CONVERGED: float = 1e-9
"""The shot is taken once each kept row's miss is this fraction of the grid law's [-]."""
PROBE: float = 0.02
"""Relative step of the finite-difference Jacobian in lambda [-]."""

_NO_LAW = np.zeros(5)
_IDENTITY = np.eye(3)


@njit(cache=True)
def fly_costate_law(y0: np.ndarray, t0_s: float, steps: int, period_s: float, costates: np.ndarray,
                    params: np.ndarray, env: np.ndarray, resistance_ohm: float,
                    current_limit_a: float, power_limit_w: float, nodal: bool, emf_scale: float,
                    emf_bias_v: float, law: np.ndarray, rotation: np.ndarray, perigee_ref_rad: float,
                    perigee_rate_rad_s: float) -> np.ndarray:
    """The state after ``steps`` control periods of the costate law at K = 1 (the current held
    over each period as commanded at its start, the sampled plant's mode), on the model; nu from
    the perigee ``perigee_ref_rad`` + ``perigee_rate_rad_s`` (t - ``t0_s``) (``perigee_ref_rad``
    ``costate_law.OSCULATING_PERIGEE``: the osculating one)."""
    y = y0.copy()
    h = 0.0
    for step in range(steps):
        t = t0_s + step * period_s
        current, _s, _emf = costate_current_a(costates, 1.0, y, t, params, env, resistance_ohm,
                                              current_limit_a, power_limit_w, nodal, emf_scale,
                                              emf_bias_v, perigee_ref_rad + perigee_rate_rad_s * (t - t0_s))
        y, h, _nfev, _imax, _energy = dop853.integrate(y, t, t + period_s, h, DEFAULT_RTOL, DEFAULT_ATOL,
                                                       params, law, dop853.MODE_SAMPLED, current,
                                                       rotation, 1.0, env)
    return y


def shoot_costates(state: np.ndarray, t_s: float, lam: np.ndarray, mapped: np.ndarray,
                   keep: tuple[int, ...], nodal: bool, duration_s: float, period_s: float,
                   target: MovingTarget, model: PlantModel,
                   perigee: tuple[float, float] = (OSCULATING_PERIGEE, 0.0)) -> np.ndarray:
    """The trim's costates (5, rows as ``costate_law.instant_rates``) = ``mapped``^T lambda with
    lambda (one per kept row) refined so that the model flown over ``duration_s`` in control
    periods of ``period_s``, nu from the ``perigee`` (omega_m at ``t_s`` [rad], its rate [rad/s]),
    ends with its current-off mean elements on the target there (Newton
    from the grid's lambda with the finite-difference Jacobian there and Broyden's updates, each
    step kept while it lands closer)."""
    steps = int(round(duration_s / period_s))
    t_end = t_s + steps * period_s
    goal = target.at(t_end, model)
    y0 = np.asarray(state, dtype=float)
    rows = list(keep)

    def residual(lam_k: np.ndarray) -> np.ndarray:
        y = fly_costate_law(y0, t_s, steps, period_s, mapped.T @ lam_k, model.params, model.env,
                            model.resistance_ohm, model.current_limit_a, model.power_limit_w, nodal,
                            model.emf_scale, model.emf_bias_v, _NO_LAW, _IDENTITY, *perigee)
        return targeted_difference(mean_elements(y, t_end, model.params, model.env), goal, nodal)[rows]

    lam = np.array(lam, dtype=float)
    f = residual(lam)
    scale = np.where(np.abs(f) > 0.0, np.abs(f), 1.0)
    increments = [PROBE * (abs(lam[col]) if lam[col] != 0.0 else float(np.max(np.abs(lam))))
                  for col in range(lam.size)]
    jac = forward_difference_jacobian(residual, lam, f, increments)
    best, best_miss = lam, 1.0  # the grid's solution unless a step lands closer, row by row relative
    for _ in range(SHOOTING_ITERATIONS):
        step = np.linalg.lstsq(jac, -f, rcond=None)[0]
        lam = lam + step
        f_new = residual(lam)
        miss = float(np.max(np.abs(f_new) / scale))
        if not miss < best_miss:
            break
        best, best_miss = lam, miss
        if miss <= CONVERGED:
            break
        # Broyden's update: the clipped law's response bends as more of the orbit saturates
        jac = jac + np.outer(f_new - f - jac @ step, step) / float(step @ step)
        f = f_new
    return mapped.T @ best
