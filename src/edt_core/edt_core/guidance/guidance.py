"""The guidance: one interface for every scheme, and the one place that picks a scheme for a request.

A :class:`Guidance` starts from a goal (a :class:`GuidanceRequest`) and the flight software's model
(``onboard_model.PlantModel``, built from the onboard description, never from the plant); at each
:meth:`~Guidance.update` with the measured state it returns a new :class:`~law.Law` or None; it says
when it is ``finished``; and it gives what it believes of the result (:meth:`~Guidance.believed`).
Two implementations cover the four schemes:

- :class:`SegmentGuidance`: the paper's scheme of Fig. 2 and the precise scheme on the paper's ideal
  model (``segments.SegmentSchedule``, osculating elements, a fixed target). On a field that
  points the other way from the paper's dipole (IGRF) the laws are flown negated
  (``environment.field_polarity``).
- :class:`AwareGuidance`: the environment-aware scheme (``aware.schedule.AwareSchedule``: mean
  elements, the J2-drifting target, the field- and power-aware laws) with its main segments planned
  on Eq. 11 or on the costate law (``costate.planner.CostatePlanner``) and, with navigation, wrapped
  in the closed-loop terminal phase (``navigation.terminal.TerminalSchedule``) fed the mean elements
  estimated from the fixes of the last revolution (``navigation.estimation.estimate_with_covariance``).

:func:`select_guidance` decides which one a request gets; ``edt simulate``, the guidance node and
the campaigns all call it. Units: s, ns, km, rad, A.
"""

import dataclasses
import math
from collections import deque
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from edt_core.guidance.aware.options import AwareOptions
from edt_core.guidance.aware.plan import AwarePlan
from edt_core.guidance.aware.schedule import AwareSchedule
from edt_core.guidance.costate.planner import CostatePlan, CostatePlanner, plan_costate_trim
from edt_core.guidance.law.law import Law, LawForm
from edt_core.guidance.navigation.estimation import estimate_with_covariance
from edt_core.guidance.navigation.terminal import (
    COAST_REVOLUTIONS,
    TerminalOptions,
    TerminalSchedule,
    with_terminal,
)
from edt_core.guidance.onboard_model import MovingTarget, PlantModel
from edt_core.guidance.paper.segments import SegmentSchedule
from edt_core.guidance.request import GuidanceOptions, LawKind
from edt_core.guidance.target import Target, element_errors
from edt_core.physics.elements import keplerian_period_s
from edt_core.physics.environment import Environment, field_polarity
from edt_core.physics.mean_elements import mean_elements
from edt_core.physics.navigation import Fix
from edt_core.physics.sim_time import NS_PER_S

MEAN, OSCULATING = "mean", "osculating"
"""What a guidance's errors compare (``Transfer.Result.error_kind``)."""


@dataclass(frozen=True)
class GuidanceRequest:
    """A transfer as the flight software is asked for it."""

    target: Target
    """Target elements [a_km, e, i, Omega, omega] at ``epoch_s`` (fixed, or drifting with J2)."""
    segments: int
    options: GuidanceOptions = GuidanceOptions()
    free: tuple[str, ...] = ()
    """Target elements left free (environment-aware scheme): a subset of ('argp', 'raan')."""
    navigation: bool = False
    """The measured state is noisy: estimate the mean elements, end with the terminal phase."""
    epoch_s: float = 0.0
    """Sim time the request starts at [s]."""
    aware_options: AwareOptions | None = None
    """Tuning of the environment-aware scheme (None: the defaults, with ``free``)."""
    terminal: TerminalOptions | None = None
    """Tuning of the terminal phase (None: the defaults)."""


@dataclass
class Belief:
    """What the guidance believes at the end: its errors on its own model and its figures."""

    error_kind: str
    errors: np.ndarray
    """Believed final minus target [a, e, i, Omega, omega] (angles in (-pi, pi])."""
    figures: dict = field(default_factory=dict)
    """The scheme's own figures (terminal trims, convergence, estimated-error history)."""


SUPPLY_RTOL: float = 1e-4
"""A fitted resistance and EMF scale this close to the model's (and a bias within 0.1 V) are not
taken: no new model every step [-]."""

