"""Environment-aware guidance (the precise mode on a realistic plant): J2, the plant's field model
and the power limit; the segment schedule.

What it does differently from the paper's scheme, at every segment start (:func:`plan_aware`):

1. **Mean elements.** It plans from the orbit-averaged elements of the state (``mean_elements``:
   the orbit kept if the current stopped, J2's short-period terms averaged out), not from the
   osculating ones, which J2 moves by several km in a. After a main segment they are the mean
   under that segment's law, continued.
2. **Moving target** (``onboard_model.MovingTarget``), **field-aware matrix** and **power-aware
   TOF** with the power overdrive: the law's solve, ``aware.solve``; the vehicle's own J2 drift,
   ``aware.drift``.
3. **Mean perigee**: the law flown against the predicted mean perigee, ``mean_perigee_law``.
4. **Whole revolutions, shot trims.** Segments last a whole number of draconic revolutions
   (``aware.drift``). After the N main segments (the paper's split: segment k flies TOF_k / (N - k);
   the last one the whole remaining change, rounded up to whole revolutions), ``trims`` short trim
   segments land the remainder, their law refined by shooting (``trim_shooting``).

Everything is a function of the state and the time at a segment start, so the same code serves the
in-process flight and the guidance node (:class:`AwareSchedule`). Units: km, s, kg, A, rad, V, W.
"""

import dataclasses
import math
from typing import Protocol

import numpy as np

from edt_core.guidance.aware.authority_calibration import AuthorityCalibration
from edt_core.guidance.aware.drift import (
    draconic_period_s,
    draconic_turns_time_s,
    measured_offsets,
    whole_revolutions,
)
from edt_core.guidance.aware.options import AwareOptions
from edt_core.guidance.aware.plan import AwarePlan, law_vector, with_perigee
from edt_core.guidance.aware.solve import solve_aware
from edt_core.guidance.aware.trim_shooting import shoot_trim, shot_within_gain, within_limits
from edt_core.guidance.onboard_model import MovingTarget, PlantModel
from edt_core.guidance.request import GuidanceRequestError
from edt_core.physics.mean_elements import mean_elements, mean_elements_under_law
from edt_core.physics.sim_time import NS_PER_S, quantize_s

TRIM_MARGIN: float = 1.5
"""A trim lasts at least this times the least TOF within the limits of its first-guess law, so
that the shooting's corrections keep it within them [-]."""


def plan_aware(index: int, main_segments: int, state: np.ndarray, t_s: float, target: MovingTarget,
               model: PlantModel, options: AwareOptions, control_period_s: float | None = None,
               strict: bool = True, previous: AwarePlan | None = None,
               mean_under_previous: np.ndarray | None = None) -> AwarePlan:
    """Segment ``index`` (0..N-1 main, N.. trims) planned from the inertial state at ``t_s``.

    The mean elements are those under the ``previous`` main segment's law, continued, so that
    law's short-period response (up to 1 km in a at 5 A) is not mistaken for a change of the mean
    (``mean_under_previous``: those, if the caller has them already); at the start and after a
    trim they are the current-off mean, the final measure.
    """
    if previous is None or previous.kind == "trim":
        # after a trim (a small current) the current-off mean is what the transfer is judged by
        mean = mean_elements(state, t_s, model.params, model.env)
        model = measured_offsets(state, t_s, model, mean)
    else:
        mean = (mean_under_previous if mean_under_previous is not None else
                mean_elements_under_law(state, t_s, model.params, model.env, law_vector(previous)))
        model = measured_offsets(state, t_s, model)
    a_km, e = float(mean[0]), float(mean[1])
    if not (a_km > 0.0 and 0.0 <= e < 1.0):
        raise GuidanceRequestError("elements", f"need a > 0 and 0 <= e < 1, got a={a_km}, e={e}")
    if index < main_segments:
        remaining = main_segments - index
        fraction = 1.0 / remaining
        sol = solve_aware(mean, t_s, target, model, options, fraction, strict and index == 0)
        a_rate = sol.delta[0] / sol.tof_s
        if index < main_segments - 1:
            revs = whole_revolutions(fraction * sol.tof_s, mean, model)
            duration = quantize_s(draconic_turns_time_s(mean, a_rate, revs, model), control_period_s)
            return with_perigee(AwarePlan("main", index, sol.x_a, sol.tof_s, duration, revs,
                                           sol.delta, sol.limiting, mean, nodal=sol.nodal,
                                           power_overdrive=sol.overdrive), t_s, model)
        # the last main segment: the whole remaining change in whole revolutions (rounded up)
        revs = whole_revolutions(sol.tof_s, mean, model, "up")
        for _ in range(10):
            duration = quantize_s(draconic_turns_time_s(mean, a_rate, revs, model), control_period_s)
            fixed = solve_aware(mean, t_s, target, model, options, 1.0, False, fixed_tof_s=duration)
            if fixed.needed_tof_s <= duration * (1.0 + 1e-9):
                break
            revs += 1
        return with_perigee(AwarePlan("main", index, fixed.x_a, duration, duration, revs,
                                       fixed.delta, sol.limiting, mean, nodal=fixed.nodal,
                                       power_overdrive=fixed.overdrive), t_s, model)
    # trim: whole revolutions at a reduced current, its law refined by shooting on the model
    period = draconic_period_s(mean, model)
    revs = options.trim_revolutions
    averaged: AwarePlan | None = None
    for _ in range(20):
        duration = quantize_s(draconic_turns_time_s(mean, 0.0, revs, model), control_period_s)
        fixed = solve_aware(mean, t_s, target, model, options, 1.0, False, fixed_tof_s=duration,
                            overdrive=False)
        if fixed.needed_tof_s * TRIM_MARGIN <= duration * (1.0 + 1e-9):
            plan = with_perigee(AwarePlan("trim", index, fixed.x_a, duration, duration, revs,
                                           fixed.delta, "duration", mean, nodal=fixed.nodal), t_s,
                                 model)
            averaged = averaged or plan
            x_a = shoot_trim(state, t_s, plan, fixed.keep, target, model, options)
            if (np.all(np.isfinite(x_a)) and shot_within_gain(x_a, plan.x_a, model, options)
                    and within_limits(x_a, plan, t_s, model, options)):
                return dataclasses.replace(plan, x_a=x_a)
            if revs > 4 * options.trim_revolutions + averaged.revolutions:
                break  # the shooting keeps leaving the limits or the gain: fly the averaged law
        revs = max(revs + 1, math.ceil(fixed.needed_tof_s * TRIM_MARGIN / period))
    if averaged is None:
        raise GuidanceRequestError("trim", f"no trim within the limits in {revs} revolutions")
    return averaged


