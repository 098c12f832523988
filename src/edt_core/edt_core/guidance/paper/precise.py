"""Precise guidance: whole revolutions, mid-segment exact averages and a final trim.

Why the paper's final errors stay at the size of the short-period terms: the osculating elements
are a mean part, which the averaged equations (Eq. 14) advance, plus a short-period part that is a
function of the argument of latitude u (and nu) and of the law being flown. A segment that ends at
an arbitrary phase lands the mean part on target but keeps whatever short-period part that phase
has (up to 1 km in a for orbit raising). Over a whole revolution of u, however, the short-period
part returns to its start value, so the *osculating* change equals the secular change: the
remaining change measured in osculating elements at the start (target minus osculating) is exactly
what the averaged rates have to deliver. The precise mode therefore

1. flies every segment for a whole number of revolutions, ending where u returns to its start;
2. evaluates the averages exactly (the exact matrix of docs/paper_notes.md, no expansion in e; for an
   overdrive K > 1 the exact averages of the clipped current, ``clipped_law``) at the predicted mid-segment
   mean elements (osculating minus the new law's short-period part at the start phase, plus half
   the segment's change), which makes the secular prediction second order in the segment length;
3. ends with a trim: one revolution at low current with K = 1, planned from the osculating
   elements and solved for its exact duration, which removes what the main segments left
   (second-order effects, phase misses, the sampled hold).

Main segments: segment k < N - 1 flies round(W / (N - k)) revolutions of the law at the limit for
the whole remaining change (W: the remaining time at the limit, in revolutions); the last main
segment flies the floor(W) revolutions at the limit that fit, and the trim takes the rest, so the
whole flight is the continuous optimum of this law family rounded up to whole revolutions. The
trim flies one revolution at K = 1, more when its change would need more than ``TRIM_FRACTION``
of the limit (after an overdriven main phase the unclipped trim law is the slower one).

Durations are predicted as times: the mean semimajor axis grows at its averaged rate and the
mean argument of latitude advances at the mean motion plus its averaged drift
(``dipole_average.latitude_drift_rate``). With a control period (the sampled flight and the graph) a
duration is rounded to a whole number of periods and the law solved for that exact duration, so a
segment ends exactly at a control step. Everything here is a function of the state and time at a
segment start: the same code serves ``edt simulate`` and the guidance node through
``segments.SegmentSchedule``.
"""

import math
from dataclasses import dataclass

import numpy as np

from edt_core.guidance.element_order import from_paper
from edt_core.guidance.law.current_law import max_abs_current_a, true_anomaly_after
from edt_core.guidance.paper import clipped_law, dipole_average
from edt_core.guidance.paper.averaged_matrix import averaged_matrix
from edt_core.guidance.paper.planner import LawSolution, check_request
from edt_core.guidance.request import GuidanceOptions, GuidanceRequestError
from edt_core.physics.constants import MU_EARTH_KM3_S2
from edt_core.physics.elements import keplerian_period_s, wrap_pi
from edt_core.physics.sim_time import quantize_s

TRIM_FRACTION: float = 0.9
"""Largest part of the limit the trim's law may need in one revolution; beyond it the trim flies
as many whole revolutions as keep it below [-]."""


@dataclass(frozen=True)
class PrecisePlan:
    """One segment of the precise scheme."""

    kind: str
    """'main' or 'trim'."""
    index: int
    """0..N-1 for the main segments, N for the trim."""
    solution: LawSolution
    duration_s: float
    revolutions: int


def advance(elements: np.ndarray, delta: np.ndarray, fraction: float) -> np.ndarray:
    """``elements`` ``[a, e, i, Omega, omega, ...]`` plus ``fraction`` of the paper-ordered delta."""
    out = np.array(elements, dtype=float)
    out[:5] += from_paper(fraction * np.asarray(delta, dtype=float))
    out[1] = max(out[1], 0.0)
    return out


