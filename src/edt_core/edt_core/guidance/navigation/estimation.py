"""Onboard estimation of the mean elements from noisy navigation fixes (a batch fit over a
revolution). After a coast the coast's orbit itself is fitted to its fixes (``orbit_fit``, far
sharper); this module's per-fix average serves after a law, when the orbit is not the model's alone.

One fix gives mean elements with the full navigation noise (GPS-grade 0.05 m/s is ~0.1 km of a).
The mean elements are the osculating ones averaged over a draconic revolution
(``mean_elements``); here that average is taken over the *measured* fixes of the last revolution
instead of over a propagated orbit: each fix's osculating (a, e cos omega, e sin omega, i, Omega)
is moved to the estimation time with the known secular rates (J2's drift of Omega and omega), and a
constant plus the revolution's harmonics (plus a straight line if a tether law was flown: its
secular change, free elements included, is fitted, not assumed) is fitted to the moved values by
least squares (the constant is the mean). The
noise of N independent fixes averages down as 1/sqrt(N); the J2 short-period terms average out
over the whole revolution as in ``mean_elements``.

The planner works from an inertial state, so :func:`estimated_state` turns the estimate into one:
the latest fix with its elements shifted by the estimate minus that fix's own mean elements (the
mean-from-osculating map is the identity to first order), so that its mean elements are the
estimate. Units: km, s, rad.
"""

import math
from collections.abc import Callable, Sequence

import numpy as np

from edt_core.guidance.aware.drift import draconic_period_s, measured_offsets
from edt_core.guidance.aware.plan import AwarePlan, law_vector
from edt_core.guidance.forward_difference import forward_difference_jacobian
from edt_core.guidance.navigation.orbit_fit import STEP, fitted_state_and_covariance
from edt_core.guidance.onboard_model import PlantModel
from edt_core.physics.elements import cartesian_to_elements, elements_to_cartesian, wrap_2pi
from edt_core.physics.mean_elements import mean_elements, mean_elements_under_law
from edt_core.physics.navigation import Fix


def _nonsingular(state: np.ndarray, mu: float) -> tuple[np.ndarray, float]:
    """(a, e cos omega, e sin omega, i, Omega) and u of an inertial state."""
    el = cartesian_to_elements(state[:3], state[3:], mu)
    return np.array([el[0], el[1] * math.cos(el[4]), el[1] * math.sin(el[4]), el[2], el[3]]), el[4] + el[5]


def _classical(ns: np.ndarray) -> np.ndarray:
    """[a, e, i, Omega, omega] of (a, e cos omega, e sin omega, i, Omega)."""
    return np.array([ns[0], math.hypot(ns[1], ns[2]), ns[3], wrap_2pi(ns[4]),
                     wrap_2pi(math.atan2(ns[2], ns[1]))])


HARMONICS: int = 4
"""Harmonics of the revolution fitted beside the mean (J2's short-period terms are at 1 to 3) [-]."""


def window_mean(fixes: Sequence[Fix], t_s: float, mu: float, period_s: float, raan_rate_rad_s: float = 0.0,
                argp_rate_rad_s: float = 0.0, trend: bool = False) -> np.ndarray:
    """The mean elements [a, e, i, Omega, omega] at ``t_s``: a least-squares fit of the fixes'
    osculating non-singular elements (a, e cos omega, e sin omega, i, Omega), each moved from its
    time to ``t_s`` with J2's secular rates (``raan_rate_rad_s``, ``argp_rate_rad_s``), by a
    constant plus :data:`HARMONICS` harmonics of the draconic ``period_s`` (and, with ``trend``,
    a straight line in time: a tether's law was flown, whose secular change is fitted, not
    assumed). The constant is the average over a revolution (the mean) at ``t_s`` also where the
    fixes do not fill whole revolutions exactly or some were lost; the trend doubles its noise
    sigma. The fixes should span one revolution or more."""
    if len(fixes) < 2 * HARMONICS + 2:
        raise ValueError(f"fixes: need at least {2 * HARMONICS + 2}, got {len(fixes)}")
    rows = np.empty((len(fixes), 5))
    times = np.empty(len(fixes))
    for k, fix in enumerate(fixes):
        ns, _ = _nonsingular(fix.state, mu)
        dt = t_s - fix.t_s
        turn = argp_rate_rad_s * dt
        c, s = math.cos(turn), math.sin(turn)
        ns[1], ns[2] = c * ns[1] - s * ns[2], s * ns[1] + c * ns[2]
        ns[4] += raan_rate_rad_s * dt
        rows[k] = ns
        times[k] = fix.t_s
    rows[:, 4] = rows[0, 4] + np.remainder(rows[:, 4] - rows[0, 4] + math.pi, 2.0 * math.pi) - math.pi
    phase = 2.0 * math.pi * (times - t_s) / period_s
    design = np.column_stack([np.ones_like(phase)] + ([phase] if trend else [])
                             + [f(k * phase) for k in range(1, HARMONICS + 1) for f in (np.cos, np.sin)])
    coefficients = np.linalg.lstsq(design, rows, rcond=None)[0]
    return _classical(coefficients[0])