class SegmentPlanner(Protocol):
    """What plans an aware schedule's segment ``index`` from the inertial ``state`` at ``t_s`` (the
    schedule gives its target, model, options and the plan flown so far)."""

    def __call__(self, schedule: "AwareSchedule", index: int, state: np.ndarray, t_s: float): ...


class AwareSchedule:
    """The environment-aware segment scheme run against integer-nanosecond time (like
    ``segments.SegmentSchedule``, but fed the inertial state, which the mean elements need)."""

    def __init__(self, target: MovingTarget, segments: int, model: PlantModel,
                 options: AwareOptions = AwareOptions(), control_period_s: float | None = None,
                 planner: "SegmentPlanner | None" = None) -> None:
        if segments < 1:
            raise ValueError(f"segments: must be >= 1, got {segments}")
        self.target = target
        self.segments = segments
        self.model = model
        self.options = options
        self.control_period_s = control_period_s
        self.planner: SegmentPlanner = planner or plan_eq11_segment
        """Plans segment ``index`` (main and trims): Eq. 11 (:func:`plan_eq11_segment`) or the
        costate law's main segments (``costate.planner.CostatePlanner``)."""
        self.plan: AwarePlan | None = None
        self.authority = AuthorityCalibration()
        self.start_mean: np.ndarray | None = None
        """The mean elements under the current main segment's law at its start (calibration)."""
        self.start_ns = 0
        self.end_ns = 0
        self.finished = False

    @property
    def count(self) -> int:
        """Segments planned in all so far (main and trims): every plan's index is below it [-]."""
        return self.segments + self.options.trims

    def update(self, t_ns: int, state: np.ndarray) -> AwarePlan | None:
        """Return the new plan if a segment starts at ``t_ns``, else None; sets ``finished``."""
        if self.finished:
            return None
        if self.plan is not None and t_ns < self.end_ns:
            return None
        index = 0 if self.plan is None else self.plan.index + 1
        if index >= self.segments + self.options.trims:
            self.finished = True
            return None
        self.plan = self.planner(self, index, np.asarray(state, dtype=float), t_ns / NS_PER_S)
        self.start_ns = t_ns
        self.end_ns = t_ns + int(round(self.plan.duration_s * NS_PER_S))
        return self.plan

    def mean_under(self, plan: AwarePlan, state: np.ndarray, t_s: float) -> np.ndarray:
        """The mean elements of ``state`` under ``plan``'s law."""
        return mean_elements_under_law(state, t_s, self.model.params, self.model.env, law_vector(plan))


def plan_eq11_segment(schedule: AwareSchedule, index: int, state: np.ndarray, t_s: float) -> AwarePlan:
    """Segment ``index`` of ``schedule`` on Eq. 11 from the inertial ``state`` at ``t_s``
    (:func:`plan_aware`); with ``calibrate_authority`` on the model with the authority measured over
    the main segments flown so far."""
    if not schedule.options.calibrate_authority:
        return plan_aware(index, schedule.segments, state, t_s, schedule.target, schedule.model,
                          schedule.options, schedule.control_period_s, strict=schedule.plan is None,
                          previous=schedule.plan)
    previous = schedule.plan
    end_mean = None
    if previous is not None and previous.kind == "main":
        end_mean = schedule.mean_under(previous, state, t_s)
    # the last main segment is not measured: its law is solved for a fixed duration to land
    # the whole remainder, and it makes less than that even on a matched model, which the trims
    # take up
    if end_mean is not None and previous.index < schedule.segments - 1 and schedule.start_mean is not None:
        schedule.authority.observe(previous, schedule.start_mean, end_mean, schedule.model)
    # trims are shot on the model's own dynamics (``trim_shooting``), which the gains do not
    # scale: their first guess stays on the model too, so that both agree
    gains = schedule.authority.gains if index < schedule.segments else schedule.model.authority_gains
    plan = plan_aware(index, schedule.segments, state, t_s, schedule.target,
                      dataclasses.replace(schedule.model, authority_gains=gains), schedule.options,
                      schedule.control_period_s, strict=previous is None, previous=previous,
                      mean_under_previous=end_mean)
    schedule.start_mean = schedule.mean_under(plan, state, t_s) if plan.kind == "main" else None
    return plan
