"""The multi-segment guidance scheme of Fig. 2 (the reading of docs/paper_notes.md).

At the start of segment k (k = 0..N-1) X and TOF_k are re-solved from the current osculating
elements and the remaining change to the fixed target, with the I_avail scaling of Eq. 16; the
segment flies TOF_k / (N - k), and the last one its whole TOF_k.
"""

from dataclasses import dataclass, replace

import numpy as np

from edt_core.guidance.paper.planner import LawSolution, solve_law
from edt_core.guidance.paper.precise import plan_precise
from edt_core.guidance.request import GuidanceOptions
from edt_core.guidance.target import Target, remaining_change
from edt_core.physics.sim_time import NS_PER_S


@dataclass(frozen=True)
class SegmentPlan:
    """The law of one segment."""

    index: int
    count: int
    solution: LawSolution
    duration_s: float
    kind: str = "paper"
    """'paper' (the paper's scheme), 'main' or 'trim' (the precise scheme)."""
    revolutions: int = 0
    """Whole revolutions the segment is planned for (precise scheme; 0 in the paper's)."""

    @property
    def overdrive(self) -> float:
        """K of the flown current clip(K law, -limit, limit) [-]."""
        return self.solution.overdrive


def plan_segment(index: int, count: int, elements: np.ndarray, target: Target,
                 current_limit_a: float, mass_kg: float, tether_length_km: float,
                 options: GuidanceOptions = GuidanceOptions()) -> SegmentPlan:
    """Plan segment ``index`` of ``count`` from the current osculating elements.

    The first segment is planned strictly (an uncontrollable request is an error); later ones
    leave uncontrollable elements free.
    """
    if count < 1:
        raise ValueError(f"segments: must be >= 1, got {count}")
    if not 0 <= index < count:
        raise ValueError(f"segment index: {index} outside [0, {count})")
    solution = solve_law(elements, remaining_change(elements, target), current_limit_a, mass_kg,
                         tether_length_km, options, strict=index == 0)
    duration = solution.tof_s if index == count - 1 else solution.tof_s / (count - index)
    return SegmentPlan(index=index, count=count, solution=solution, duration_s=duration)


def plan_precise_segment(index: int, main_segments: int, elements: np.ndarray, target: Target,
                         current_limit_a: float, mass_kg: float, tether_length_km: float,
                         options: GuidanceOptions, strict: bool = True,
                         control_period_s: float | None = None) -> SegmentPlan:
    """Segment ``index`` (0..N-1 main, N the trim) of the precise scheme from the osculating
    elements; the plan's index can be larger than asked (a segment with nothing to do is skipped).
    """
    plan = plan_precise(index, main_segments, elements, remaining_change(elements, target),
                        current_limit_a, mass_kg, tether_length_km, options, strict,
                        control_period_s)
    return SegmentPlan(index=plan.index, count=main_segments + 1, solution=plan.solution,
                       duration_s=plan.duration_s, kind=plan.kind, revolutions=plan.revolutions)




class SegmentSchedule:
    """The segment scheme run step by step against integer-nanosecond simulation time.

    Used identically by the in-process flights and by the guidance node, so that all fly the
    same laws: :meth:`update` is called with every new state; it plans segment 0 on the first
    call and the next segment at the first state at or after the current segment's planned end.

    In the precise mode (``options.mode``) the schedule has ``segments`` main segments and a trim
    (``precise.plan_precise``); with ``control_period_s`` (the sampled flight and the graph) their
    durations are whole numbers of control periods, so each ends exactly at a step.
    """

    def __init__(self, target: Target, segments: int, current_limit_a: float, mass_kg: float,
                 tether_length_km: float, options: GuidanceOptions = GuidanceOptions(),
                 control_period_s: float | None = None) -> None:
        if segments < 1:
            raise ValueError(f"segments: must be >= 1, got {segments}")
        self.target = target
        self.segments = segments
        self.current_limit_a = current_limit_a
        self.mass_kg = mass_kg
        self.tether_length_km = tether_length_km
        self.options = options
        self.control_period_s = control_period_s
        self.plan: SegmentPlan | None = None
        self.start_ns: int = 0
        self.end_ns: int = 0
        self.finished = False

    @property
    def precise(self) -> bool:
        return self.options.mode == "precise"

    def update(self, t_ns: int, elements: np.ndarray) -> SegmentPlan | None:
        """Return the new plan if a segment starts at ``t_ns``, else None; sets ``finished``."""
        if self.finished:
            return None
        if self.plan is not None and t_ns < self.end_ns:
            return None
        index = 0 if self.plan is None else self.plan.index + 1
        last = self.segments if self.precise else self.segments - 1
        if index > last:
            self.finished = True
            return None
        if self.precise:
            self.plan = plan_precise_segment(index, self.segments, elements, self.target,
                                             self.current_limit_a, self.mass_kg,
                                             self.tether_length_km, self.options,
                                             strict=self.plan is None,
                                             control_period_s=self.control_period_s)
        else:
            self.plan = plan_segment(index, self.segments, elements, self.target,
                                     self.current_limit_a, self.mass_kg, self.tether_length_km,
                                     self.options)
        self.start_ns = t_ns
        if self.precise:
            # whole nanoseconds (whole control periods in sampled flight), stated in the plan so
            # that every reader of duration_s (the controller node) rounds to the same end
            duration_ns = max(1, int(round(self.plan.duration_s * NS_PER_S)))
            if self.control_period_s is not None:
                step_ns = int(round(self.control_period_s * NS_PER_S))
                duration_ns = max(1, int(round(duration_ns / step_ns))) * step_ns
            self.plan = replace(self.plan, duration_s=duration_ns / NS_PER_S)
        self.end_ns = t_ns + int(round(self.plan.duration_s * NS_PER_S))
        return self.plan