def estimated_state(latest: np.ndarray, estimate: np.ndarray, mu: float,
                    mean_of: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
    """The inertial state whose mean elements (``mean_of``, [a, e, i, Omega, omega, ...]) are
    ``estimate`` [a, e, i, Omega, omega]: ``latest`` with its osculating non-singular elements
    shifted by the estimate minus ``mean_of(latest)``, its argument of latitude kept."""
    ns, u = _nonsingular(np.asarray(latest, dtype=float), mu)
    own = np.asarray(mean_of(latest), dtype=float)
    ns_est = np.array([estimate[0], estimate[1] * math.cos(estimate[4]), estimate[1] * math.sin(estimate[4]),
                       estimate[2], estimate[3]])
    ns_own = np.array([own[0], own[1] * math.cos(own[4]), own[1] * math.sin(own[4]), own[2], own[3]])
    shift = ns_est - ns_own
    shift[4] = math.remainder(shift[4], 2.0 * math.pi)
    shifted = _classical(ns + shift)
    elements = np.array([*shifted, wrap_2pi(u - shifted[4])])
    r, v = elements_to_cartesian(elements, mu)
    return np.concatenate([r, v])


def fits_secular_change(previous, model: PlantModel) -> bool:
    """True if the fit after ``previous`` (the plan flown before) fits a straight line in time
    besides the mean (:func:`window_mean`'s ``trend``): after an Eq. 11 law, and after the costate
    law's segments where the supply's power limit is finite. The costate law's bang-bang raises a
    by its full rate over the window, whose average lags the mean now by half of it; without a
    power limit its flights keep the average (docs/results_campaign.md measures both)."""
    if getattr(previous, "kind", None) not in ("main", "trim"):
        return False
    return isinstance(previous, AwarePlan) or math.isfinite(model.power_limit_w)


def estimate_state(fixes: Sequence[Fix], t_s: float, latest: np.ndarray, model: PlantModel,
                   previous) -> np.ndarray:
    """The state the planner is given at a segment start at ``t_s`` after ``previous``
    (:func:`estimate_with_covariance`'s state)."""
    return estimate_with_covariance(fixes, t_s, latest, model, previous)[0]


def estimate_with_covariance(fixes: Sequence[Fix], t_s: float, latest: np.ndarray, model: PlantModel,
                             previous) -> tuple[np.ndarray, np.ndarray | None]:
    """(the state the planner is given at a segment start at ``t_s`` after ``previous`` (the plan
    flown before: an ``AwarePlan``, a costate plan, or None), its 6 x 6 covariance [km, km/s] where
    the fit gives one, else None). After a coast: the coast's orbit fitted to all its fixes
    (``orbit_fit.fitted_state_and_covariance``). After a law (Eq. 11's or the costate law's, main or
    trim): ``latest`` (the measured state now) carrying the mean elements fitted
    (:func:`window_mean`) to the fixes of the last revolution, with the J2 drift removed and the
    law's secular change fitted as :func:`fits_secular_change` says; the mean under an Eq. 11 law,
    the current-off mean (which the costate law's planner steers) otherwise. Too few fixes (the
    first segment): ``latest`` as it is."""
    mu = float(model.params[0])
    osc = cartesian_to_elements(np.asarray(latest[:3], dtype=float), np.asarray(latest[3:], dtype=float), mu)
    period_s = draconic_period_s(osc, model)
    kind = getattr(previous, "kind", None)
    window_s = previous.duration_s if kind == "coast" else period_s
    window = [f for f in fixes if t_s - window_s - 1e-9 <= f.t_s <= t_s + 1e-9]
    if len(window) < 2 * HARMONICS + 2:
        return np.array(latest, dtype=float), None
    if kind == "coast":  # one trajectory: fit it, not each fix
        return fitted_state_and_covariance(window, t_s, model.params, model.env)
    flown = fits_secular_change(previous, model)
    if flown and isinstance(previous, AwarePlan):
        # the fit under an Eq. 11 law is the mean under it (its short-period response included)
        def mean_of(state: np.ndarray) -> np.ndarray:
            return mean_elements_under_law(state, t_s, model.params, model.env, law_vector(previous))
    else:
        def mean_of(state: np.ndarray) -> np.ndarray:
            return mean_elements(state, t_s, model.params, model.env)
    # the drift is removed with the rates at the mean elements (the osculating a is km off) and,
    # once, with the measured ones (first order misses the J2^2 terms): first estimate, then refit
    raan_rate, argp_rate, _ = model.j2_rates(osc[0], osc[1], osc[2])
    estimate = window_mean(window, t_s, mu, period_s, raan_rate, argp_rate, flown)
    measured = measured_offsets(estimated_state(latest, estimate, mu, mean_of), t_s, model)
    raan_rate, argp_rate, _ = measured.j2_rates(estimate[0], estimate[1], estimate[2])
    estimate = window_mean(window, t_s, mu, period_s, raan_rate, argp_rate, flown)
    return estimated_state(latest, estimate, mu, mean_of), None


def mean_element_sigma(state: np.ndarray, t_s: float, covariance: np.ndarray,
                       model: PlantModel) -> np.ndarray:
    """The 1-sigma [a, e, i, Omega, omega] (km, -, rad) of the current-off mean elements of the
    inertial ``state`` at ``t_s`` whose covariance is ``covariance`` [km, km/s]: sqrt(diag(J C
    J^T)), J the mean elements' sensitivity to the state by forward differences (steps as the
    coast fit's, ``orbit_fit.STEP``; the map is linear at navigation-noise scale)."""
    state = np.asarray(state, dtype=float)
    base = mean_elements(state, t_s, model.params, model.env)[:5]
    steps = [STEP[0]] * 3 + [STEP[1]] * 3

    def change(moved: np.ndarray) -> np.ndarray:
        out = mean_elements(moved, t_s, model.params, model.env)[:5] - base
        out[3:] = np.remainder(out[3:] + math.pi, 2.0 * math.pi) - math.pi
        return out

    sensitivity = forward_difference_jacobian(change, state, np.zeros(5), steps, spans=steps)
    return np.sqrt(np.maximum(np.diag(sensitivity @ covariance @ sensitivity.T), 0.0))
