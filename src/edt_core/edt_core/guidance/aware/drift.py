"""The vehicle's own secular J2 drift and the timing of the environment-aware segments.

- The drift: the vehicle's Omega and omega move with its J2 secular rates (first order plus the
  offsets measured on the orbit itself, :func:`measured_offsets`: the first-order rates miss the
  J2^2 terms). Over the TOF they are integrated with Simpson's rule
  along the straight path in a, e, i from now to the target (:func:`own_drift`), and the change
  asked of the tether is the target at the predicted end minus where that drift takes the vehicle
  (:func:`change_asked`); :func:`advance_mean` gives the mean elements part-way through a segment.
- The timing: segments last a whole number of draconic revolutions (:func:`draconic_period_s`,
  :func:`draconic_turns_time_s` while the mean a grows), so the tether's own short-period response
  (in u) returns to its start value (:func:`whole_revolutions`); the schedule then rounds them to
  whole control periods if the current is sampled (``sim_time.quantize_s``).

Units: km, s, rad.
"""

import dataclasses
import math

import numpy as np

from edt_core.guidance.element_order import from_paper, to_paper
from edt_core.guidance.onboard_model import PlantModel
from edt_core.physics.elements import wrap_pi
from edt_core.physics.mean_elements import mean_elements


def own_drift(mean: np.ndarray, target: np.ndarray, tof_s: float,
              model: PlantModel) -> tuple[float, float]:
    """(Delta Omega, Delta omega) [rad] of the vehicle's own J2 drift over ``tof_s`` while a, e, i
    move linearly from ``mean`` to ``target`` (Simpson's rule, 5 nodes)."""
    if not model.j2_on:
        return 0.0, 0.0
    weights = (1.0, 4.0, 2.0, 4.0, 1.0)
    raan = 0.0
    argp = 0.0
    for k, w in enumerate(weights):
        f = k / 4.0
        a = mean[0] + f * (target[0] - mean[0])
        e = mean[1] + f * (target[1] - mean[1])
        i = mean[2] + f * (target[2] - mean[2])
        r_rate, w_rate, _ = model.j2_rates(a, e, i)
        raan += w * r_rate
        argp += w * w_rate
    return raan * tof_s / 12.0, argp * tof_s / 12.0


def whole_revolutions(duration_s: float, mean: np.ndarray, model: PlantModel,
                      rounding: str = "nearest") -> int:
    """Whole draconic revolutions (>= 1) for a segment of about ``duration_s``, to the nearest or
    (``rounding`` 'up') the next."""
    period = draconic_period_s(mean, model)
    rnd = (lambda v: math.ceil(v - 1e-9)) if rounding == "up" else round
    return max(1, rnd(duration_s / period))


def draconic_period_s(mean: np.ndarray, model: PlantModel) -> float:
    """Period of the argument of latitude at these mean elements, 2 pi / (dM/dt + domega/dt) [s]."""
    _, argp_rate, m_rate = model.j2_rates(mean[0], mean[1], mean[2])
    return 2.0 * math.pi / (m_rate + argp_rate)


def draconic_turns_time_s(mean: np.ndarray, a_rate_km_s: float, revolutions: int,
                      model: PlantModel) -> float:
    """Time for ``revolutions`` draconic turns while the mean a grows at ``a_rate_km_s``."""
    target = 2.0 * math.pi * revolutions
    t = revolutions * draconic_period_s(mean, model)
    for _ in range(30):
        # argument-of-latitude rate at the mean elements at time s, integrated by Simpson's rule
        total = 0.0
        for k, w in enumerate((1.0, 4.0, 2.0, 4.0, 1.0)):
            a = mean[0] + a_rate_km_s * t * k / 4.0
            _, argp_rate, m_rate = model.j2_rates(a, mean[1], mean[2])
            total += w * (m_rate + argp_rate)
        phase = total * t / 12.0
        a_end = mean[0] + a_rate_km_s * t
        _, argp_rate, m_rate = model.j2_rates(a_end, mean[1], mean[2])
        step = (phase - target) / (m_rate + argp_rate)
        t -= step
        if abs(step) < 1e-6:
            break
    return t


def advance_mean(mean: np.ndarray, delta: np.ndarray, fraction: float, dt_s: float,
                  model: PlantModel) -> np.ndarray:
    """Mean elements after ``fraction`` of the tether's change and dt_s of J2 drift."""
    out = np.array(mean[:5], dtype=float) + from_paper(fraction * np.asarray(delta, dtype=float))
    out[1] = max(out[1], 1e-9)
    raan_rate, argp_rate, _ = model.j2_rates(out[0], out[1], out[2])
    out[3] += raan_rate * dt_s
    out[4] += argp_rate * dt_s
    return out


def change_asked(mean: np.ndarray, goal: np.ndarray, drift: tuple[float, float]) -> np.ndarray:
    """The paper-ordered change asked of the tether: ``goal`` minus ``mean`` less the own drift
    (Delta Omega, Delta omega) [rad], angles wrapped."""
    return to_paper([goal[0] - mean[0], goal[1] - mean[1], goal[2] - mean[2],
                     wrap_pi(goal[3] - mean[3] - drift[0]), wrap_pi(goal[4] - mean[4] - drift[1])])


def measured_offsets(state: np.ndarray, t_s: float, model: PlantModel,
                     mean_now: np.ndarray | None = None) -> PlantModel:
    """The model with its own-drift offsets measured: the current-off mean elements now and two
    draconic periods later give the true secular dOmega/dt and domega/dt of this orbit."""
    if not model.j2_on:
        return model
    from edt_core.physics import dop853

    m0 = mean_now if mean_now is not None else mean_elements(state, t_s, model.params, model.env)
    span = 2.0 * draconic_period_s(m0, model)
    y, _, _, _, _ = dop853.integrate(np.array(state, dtype=float), t_s, t_s + span, 0.0, 1e-11, 1e-11,
                                     model.params, np.zeros(5), dop853.MODE_SAMPLED, 0.0, np.eye(3), 1.0,
                                     model.env)
    m1 = mean_elements(y, t_s + span, model.params, model.env)
    raan, argp, _ = model.first_order_rates(*(0.5 * (m0[:3] + m1[:3])))
    d_raan = wrap_pi(m1[3] - m0[3]) / span - raan
    d_argp = wrap_pi(m1[4] - m0[4]) / span - argp if m0[1] > 1e-4 else 0.0
    return dataclasses.replace(model, raan_rate_offset_rad_s=d_raan, argp_rate_offset_rad_s=d_argp)
