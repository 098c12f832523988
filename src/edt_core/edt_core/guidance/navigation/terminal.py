"""The closed-loop terminal phase of the environment-aware guidance.

Open loop, the last trim's model error (its law shot on the onboard model) and the navigation
error of the state it was planned from become the final error. Here, after the main segments and
the scheme's trims, the guidance coasts (current off) for ``COAST_REVOLUTIONS`` while the estimator
fits the mean elements to the fixes (``estimation``), compares the estimate with the target and,
while the estimated error is outside the goal in any targeted element, plans one more shot trim
from the estimated state, then coasts and judges again: the model error of one trim is corrected
by the next. The estimate must be within ``ACCEPTANCE`` of each goal, a margin for its own error, or
within the goal by ``SIGMAS`` times its own 1-sigma error where that is the wider (the coast fit's
covariance carried to the mean elements, ``estimation.mean_element_sigma``), so that the truth is
within the goal too (``acceptance_limits``).
At most ``max_trims`` such trims are flown; the count and whether the estimate reached the goal
are kept (``terminal_trims``, ``converged``).
"""

import dataclasses
import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from edt_core.guidance.aware.drift import draconic_period_s, measured_offsets
from edt_core.guidance.aware.options import AwareOptions
from edt_core.guidance.aware.plan import AwarePlan
from edt_core.guidance.aware.schedule import AwareSchedule, plan_aware
from edt_core.guidance.element_order import FREE_ELEMENTS
from edt_core.guidance.navigation.estimation import mean_element_sigma
from edt_core.guidance.onboard_model import MovingTarget, PlantModel
from edt_core.guidance.target import GOAL_NAMES, GOALS, Target, element_errors
from edt_core.physics.elements import cartesian_to_elements
from edt_core.physics.mean_elements import mean_elements
from edt_core.physics.sim_time import NS_PER_S, quantize_s

COAST_REVOLUTIONS: int = 1
"""Revolutions coasted (current off) to estimate before each judgement: the coast's orbit is
fitted to all its fixes (``orbit_fit``) [-]."""
SIGMAS: float = 3.0
"""The estimate's 1-sigma errors kept between it and each goal to end the phase [-]."""
ACCEPTANCE: float = 0.8
"""The fraction of each goal the estimate must be within to end the phase where its covariance is
not known: a margin for the estimate's own error [-]."""


def acceptance_limits(goals, state: np.ndarray, t_s: float, covariance: np.ndarray | None,
                      model: PlantModel) -> np.ndarray:
    """Each element's largest estimated error [a, e, i, Omega, omega] (km, -, rad) that ends the
    terminal phase for the estimated inertial ``state`` at ``t_s``: ``ACCEPTANCE`` of its goal or,
    with a ``covariance`` [km, km/s], its goal less ``SIGMAS`` times the estimate's 1-sigma error
    (carried to the mean elements) where that is more. The fixed fraction stays the floor: at a
    small e the fit's sigma of omega exceeds its goal, which would never end the phase
    (docs/results_campaign.md)."""
    goals = np.asarray(goals, dtype=float)
    if covariance is None:
        return ACCEPTANCE * goals
    return np.maximum(ACCEPTANCE * goals, goals - SIGMAS * mean_element_sigma(state, t_s, covariance, model))


class LandingTrim(Protocol):
    """What may plan terminal trim ``index`` from the estimated inertial ``state`` at ``t_s``
    towards ``target`` on ``model`` (None: it plans none, an Eq. 11 trim is flown)."""

    def __call__(self, index: int, state: np.ndarray, t_s: float, target: MovingTarget,
                 model: PlantModel, options: AwareOptions, control_period_s: float | None): ...