def short_period_elements(x_a: np.ndarray, elements: np.ndarray, overdrive: float, limit_a: float,
                          mass_kg: float, tether_length_km: float) -> np.ndarray:
    """The law's short-period part at the elements' phase, in element order (6, nu part 0)."""
    return from_paper(dipole_average.short_period(x_a, elements, overdrive, limit_a, mass_kg,
                                               tether_length_km), 6)


def mean_like(x_a: np.ndarray, elements: np.ndarray, overdrive: float, limit_a: float,
              mass_kg: float, tether_length_km: float) -> np.ndarray:
    """Osculating elements minus the short-period part of the law about to be flown."""
    out = np.asarray(elements, dtype=float) - short_period_elements(
        x_a, elements, overdrive, limit_a, mass_kg, tether_length_km)
    out[1] = max(out[1], 0.0)
    return out


def latitude_turns_time_s(a_mean_km: float, a_rate_km_s: float, drift_rad_s: float,
                      revolutions: int) -> float:
    """Time for the mean argument of latitude to advance ``revolutions`` turns when the mean
    semimajor axis grows linearly at ``a_rate_km_s`` and the latitude drifts ``drift_rad_s``
    beyond the mean motion (Newton's method on the closed-form phase integral)."""
    target = 2.0 * math.pi * revolutions
    sqrt_mu = math.sqrt(MU_EARTH_KM3_S2)
    t = target / (sqrt_mu * a_mean_km**-1.5 + drift_rad_s)
    for _ in range(30):
        a_end = a_mean_km + a_rate_km_s * t
        if abs(a_rate_km_s) * t < 1e-9 * a_mean_km:
            phase = sqrt_mu * a_mean_km**-1.5 * t
        else:
            phase = 2.0 * sqrt_mu / a_rate_km_s * (a_mean_km**-0.5 - a_end**-0.5)
        phase += drift_rad_s * t
        step = (phase - target) / (sqrt_mu * a_end**-1.5 + drift_rad_s)
        t -= step
        if abs(step) < 1e-9:
            break
    return t


class _Vehicle:
    """What the planning functions below share: the vehicle and the options."""

    def __init__(self, limit_a: float, mass_kg: float, tether_length_km: float,
                 options: GuidanceOptions) -> None:
        self.limit_a = limit_a
        self.mass_kg = mass_kg
        self.length_km = tether_length_km
        self.options = options


def _linear_law(start: np.ndarray, at: np.ndarray, delta: np.ndarray, keep: list[int],
                v: _Vehicle) -> tuple[np.ndarray, float]:
    """The unclipped law (K = 1) at the limit with the exact matrix at ``at`` (Eqs. 15-16, the
    enumeration over omega from the start's)."""
    matrix = averaged_matrix(at[0], at[1], at[2], at[4], v.mass_kg, v.length_km, "exact")
    y = np.zeros(5)
    y[keep] = np.linalg.solve(matrix[np.ix_(keep, keep)], delta[keep])
    tof = max_abs_current_a(y, float(start[4]), float(delta[2]), v.options.grid_step_rad) / v.limit_a
    return y / tof, tof


def _law(start: np.ndarray, at: np.ndarray, delta: np.ndarray, keep: list[int], v: _Vehicle,
         overdrive: float, warm: tuple[np.ndarray, float] | None = None) -> tuple[np.ndarray, float]:
    """The law (overdrive K) at the limit giving ``delta`` with the exact averages at ``at``:
    Newton's method from ``warm`` (a solution at K nearby), else from the unclipped law."""
    if overdrive == 1.0:
        return _linear_law(start, at, delta, keep, v)
    if warm is not None:
        try:
            return clipped_law.solve_clipped(delta, at, keep, overdrive, v.limit_a, v.mass_kg,
                                             v.length_km, warm[0], warm[1], float(start[4]),
                                             float(delta[2]), v.options.grid_step_rad,
                                             start_overdrive=overdrive)
        except clipped_law.ClippedLawError:
            pass  # start again from the unclipped law
    x0, tof0 = _linear_law(start, at, delta, keep, v)
    return clipped_law.solve_clipped(delta, at, keep, overdrive, v.limit_a, v.mass_kg, v.length_km,
                                     x0, tof0, float(start[4]), float(delta[2]),
                                     v.options.grid_step_rad)


