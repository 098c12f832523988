"""The environment-aware segment plan and its mean-perigee model.

The law of a plan (:class:`AwarePlan`) is flown with nu = u - omega_m(t), omega_m the predicted mean
perigee: its value at the segment start plus its J2 drift and the tether's planned rate
(:func:`with_perigee`); ``dop853.MODE_MEAN_PERIGEE`` flies it in continuous current
(:func:`law_vector`), ``law.mean_perigee_law`` in the sampled controller.

Units: km, s, A, rad.
"""

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from edt_core.guidance.aware.drift import advance_mean
from edt_core.guidance.onboard_model import PlantModel


@dataclass(frozen=True)
class AwarePlan:
    """One segment of the environment-aware scheme."""

    kind: str
    """'main' or 'trim'."""
    index: int
    x_a: np.ndarray
    tof_s: float
    """Remaining time of flight of this solution [s]."""
    duration_s: float
    """Duration of this segment (whole revolutions; whole control periods if sampled) [s]."""
    revolutions: int
    delta: np.ndarray
    """Paper-ordered change asked of the tether over the remaining TOF."""
    limiting: str
    """'current' or 'power': which limit set the TOF (for a trim: 'duration')."""
    mean_start: np.ndarray = field(default_factory=lambda: np.zeros(6))
    t_ref_s: float = 0.0
    """Segment start [s]; the mean perigee is omega_m(t) = argp_ref + argp_rate (t - t_ref)."""
    argp_ref_rad: float = 0.0
    argp_rate_rad_s: float = 0.0
    nodal: bool = False
    """The law's second and third terms are cos u and sin u (the nodal e-vector form)."""
    power_overdrive: float = 1.0
    """K of a power-overdriven law (``power_overdrive``; 1: within both limits everywhere)."""


def mean_perigee_rate_rad_s(mean_start: np.ndarray, delta: np.ndarray, duration_s: float,
                            tof_s: float, model: PlantModel) -> float:
    """The rate of the predicted mean perigee over a segment of ``duration_s`` of a solution that
    changes the elements by ``delta`` (paper order) in ``tof_s``: the J2 rate at the segment's
    middle plus the tether's [rad/s]."""
    mid = advance_mean(mean_start, delta, 0.5 * duration_s / tof_s, 0.0, model)
    _, argp_rate, _ = model.j2_rates(mid[0], mid[1], mid[2])
    return argp_rate + delta[2] / tof_s


def with_perigee(plan: AwarePlan, t_s: float, model: PlantModel) -> AwarePlan:
    """The plan with its mean-perigee model (:func:`mean_perigee_rate_rad_s`)."""
    if plan.nodal:
        return dataclasses.replace(plan, t_ref_s=t_s, argp_ref_rad=0.0, argp_rate_rad_s=0.0)
    rate = mean_perigee_rate_rad_s(plan.mean_start, plan.delta, plan.duration_s, plan.tof_s, model)
    return dataclasses.replace(plan, t_ref_s=t_s, argp_ref_rad=float(plan.mean_start[4]),
                               argp_rate_rad_s=rate)


def law_vector(plan: AwarePlan) -> np.ndarray:
    """The ``dop853.MODE_MEAN_PERIGEE`` law vector of a plan (7 entries)."""
    return np.concatenate([np.asarray(plan.x_a, dtype=float)[:5],
                           [plan.argp_ref_rad - plan.argp_rate_rad_s * plan.t_ref_s,
                            plan.argp_rate_rad_s]])