class Guidance(Protocol):
    """The interface of every guidance scheme."""

    target: Target
    law: Law | None
    """The law in hand (None before the first update)."""

    @property
    def finished(self) -> bool: ...

    def update(self, t_ns: int, state: np.ndarray, elements: np.ndarray,
               fix: Fix | None = None) -> Law | None:
        """The new law if a segment starts at ``t_ns`` (None otherwise), from the measured inertial
        ``state`` [km, km/s] and osculating ``elements``; ``fix``: the new navigation fix taken
        at this update, if any (the estimator keeps it)."""
        ...

    @property
    def next_event_ns(self) -> int:
        """The first sim time at which :meth:`update` may return a law or finish [ns]; before it,
        an update only keeps its fix (:meth:`remember`)."""
        ...

    def remember(self, fix: Fix) -> None:
        """What an update before :attr:`next_event_ns` does: keep ``fix`` for the estimator."""
        ...

    @property
    def fix_memory_s(self) -> float:
        """How long before its latest fix :meth:`remember` keeps the fixes [s]: an older one is
        forgotten, so a caller holding many fixes needs to hand only the newer ones."""
        ...

    def believed(self, t_ns: int, state: np.ndarray, elements: np.ndarray) -> Belief: ...

    def miss(self) -> str:
        """Why the finished flight did not land within its goals as the flight software judges
        them ('' if it did, or judges none)."""
        ...

    def use_supply(self, resistance_ohm: float, emf_scale: float, emf_bias_v: float) -> None:
        """Plan the next segments with this tether resistance [ohm] and V_emf = ``emf_scale`` times
        the model's plus ``emf_bias_v`` [V] (the fit to the supply's telemetry, ``supply_estimate``)."""
        ...

    def estimated_errors(self) -> np.ndarray | None:
        """The terminal phase's estimate at its last judgement: mean elements minus the target
        [a km, e, i, Omega, omega rad] (None before one, or without the phase)."""
        return None

    def predicted_remaining_s(self, t_ns: int) -> float:
        """Sim time left at ``t_ns`` as the law in hand plans it [s]: the rest of its segment, then
        the rest of its solution's TOF after that segment (nothing after the last one); nan
        before the first law. What the action's feedback and the status call time to go."""
        law = self.law
        if law is None:
            return math.nan
        later = 0.0 if law.index == law.count - 1 else law.tof_s - law.duration_s
        return (law.end_ns - t_ns) / NS_PER_S + later


def is_paper_model(environment: Environment, power_limit_w: float) -> bool:
    """True if the flight software's model is the paper's (point gravity, aligned dipole, no power
    limit): the segment scheme flies it as the paper does."""
    return environment.is_ideal and math.isinf(power_limit_w)


def needs_aware_guidance(request: GuidanceRequest, environment: Environment, power_limit_w: float) -> bool:
    """A precise request is flown by the environment-aware scheme unless the model is the paper's
    and the request needs nothing of it (free elements, the costate law, estimation)."""
    return request.options.mode == "precise" and (
        not is_paper_model(environment, power_limit_w) or bool(request.free)
        or request.options.law == LawKind.COSTATE or request.navigation)


def select_guidance(request: GuidanceRequest, model: PlantModel, environment: Environment,
                    control_period_s: float | None, initial_a_km: float) -> "SegmentGuidance | AwareGuidance":
    """The guidance scheme a request gets on the onboard model (``environment`` and ``model`` from
    the onboard description; ``initial_a_km`` sizes the estimator's memory)."""
    if needs_aware_guidance(request, environment, model.power_limit_w):
        target = MovingTarget(np.asarray(request.target.elements, dtype=float),
                              drift=environment.gravity == "j2", epoch_s=request.epoch_s)
        options = request.aware_options or AwareOptions(free=request.free,
                                                        grid_step_rad=request.options.grid_step_rad)
        costate_main = request.options.law == LawKind.COSTATE
        planner = CostatePlanner(request.options.overdrive) if costate_main else None
        terminal = request.terminal or TerminalOptions()
        if request.navigation:
            options = with_terminal(options, terminal, costate_main)
        schedule = AwareSchedule(target, request.segments, model, options, control_period_s, planner)
        if request.navigation:
            schedule = TerminalSchedule(schedule, terminal, plan_costate_trim if costate_main else None)
        memory_s = 0.0
        if request.navigation:
            a_km = max(initial_a_km, float(request.target.elements[0]))
            memory_s = 1.2 * keplerian_period_s(a_km, float(model.params[0])) * COAST_REVOLUTIONS
        return AwareGuidance(schedule, estimate=request.navigation, memory_s=memory_s)
    schedule = SegmentSchedule(request.target, request.segments, model.current_limit_a, model.mass_kg,
                               model.tether_length_km, request.options, control_period_s=control_period_s)
    return SegmentGuidance(schedule, field_polarity(model.params, model.env))