def _rates(x_a: np.ndarray, at: np.ndarray, overdrive: float, v: _Vehicle) -> np.ndarray:
    return dipole_average.averaged_rates(x_a, at, overdrive, v.limit_a, v.mass_kg, v.length_km)[0]


def _drift(x_a: np.ndarray, at: np.ndarray, overdrive: float, v: _Vehicle) -> float:
    return dipole_average.latitude_drift_rate(x_a, at, overdrive, v.limit_a, v.mass_kg, v.length_km)


def _solution(x_a: np.ndarray, tof_s: float, start: np.ndarray, delta: np.ndarray,
              overdrive: float, v: _Vehicle) -> LawSolution:
    peak = max_abs_current_a(x_a, float(start[4]), float(delta[2]), v.options.grid_step_rad)
    return LawSolution(x_a=np.asarray(x_a, dtype=float), tof_s=float(tof_s),
                       max_abs_current_a=peak, overdrive=overdrive)


def _timed(x_a: np.ndarray, tof_s: float, elements: np.ndarray, delta: np.ndarray,
           overdrive: float, revolutions: int, v: _Vehicle) -> tuple[float, np.ndarray]:
    """Predicted duration of ``revolutions`` turns flying the law at the limit (it completes
    ``delta`` in ``tof_s``), and the mid-segment mean elements."""
    start_mean = mean_like(x_a, elements, overdrive, v.limit_a, v.mass_kg, v.length_km)
    a_rate = _rates(x_a, start_mean, overdrive, v)[0]
    duration = latitude_turns_time_s(start_mean[0], a_rate, _drift(x_a, start_mean, overdrive, v),
                                 revolutions)
    return duration, advance(start_mean, delta, 0.5 * min(duration / tof_s, 1.0))


def plan_precise(index: int, main_segments: int, elements: np.ndarray, delta: np.ndarray,
                 current_limit_a: float, mass_kg: float, tether_length_km: float,
                 options: GuidanceOptions, strict: bool,
                 control_period_s: float | None = None) -> PrecisePlan:
    """Plan segment ``index`` (0..N-1 main, N the trim) of the precise scheme at ``elements``
    (osculating ``[a, e, i, Omega, omega, nu]``) for the remaining paper-ordered ``delta``.

    The returned plan's index can be larger than asked: the last main segment is skipped when the
    whole remainder fits the trim, and an intermediate one when less than a revolution is due.
    Raises ``GuidanceRequestError`` for a request that cannot be served (field ``overdrive`` if
    the clipped law cannot be solved).
    """
    try:
        return _plan_precise(index, main_segments, elements, delta, current_limit_a, mass_kg,
                             tether_length_km, options, strict, control_period_s)
    except clipped_law.ClippedLawError as err:
        raise GuidanceRequestError("overdrive", str(err)) from None


def _plan_precise(index: int, main_segments: int, elements: np.ndarray, delta: np.ndarray,
                  current_limit_a: float, mass_kg: float, tether_length_km: float,
                  options: GuidanceOptions, strict: bool,
                  control_period_s: float | None) -> PrecisePlan:
    if main_segments < 1:
        raise ValueError(f"segments: must be >= 1, got {main_segments}")
    if not 0 <= index <= main_segments:
        raise ValueError(f"segment index: {index} outside [0, {main_segments}]")
    elements = np.asarray(elements, dtype=float)
    delta = np.asarray(delta, dtype=float)
    keep = check_request(elements, delta, current_limit_a, mass_kg, tether_length_km, options,
                         strict)
    v = _Vehicle(current_limit_a, mass_kg, tether_length_km, options)
    k = options.overdrive
    if index < main_segments:
        # the law at the limit for the whole rest of the transfer, averaged at its middle
        x, tof = _law(elements, advance(elements, delta, 0.5), delta, keep, v, k)
        if index < main_segments - 1:
            share = 1.0 / (main_segments - index)
            revs = round(tof * share / keplerian_period_s(elements[0] + 0.5 * share * delta[0],
                                                      MU_EARTH_KM3_S2))
            if revs >= 1:
                for _ in range(2):
                    duration, mid = _timed(x, tof, elements, delta, k, revs, v)
                    x, tof = _law(elements, mid, delta, keep, v, k, warm=(x, tof))
                duration, _ = _timed(x, tof, elements, delta, k, revs, v)
                duration = quantize_s(duration, control_period_s)
                return PrecisePlan("main", index, _solution(x, tof, elements, delta, k, v),
                                   duration, revs)
        plan = _last_main(main_segments - 1, elements, delta, keep, v, x, tof, control_period_s)
        if plan is not None:
            return plan
    return _trim(main_segments, elements, delta, keep, v, control_period_s)