@dataclass(frozen=True)
class TerminalOptions:
    """Settings of the closed-loop terminal phase."""

    max_trims: int = 6
    """Cap on the trims of the terminal phase [-]."""
    goals: tuple[float, ...] = GOALS
    trim_revolutions: int = 1
    """Least revolutions of a trim in a flight with this phase (``AwareOptions.trim_revolutions``, 2
    without it): a trim's model error is judged after the coast and corrected by the next one, so a
    short trim costs less time [-]."""
    shot_gain_cap: float = 3.0
    """``AwareOptions.shot_gain_cap`` in a flight with this phase: a trim whose shot law is more than
    this times its averaged law is planned longer, whose error the next trim corrects [-]."""
    calibrate_authority: bool = False
    """``AwareOptions.calibrate_authority`` in a flight with this phase: the main segments are
    planned with the control authority measured over those flown (``aware.authority_calibration``).
    Off: the trims are shot on the onboard model's own dynamics, which the gains do not scale, so a
    calibrated main phase leaves them more of the change and its model error, and more runs reach
    the cap of terminal trims (docs/realistic.md) [-]."""
    open_loop_trims: bool | None = None
    """Fly the scheme's own trims (``AwareOptions.trims``, planned under the main law's estimate)
    before the terminal phase; False: the terminal phase's trims, planned after a coast, replace them.
    None (the default): True after Eq. 11 main segments (fewer terminal trims for the same TOF),
    False after the costate law's, whose bang-bang current biases the estimate fitted over the last
    powered revolution (docs/realistic.md)."""


def with_terminal(options: AwareOptions, terminal: TerminalOptions, costate_main: bool) -> AwareOptions:
    """The options of the schedule a terminal phase wraps: its trims' least revolutions, shot-gain
    cap and authority calibration from ``terminal``, and no open-loop trims unless
    ``terminal.open_loop_trims`` (None: only after Eq. 11 main segments, ``costate_main`` False)."""
    options = dataclasses.replace(options, trim_revolutions=terminal.trim_revolutions,
                                  shot_gain_cap=terminal.shot_gain_cap,
                                  calibrate_authority=terminal.calibrate_authority)
    open_loop = terminal.open_loop_trims if terminal.open_loop_trims is not None else not costate_main
    return options if open_loop else dataclasses.replace(options, trims=0)