def _next_event_ns(schedule: SegmentSchedule | AwareSchedule) -> int:
    """A schedule acts at its segment's end (``end_ns``), at once before its first plan or once
    finished; before that its ``update`` returns None and changes nothing."""
    if schedule.plan is None or schedule.finished:
        return 0
    return schedule.end_ns


class SegmentGuidance(Guidance):
    """The paper's scheme (and the precise one on the paper's model): ``SegmentSchedule``'s laws,
    times the field's polarity."""

    def __init__(self, schedule: SegmentSchedule, polarity: float = 1.0) -> None:
        self.schedule = schedule
        self.polarity = polarity
        """Sign of the flown X against the planned one (``environment.field_polarity``)."""
        self.target = schedule.target
        self.law: Law | None = None

    @property
    def finished(self) -> bool:
        return self.schedule.finished

    @property
    def next_event_ns(self) -> int:
        return _next_event_ns(self.schedule)

    def remember(self, fix: Fix) -> None:
        return None  # the paper's scheme flies open loop on the elements it is given

    @property
    def fix_memory_s(self) -> float:
        return 0.0

    def update(self, t_ns: int, state: np.ndarray, elements: np.ndarray,
               fix: Fix | None = None) -> Law | None:
        plan = self.schedule.update(t_ns, elements)
        if plan is None:
            return None
        sol = plan.solution
        x_a = sol.x_a if self.polarity == 1.0 else self.polarity * sol.x_a
        self.law = Law(plan.index, plan.count, t_ns, plan.duration_s, sol.tof_s, x_a,
                       self.schedule.current_limit_a, plan.overdrive, plan.kind,
                       planned_max_abs_current_a=sol.max_abs_current_a)
        return self.law

    def believed(self, t_ns: int, state: np.ndarray, elements: np.ndarray) -> Belief:
        return Belief(OSCULATING, element_errors(np.asarray(elements, dtype=float), self.target))

    def miss(self) -> str:
        return ""  # the paper's scheme flies open loop: it judges no goal

    def use_supply(self, resistance_ohm: float, emf_scale: float, emf_bias_v: float) -> None:
        return None  # the paper's scheme knows no power limit