def _last_main(index: int, elements: np.ndarray, delta: np.ndarray, keep: list[int], v: _Vehicle,
               x: np.ndarray, tof: float, control_period_s: float | None) -> PrecisePlan | None:
    """The last main segment: the whole revolutions at the limit that fit in the remainder (None
    when not one does; the trim then takes it all)."""
    k = v.options.overdrive
    mid = advance(mean_like(x, elements, k, v.limit_a, v.mass_kg, v.length_km), delta, 0.5)
    x, tof = _law(elements, mid, delta, keep, v, k, warm=(x, tof) if k != 1.0 else None)
    revs = math.floor(tof / latitude_turns_time_s(mid[0], 0.0, 0.0, 1))
    if revs < 1:
        return None
    duration, _ = _timed(x, tof, elements, delta, k, revs, v)
    return PrecisePlan("main", index, _solution(x, tof, elements, delta, k, v),
                       quantize_s(duration, control_period_s), revs)


def _arc_law(elements: np.ndarray, mid: np.ndarray, delta: np.ndarray, keep: list[int],
             v: _Vehicle, revs: int, whole_s: float, duration_s: float) -> np.ndarray:
    """The unclipped law giving ``delta`` in ``duration_s``, which is ``whole_s`` (``revs`` whole
    revolutions) rounded to the control period: solved with the first-order change over the arc
    actually flown (``dipole_average.arc_matrix``), so the short-period change of the part of a
    revolution gained or lost is accounted for."""
    nu0 = float(elements[4] + elements[5] - mid[4])  # the start's argument of latitude kept
    extra = wrap_pi(true_anomaly_after(mid[1], nu0, duration_s - whole_s, mid[0]) - nu0)
    arc = dipole_average.arc_matrix(mid, nu0, nu0 + 2.0 * math.pi * revs + extra, v.mass_kg,
                                 v.length_km)
    arc_time = revs * keplerian_period_s(mid[0], MU_EARTH_KM3_S2) + (duration_s - whole_s)
    arc *= duration_s / arc_time
    x = np.zeros(5)
    x[keep] = np.linalg.solve(arc[np.ix_(keep, keep)], delta[keep])
    return x


def _trim(index: int, elements: np.ndarray, delta: np.ndarray, keep: list[int], v: _Vehicle,
          control_period_s: float | None) -> PrecisePlan:
    """The trim: whole revolutions (one unless more are needed) at K = 1, for its exact duration."""
    x_limit, tof = _linear_law(elements, advance(elements, delta, 0.5), delta, keep, v)
    one = latitude_turns_time_s(elements[0], 0.0, 0.0, 1)
    revs = max(1, math.ceil(tof / (TRIM_FRACTION * one)))
    duration = revs * one
    x = x_limit * tof / duration
    for _ in range(2):
        start_mean = mean_like(x, elements, 1.0, v.limit_a, v.mass_kg, v.length_km)
        mid = advance(start_mean, delta, 0.5)
        whole = latitude_turns_time_s(start_mean[0], delta[0] / duration, _drift(x, mid, 1.0, v), revs)
        duration = quantize_s(whole, control_period_s)
        x = _arc_law(elements, mid, delta, keep, v, revs, whole, duration)
    return PrecisePlan("trim", index, _solution(x, duration, elements, delta, 1.0, v), duration,
                       revs)
