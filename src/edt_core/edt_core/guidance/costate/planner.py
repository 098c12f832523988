"""The guidance of the costate law (``costate_law``): costates lambda at each segment boundary.

Each main segment solves, from the measured state, the time-optimal LP of ``costate.least_tof`` for the
whole remaining change as the precise guidance poses it (the target where it is at the end, the
vehicle's own J2 drift over the TOF: ``costate.least_tof.pose_change``; T by the fixed point there). The
LP's duals are the costates: at K = inf the controller flies the band's end with the sign of
s = lambda . b, the bound's optimum. The rows of the LP (nodal: the e-vector rows through the
apsidal rotation, ``PosedChange.row_map``) are folded into a 5-vector on the rows of
``costate_law.instant_rates``; not in the nodal form the law's nu is measured from the predicted
mean perigee (:func:`perigee_model`), the perigee of the mean elements the LP steers. For K
finite lambda is scaled so that K = 1 is the linear law that peaks at I_max on the grid (K s in A).

Main segments last whole revolutions of 1/(segments left) of the remaining bound; the last main
one lasts the remaining bound itself, and so does one whose revolutions would outlast it (it is
then the last: with many segments the remaining bound falls below a revolution before they are
flown); then the landing: first, while the remaining change's least
TOF is a fair share of a revolution, trims on the costate law clipped into the band
(:func:`plan_costate_trim`), then the precise mode's trims (``plan_aware``: Eq. 11 laws shot on the
onboard model, whole revolutions). Replanning each segment from the state corrects
what the averaged LP leaves out (the elements' motion, the short-period terms, the grid).
"""

import math
from dataclasses import dataclass, field

import numpy as np

from edt_core.guidance.aware.drift import (
    draconic_period_s,
    draconic_turns_time_s,
    measured_offsets,
    whole_revolutions,
)
from edt_core.guidance.aware.options import AwareOptions
from edt_core.guidance.aware.plan import AwarePlan, mean_perigee_rate_rad_s
from edt_core.guidance.aware.schedule import TRIM_MARGIN, AwareSchedule, plan_aware
from edt_core.guidance.aware.solve import use_nodal
from edt_core.guidance.costate.least_tof import (
    DAY_S,
    BoundGrid,
    VariantBound,
    least_tof,
    pose_change,
    rate_grid,
    targeted_indices,
)
from edt_core.guidance.costate.trim_shooting import shoot_costates
from edt_core.guidance.damped_newton import damped_newton, lstsq_step
from edt_core.guidance.forward_difference import forward_difference_jacobian
from edt_core.guidance.law.costate_law import OSCULATING_PERIGEE
from edt_core.guidance.onboard_model import MovingTarget, PlantModel
from edt_core.guidance.request import GuidanceRequestError, LawKind
from edt_core.physics.mean_elements import mean_elements
from edt_core.physics.sim_time import quantize_s

COSTATE_GRID: BoundGrid = BoundGrid(n_u=96, n_theta=16)
"""The grid of the segments' LP (``costate.least_tof``'s default)."""


@dataclass(frozen=True)
class CostatePlan:
    """One main segment flown with the costate law (the attributes the flight loop reads of an
    ``AwarePlan``)."""

    index: int
    costates: np.ndarray
    """lambda on the rows of ``costate_law.instant_rates`` (nodal or not: ``nodal``)."""
    gain: float
    """K: inf the bang-bang, finite clip(K lambda . b)."""
    nodal: bool
    tof_s: float
    """The remaining bound: the least TOF of the remaining change [s]."""
    duration_s: float
    revolutions: int
    mean_start: np.ndarray
    kind: str = "main"
    law: LawKind = LawKind.COSTATE
    power_overdrive: float = 1.0
    x_a: np.ndarray = field(default_factory=lambda: np.zeros(5))
    """No Eq. 11 law (zeros; the law record's slot)."""
    argp_ref_rad: float = 0.0
    """Not nodal: the law's nu is u - omega_m(t), omega_m = argp_ref + argp_rate (t - segment
    start) the predicted mean perigee (``aware.plan.mean_perigee_rate_rad_s``) [rad]."""
    argp_rate_rad_s: float = 0.0

    @property
    def mean_perigee(self) -> bool:
        """The law measures nu from the mean perigee (the e row's form); the nodal rows depend on u."""
        return not self.nodal


def perigee_model(mean: np.ndarray, delta: np.ndarray, duration_s: float, tof_s: float,
                  model: PlantModel, nodal: bool) -> tuple[float, float]:
    """(omega_m at the segment start [rad], its rate [rad/s]) of a segment at the mean elements
    ``mean`` of a solution changing them by ``delta`` (paper order) in ``tof_s``; nodal: (0, 0)."""
    if nodal:
        return 0.0, 0.0
    return float(mean[4]), mean_perigee_rate_rad_s(mean, delta, duration_s, tof_s, model)