class AwareGuidance(Guidance):
    """The environment-aware scheme (and its costate and terminal variants) on ``schedule``;
    ``estimate``: plan from the mean elements estimated from the fixes kept ``memory_s``."""

    def __init__(self, schedule: AwareSchedule | TerminalSchedule, estimate: bool = False,
                 memory_s: float = 0.0) -> None:
        self.schedule = schedule
        self.model = schedule.model
        self.moving_target = schedule.target
        self.target = Target(np.asarray(schedule.target.elements, dtype=float))
        self.estimate = estimate
        self.memory_s = memory_s
        self.fixes: deque[Fix] = deque()
        self.law: Law | None = None

    @property
    def finished(self) -> bool:
        return self.schedule.finished

    @property
    def next_event_ns(self) -> int:
        return _next_event_ns(self.schedule)

    @property
    def fix_memory_s(self) -> float:
        return self.memory_s

    def remember(self, fix: Fix) -> None:
        """Keep ``fix`` for the estimator (once: a step given again adds nothing)."""
        if self.fixes and fix.t_s <= self.fixes[-1].t_s:
            return
        self.fixes.append(fix)
        while self.fixes and self.fixes[0].t_s < fix.t_s - self.memory_s:
            self.fixes.popleft()

    def planning_estimate(self, t_ns: int, state: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """(the state the scheme plans from: the measured one, or with estimation the one carrying
        the estimated mean elements; its 6 x 6 covariance [km, km/s] where the estimate's fit gives
        one, else None)."""
        if not self.estimate:
            return state, None
        return estimate_with_covariance(self.fixes, t_ns / NS_PER_S, state, self.model, self.schedule.plan)

    def planning_state(self, t_ns: int, state: np.ndarray) -> np.ndarray:
        """The state the scheme plans from (:meth:`planning_estimate`'s)."""
        return self.planning_estimate(t_ns, state)[0]

    def update(self, t_ns: int, state: np.ndarray, elements: np.ndarray,
               fix: Fix | None = None) -> Law | None:
        if fix is not None:
            self.remember(fix)
        sch = self.schedule
        at_boundary = sch.plan is None or t_ns >= sch.end_ns
        if not at_boundary:
            plan = sch.update(t_ns, state)
        else:
            estimate, covariance = self.planning_estimate(t_ns, state)
            # the terminal phase judges with the estimate's covariance
            plan = (sch.update(t_ns, estimate, covariance) if isinstance(sch, TerminalSchedule)
                    else sch.update(t_ns, estimate))
        if plan is None:
            return None
        self.law = self.law_of(plan, t_ns)
        return self.law

    def law_of(self, plan: AwarePlan | CostatePlan, t_ns: int) -> Law:
        limit = self.model.current_limit_a
        if isinstance(plan, CostatePlan):
            return Law(plan.index, self.schedule.count, t_ns, plan.duration_s, plan.tof_s, plan.x_a, limit,
                       float(plan.gain), plan.kind, LawForm.COSTATE,
                       costates=np.asarray(plan.costates, dtype=float),
                       costate_nodal=bool(plan.nodal), power_overdrive=float(plan.power_overdrive),
                       argp_ref_rad=float(plan.argp_ref_rad), argp_rate_rad_s=float(plan.argp_rate_rad_s),
                       costate_mean_perigee=plan.mean_perigee)
        return Law(plan.index, self.schedule.count, t_ns, plan.duration_s, plan.tof_s, plan.x_a, limit, 1.0,
                   plan.kind, LawForm.MEAN_PERIGEE, argp_ref_rad=float(plan.argp_ref_rad),
                   argp_rate_rad_s=float(plan.argp_rate_rad_s), power_overdrive=float(plan.power_overdrive))

    def use_supply(self, resistance_ohm: float, emf_scale: float, emf_bias_v: float) -> None:
        m = self.model
        if (abs(resistance_ohm - m.resistance_ohm) <= SUPPLY_RTOL * m.resistance_ohm
                and abs(emf_scale - m.emf_scale) <= SUPPLY_RTOL and abs(emf_bias_v - m.emf_bias_v) <= 0.1):
            return
        self.model = dataclasses.replace(m, resistance_ohm=float(resistance_ohm), emf_scale=float(emf_scale),
                                         emf_bias_v=float(emf_bias_v))
        self.schedule.model = self.model

    def miss(self) -> str:
        sch = self.schedule
        return sch.miss() if isinstance(sch, TerminalSchedule) else ""

    def estimated_errors(self) -> np.ndarray | None:
        sch = self.schedule
        return sch.estimated_errors if isinstance(sch, TerminalSchedule) else None

    def believed(self, t_ns: int, state: np.ndarray, elements: np.ndarray) -> Belief:
        """Its (estimated) mean elements minus the target where it has drifted to at ``t_ns``."""
        t_s = t_ns / NS_PER_S
        believed_state = self.planning_state(t_ns, np.asarray(state, dtype=float))
        mean = mean_elements(believed_state, t_s, self.model.params, self.model.env)
        errors = element_errors(mean, Target(self.moving_target.at(t_s, self.model)))
        figures: dict = {}
        sch = self.schedule
        if isinstance(sch, TerminalSchedule):
            figures = {"terminal_trims": sch.terminal_trims, "converged": sch.converged,
                       "estimated_error_history": list(sch.history)}
        return Belief(MEAN, errors, figures)