class TerminalSchedule:
    """The closed-loop terminal phase after the segments of ``schedule`` (any aware schedule, its
    options made by :func:`with_terminal`), fed the estimated state; ``estimated_errors``: the last
    estimate minus the target, [a, e, i, Omega, omega]. Each terminal trim is ``landing_trim``'s
    where it plans one (after costate main segments under a power limit
    ``costate.planner.plan_costate_trim``: the costate law clipped into the band, while the
    estimated change left is large), else an Eq. 11 trim."""

    def __init__(self, schedule: AwareSchedule, terminal: TerminalOptions | None = None,
                 landing_trim: "LandingTrim | None" = None) -> None:
        self.schedule = schedule
        self.terminal = terminal or TerminalOptions()
        self.landing_trim = landing_trim
        """Plans a terminal trim before Eq. 11's are tried (None: Eq. 11's only)."""
        self.plan: AwarePlan | None = None
        """The plan in hand: the wrapped schedule's, then the coasts and the terminal trims."""
        self.start_ns = 0
        self.end_ns = 0
        self.finished = False
        self.terminal_trims = 0
        self.converged = False
        self.estimated_errors: np.ndarray | None = None
        self.history: list[np.ndarray] = []
        """The estimated errors at each judgement."""

    @property
    def target(self) -> MovingTarget:
        return self.schedule.target

    @property
    def segments(self) -> int:
        return self.schedule.segments

    @property
    def options(self) -> AwareOptions:
        return self.schedule.options

    @property
    def control_period_s(self) -> float | None:
        return self.schedule.control_period_s

    @property
    def authority(self):
        """The wrapped schedule's authority calibration."""
        return self.schedule.authority

    @property
    def model(self) -> PlantModel:
        return self.schedule.model

    @model.setter
    def model(self, model: PlantModel) -> None:
        self.schedule.model = model

    @property
    def count(self) -> int:
        """Segments planned in all so far: the scheme's and the terminal trims flown or flying [-]."""
        return self.segments + self.options.trims + self.terminal_trims

    def _open_loop_done(self) -> bool:
        return self.plan is not None and (self.plan.kind == "coast"
                                          or self.plan.index + 1 >= self.segments + self.options.trims)

    def update(self, t_ns: int, state: np.ndarray, covariance: np.ndarray | None = None) -> AwarePlan | None:
        """The plan that starts at ``t_ns`` (None: none), fed the estimated inertial ``state`` and,
        at a judgement, its 6 x 6 ``covariance`` [km, km/s] (None: not known)."""
        if self.finished or (self.plan is not None and t_ns < self.end_ns):
            return None
        if not self._open_loop_done():
            plan = self.schedule.update(t_ns, state)
            if plan is not None:
                self._start(t_ns, plan)
            return plan
        t_s = t_ns / NS_PER_S
        state = np.asarray(state, dtype=float)
        if self.plan.kind != "coast":
            return self._start(t_ns, self._coast(state, t_s))
        model = self.model
        self.estimated_errors = element_errors(mean_elements(state, t_s, model.params, model.env),
                                               Target(self.target.at(t_s, model)))
        self.history.append(self.estimated_errors)
        kept = [k for k in range(5) if k not in {FREE_ELEMENTS[f] for f in self.options.free}]
        limits = acceptance_limits(self.terminal.goals, state, t_s, covariance, model)
        self.converged = bool(all(abs(self.estimated_errors[k]) <= limits[k] for k in kept))
        if self.converged or self.terminal_trims >= self.terminal.max_trims:
            self.finished = True
            return None
        self.terminal_trims += 1
        index = self.segments + self.options.trims + self.terminal_trims - 1
        aim = self._ahead_of_the_coast(state, t_s)
        plan = None
        if self.landing_trim is not None and self.terminal_trims <= self.terminal.max_trims // 2:
            # the other half of the cap is kept for the precise Eq. 11 trims
            plan = self.landing_trim(index, state, t_s, aim, model, self.options, self.control_period_s)
        if plan is None:
            plan = plan_aware(index, self.segments, state, t_s, aim, model, self.options,
                              self.control_period_s, strict=False, previous=None)
        return self._start(t_ns, plan)

    def miss(self) -> str:
        """Why the phase ended without believing itself within the goals ('' if it did, or has not
        ended): the cap of trims reached, with the element furthest outside its goal as estimated."""
        if not self.finished or self.converged or self.estimated_errors is None:
            return ""
        kept = [k for k in range(5) if k not in {FREE_ELEMENTS[f] for f in self.options.free}]
        goals = np.asarray(self.terminal.goals)
        worst = max(kept, key=lambda k: abs(self.estimated_errors[k]) / goals[k])
        error, goal = self.estimated_errors[worst], goals[worst]
        if worst >= 2:
            error, goal = math.degrees(error), math.degrees(goal)
        unit = {0: " km", 1: ""}.get(worst, " deg")
        return (f"{GOAL_NAMES[worst]} error {error:.3g}{unit} believed (goal {goal:.3g}{unit}) after "
                f"{self.terminal_trims} terminal trims (the cap)")

    def _ahead_of_the_coast(self, state: np.ndarray, t_s: float) -> MovingTarget:
        """The target the trim aims at: moved back by the vehicle's drift relative to the target's
        over the coast that follows (the target drifts at its first-order J2 rates, the vehicle
        also at the measured offsets), so that the two meet at the coast's end, where it is judged."""
        measured = measured_offsets(state, t_s, self.model)
        coast_s = self._coast(state, t_s).duration_s
        shift = np.zeros(5)
        shift[3] = measured.raan_rate_offset_rad_s * coast_s
        shift[4] = measured.argp_rate_offset_rad_s * coast_s
        elements = np.asarray(self.target.elements, dtype=float) - shift
        return dataclasses.replace(self.target, elements=elements)

    def _coast(self, state: np.ndarray, t_s: float) -> AwarePlan:
        osc = cartesian_to_elements(state[:3], state[3:], float(self.model.params[0]))
        revs = COAST_REVOLUTIONS
        duration = quantize_s(revs * draconic_period_s(osc, self.model), self.control_period_s)
        return AwarePlan("coast", self.plan.index, np.zeros(5), duration, duration, revs, np.zeros(5),
                         "coast", np.array(osc), t_ref_s=t_s)

    def _start(self, t_ns: int, plan: AwarePlan) -> AwarePlan:
        self.plan = plan
        self.start_ns = t_ns
        self.end_ns = t_ns + int(round(plan.duration_s * NS_PER_S))
        return plan