def folded_costates(bound: VariantBound, keep: tuple[int, ...], current_limit_a: float,
                    gain: float) -> np.ndarray:
    """The LP's duals on the rows of ``instant_rates``: s = lambda . (row_map b) on the kept rows is
    (row_map[keep]^T lambda) . b. K finite: scaled so that max |lambda . b| on the grid is I_max."""
    lam = bound.posed.row_map[list(keep)].T @ bound.costates
    if math.isinf(gain):
        return lam
    peak = float(np.max(np.abs(bound.switching) / bound.rates.share))
    return lam * (current_limit_a / peak) if peak > 0.0 else lam


@dataclass(frozen=True)
class GainSolution:
    """The finite-K law solved on the LP's grid: costates (``instant_rates`` rows, scaled so that
    K s is the current in A) and the TOF at which its averaged rates reach the change."""

    costates: np.ndarray
    tof_s: float
    iterations: int


MAX_LOG_TOF_STEP: float = 0.3
"""Largest change of log T in one Newton step of :func:`solve_finite_gain` [-]."""
MIN_LAM: float = 2.0**-11
"""Least step fraction of :func:`solve_finite_gain`'s line search [-]."""


def _safe_residual(residual, z: np.ndarray) -> np.ndarray:
    """``residual(z)``, or inf where the posed change cannot be evaluated (a T far off)."""
    try:
        f = residual(z)
    except (ValueError, OverflowError, ZeroDivisionError):
        return np.full(z.size, math.inf)
    return f if np.all(np.isfinite(f)) else np.full(z.size, math.inf)


def solve_finite_gain(bound: VariantBound, keep: tuple[int, ...], mean: np.ndarray, t_s: float,
                      target: MovingTarget, model: PlantModel, nodal: bool, gain: float,
                      tol: float = 1e-10, iterations: int = 40) -> GainSolution:
    """Newton on (lambda, T) so that T times the grid average of clip(K I_max s / max|s|) into the
    band reaches the change Delta(T) as posed (``pose_change``), lambda . Delta(T) = 1 fixing its
    scale; from the LP's duals and T (the bang-bang's optimum). The rates are the LP's grid at its
    mid-transfer elements; the finite-difference Jacobian is exact enough for the piecewise-smooth
    average of the clipped law; damped (the residual falls each step, log T moves at most
    ``MAX_LOG_TOF_STEP``). Falls back to the LP's duals if Newton does not converge."""
    rows = list(keep)
    grid = bound.rates
    b_unit = grid.rates / grid.share[..., None]

    def delta(tof_s: float) -> np.ndarray:
        return pose_change(mean, t_s, target, model, tof_s, keep, nodal).delta[rows]

    def lam5(lam: np.ndarray) -> np.ndarray:
        return bound.posed.row_map[rows].T @ lam

    def residual(z: np.ndarray) -> np.ndarray:
        lam, tof = z[:-1], math.exp(z[-1])
        s = b_unit @ lam5(lam)
        peak = float(np.max(np.abs(s)))
        current = np.clip(gain * model.current_limit_a * s / peak, grid.lo_a, grid.hi_a)
        rates = bound.posed.row_map @ np.einsum("jkc,jk->c", grid.rates, current)
        d = delta(tof)
        return np.append(tof * rates[rows] - d, lam @ d - 1.0) / np.append(np.abs(d) + 1e-300, 1.0)

    def jacobian(z: np.ndarray, f: np.ndarray, _unused: None) -> np.ndarray:
        """Forward differences of the residual at ``z``."""
        increments = [1e-6 * max(abs(z[col]), 1e-3 if col == z.size - 1 else float(np.max(np.abs(z[:-1]))))
                      for col in range(z.size)]
        return forward_difference_jacobian(residual, z, f, increments, spans=increments)

    def capped_step(jac: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        step = lstsq_step(jac, rhs)
        return step * min(1.0, MAX_LOG_TOF_STEP / max(abs(step[-1]), 1e-300))

    z = np.append(bound.costates, math.log(bound.tof_s * (1.0 + 1.0 / gain)))
    z, norm, steps = damped_newton(lambda zv: (_safe_residual(residual, zv), None), z,
                                   lambda zv, step, lam: zv + step * lam, tol, iterations, MIN_LAM,
                                   capped_step, jacobian)
    if norm < tol:
        lam = lam5(z[:-1])
        peak = float(np.max(np.abs(b_unit @ lam)))
        return GainSolution(lam * (model.current_limit_a / peak), math.exp(z[-1]), steps)
    return GainSolution(folded_costates(bound, keep, model.current_limit_a, gain), bound.tof_s, 0)


def plan_costate(index: int, main_segments: int, state: np.ndarray, t_s: float,
                 target: MovingTarget, model: PlantModel, options: AwareOptions, gain: float,
                 control_period_s: float | None = None, tof_guess_s: float = 10.0 * DAY_S,
                 grid: BoundGrid = COSTATE_GRID) -> CostatePlan:
    """Main segment ``index`` (of ``main_segments``) from the inertial ``state`` at ``t_s``."""
    mean = mean_elements(state, t_s, model.params, model.env)
    model = measured_offsets(state, t_s, model, mean)
    nodal = use_nodal(mean, target, options)
    keep = targeted_indices(mean, t_s, target, model, options.free, nodal)
    bound = least_tof(mean, t_s, target, model, keep, nodal, grid, True, True, tof_guess_s)
    if math.isinf(gain):
        costates, tof = folded_costates(bound, keep, model.current_limit_a, gain), bound.tof_s
    else:
        sol = solve_finite_gain(bound, keep, mean, t_s, target, model, nodal, gain)
        costates, tof = sol.costates, sol.tof_s
    remaining = main_segments - index
    duration = math.inf
    if remaining > 1:
        revs = whole_revolutions(tof / remaining, mean, model)
        a_rate = bound.posed.delta[0] / bound.tof_s
        duration = quantize_s(draconic_turns_time_s(mean, a_rate, revs, model), control_period_s)
    if duration >= tof:  # the last main segment, or the remaining bound is within this one's revolutions
        index, revs = main_segments - 1, 0
        duration = quantize_s(tof, control_period_s)
    perigee = perigee_model(mean, bound.posed.delta, duration, bound.tof_s, model, nodal)
    return CostatePlan(index, costates, gain, nodal, tof, duration, revs, mean, argp_ref_rad=perigee[0],
                       argp_rate_rad_s=perigee[1])


# A landing trim on the costate law. An Eq. 11 trim must stay inside the current band unclipped
# everywhere on the orbit, so under a power limit its amplitude is set by the orbit's point of
# largest EMF; the costate law's clip(lambda . b) into the band at each point is not.

MIN_REVOLUTION_SHARE: float = 0.1
"""A costate trim is planned only for a remaining change whose least TOF is at least this share
of a revolution; a smaller one is left to the precise Eq. 11 trims [-]."""
MAX_EXTRA_REVOLUTIONS: int = 3
"""Revolutions added beyond the first choice when the clipped law cannot reach the change [-]."""


def solve_clipped_costates(mean: np.ndarray, t_s: float, target: MovingTarget, model: PlantModel,
                           keep: tuple[int, ...], nodal: bool, duration_s: float,
                           tol: float = 1e-10, iterations: int = 40) -> tuple | None:
    """(lambda, M): the costates M^T lambda (5, rows as ``costate_law.instant_rates``; lambda one
    per kept row, M the posed change's kept rows of its row map; the current in A is clip(s))
    whose clipped current, averaged over the LP's grid at the trim's mid elements, reaches the
    change posed over ``duration_s`` (``pose_change``) on the kept rows: damped Newton from the
    unclipped (linear) solution; None if it does not converge (the change needs more than the band
    gives in that time). Whole revolutions average the short-period response; the precise Eq. 11
    trims that follow take up what the averaged grid leaves."""
    rows = list(keep)
    posed = pose_change(mean, t_s, target, model, duration_s, keep, nodal)
    grid = rate_grid(posed.mid, posed.t_mid_s, model, COSTATE_GRID, nodal, True, u_band=False)
    b_unit = grid.rates / grid.share[..., None]
    mapped = posed.row_map[rows]
    d = posed.delta[rows]
    # each row's scale: the change the band's end would make in that row over the duration
    reach = duration_s * np.abs(mapped @ np.einsum("jkc,jk->c", np.abs(grid.rates),
                                                   np.maximum(np.abs(grid.lo_a), np.abs(grid.hi_a))))
    scale = np.where(reach > 0.0, reach, 1.0)

    def residual(lam: np.ndarray) -> np.ndarray:
        current = np.clip(b_unit @ (mapped.T @ lam), grid.lo_a, grid.hi_a)
        return (duration_s * mapped @ np.einsum("jkc,jk->c", grid.rates, current) - d) / scale

    # the unclipped law: T * (row_map M row_map^T) lambda = Delta, M the grid's sum of b b^T
    m_rows = mapped @ np.einsum("jkc,jkd->cd", grid.rates, b_unit) @ mapped.T
    try:
        lam = np.linalg.solve(duration_s * m_rows, d)
    except np.linalg.LinAlgError:
        return None

    def jacobian(lam_k: np.ndarray, f: np.ndarray, _aux) -> np.ndarray:
        increments = [1e-7 * max(abs(lam_k[col]), float(np.max(np.abs(lam_k))), 1e-300)
                      for col in range(lam_k.size)]
        return forward_difference_jacobian(residual, lam_k, f, increments)

    lam, norm, _steps = damped_newton(lambda lam_k: (residual(lam_k), None), lam,
                                      lambda lam_k, step, share: lam_k + step * share, tol, iterations,
                                      MIN_LAM, lstsq_step, jacobian)
    return (lam, mapped) if norm < tol else None


def plan_costate_trim(index: int, state: np.ndarray, t_s: float, target: MovingTarget,
                      model: PlantModel, options: AwareOptions,
                      control_period_s: float | None = None) -> CostatePlan | None:
    """Trim ``index`` on the clipped costate law from the inertial ``state`` at ``t_s`` (after a
    segment: its current-off mean elements): the least whole revolutions (at least
    ``trim_revolutions``) that hold the remaining change's least TOF times ``aware.schedule.TRIM_MARGIN``, and
    lambda that solves T <clip(lambda . b)> = Delta(T) there (:func:`solve_clipped_costates`),
    refined by shooting on the model in the flight's control periods (``costate.trim_shooting``).
    None without a power limit, if the remaining change is too small for one
    (``MIN_REVOLUTION_SHARE``) or the law does not reach it within the revolutions tried."""
    if not math.isfinite(model.power_limit_w):
        return None  # within the current limit alone Eq. 11's trims reach the band's end
    mean = mean_elements(state, t_s, model.params, model.env)
    model = measured_offsets(state, t_s, model, mean)
    nodal = use_nodal(mean, target, options)
    keep = targeted_indices(mean, t_s, target, model, options.free, nodal)
    period = draconic_period_s(mean, model)
    try:
        bound = least_tof(mean, t_s, target, model, keep, nodal, COSTATE_GRID, True, True, period)
    except GuidanceRequestError:  # nothing left to the round-off, or not reachable: Eq. 11's trims
        return None
    if bound.tof_s < MIN_REVOLUTION_SHARE * period:
        return None
    first = max(options.trim_revolutions, math.ceil(bound.tof_s * TRIM_MARGIN / period))
    for revs in range(first, first + MAX_EXTRA_REVOLUTIONS + 1):
        duration = quantize_s(draconic_turns_time_s(mean, 0.0, revs, model), control_period_s)
        solved = solve_clipped_costates(mean, t_s, target, model, keep, nodal, duration)
        if solved is not None:
            lam, mapped = solved
            delta = pose_change(mean, t_s, target, model, duration, keep, nodal).delta
            perigee = perigee_model(mean, delta, duration, duration, model, nodal)
            flown = (OSCULATING_PERIGEE, 0.0) if nodal else perigee
            costates = (mapped.T @ lam if control_period_s is None else
                        shoot_costates(state, t_s, lam, mapped, keep, nodal, duration, control_period_s,
                                       target, model, flown))
            return CostatePlan(index, costates, 1.0, nodal, duration, duration, revs, mean, kind="trim",
                               argp_ref_rad=perigee[0], argp_rate_rad_s=perigee[1])
    return None


def plan_costate_segment(schedule: AwareSchedule, index: int, state: np.ndarray, t_s: float,
                         gain: float) -> CostatePlan | AwarePlan:
    """Segment ``index`` of ``schedule`` (its target, model, options and the plan flown so far)
    with the main segments on the costate law of gain ``gain``: :func:`plan_costate` for the main
    segments, the precise landing (``plan_aware``'s trims) after them."""
    previous = schedule.plan
    if index < schedule.segments:
        guess = 10.0 * DAY_S if previous is None else max(previous.tof_s - previous.duration_s,
                                                           previous.duration_s)
        return plan_costate(index, schedule.segments, state, t_s, schedule.target, schedule.model,
                            schedule.options, gain, schedule.control_period_s, guess)
    if isinstance(previous, CostatePlan) and previous.kind == "main":
        trim = plan_costate_trim(index, state, t_s, schedule.target, schedule.model, schedule.options,
                                 schedule.control_period_s)
        if trim is not None:
            return trim
    # the precise landing: the current-off mean after a costate segment, as after a trim
    last = previous if isinstance(previous, AwarePlan) else None
    return plan_aware(index, schedule.segments, state, t_s, schedule.target, schedule.model,
                      schedule.options, schedule.control_period_s, strict=False, previous=last)


@dataclass(frozen=True)
class CostatePlanner:
    """The segment planner (``aware.schedule.SegmentPlanner``) whose main segments fly the costate
    law of gain ``gain`` [-] (inf: bang-bang); the trims stay Eq. 11."""

    gain: float

    def __call__(self, schedule: AwareSchedule, index: int, state: np.ndarray,
                 t_s: float) -> CostatePlan | AwarePlan:
        return plan_costate_segment(schedule, index, state, t_s, self.gain)
