"""Evaluation of the current law of Eq. 11: on grids, for one sampled control period, and continuously.

The per-step functions (:func:`sampled_current_a` and what it calls) are compiled with numba: the
controller evaluates them every control step, and one compiled call costs a fraction of the
interpreted tree of small functions (on the graph's critical path, where every microsecond is a
lockstep step's). Powers are written with float exponents (``a**3.0``), which compile to the C
library's ``pow`` as CPython's ``a**3`` does.
"""

import math

import numpy as np
from numba import njit

from edt_core.guidance.law.law import Law, LawForm, mean_perigee_rad
from edt_core.physics.constants import MU_EARTH_KM3_S2
from edt_core.physics.dop853 import law_current_a, overdriven_current_a
from edt_core.physics.elements import orbit_angles

Elements = np.ndarray | tuple[float, ...]
"""Osculating ``[a_km, e, i, Omega, omega, nu]`` (rad): an array, or the tuple the controller node
reads from the message's bytes (each compiles once)."""


def law_current_grid_a(x_a: np.ndarray, nu_rad: np.ndarray, argp_rad: np.ndarray) -> np.ndarray:
    """Eq. 11 on a grid: I[j, k] at nu_rad[k] and argp_rad[j] [A]."""
    nu = np.asarray(nu_rad)[None, :]
    two_u = 2.0 * (nu + np.asarray(argp_rad)[:, None])
    return (x_a[0] + x_a[1] * np.cos(nu) + x_a[2] * np.sin(nu)
            + x_a[3] * np.cos(two_u) + x_a[4] * np.sin(two_u))


def enumeration_grid(argp_rad: float, delta_argp_rad: float,
                     step_rad: float) -> tuple[np.ndarray, np.ndarray]:
    """The I_max enumeration grid: nu over [0, 2 pi) and omega from omega to omega + Delta omega."""
    nu = np.arange(0.0, 2.0 * math.pi - 0.5 * step_rad, step_rad)
    n_argp = max(2, int(math.ceil(abs(delta_argp_rad) / step_rad)) + 1)
    argp = argp_rad + np.linspace(0.0, delta_argp_rad, n_argp)
    return nu, argp


def max_abs_current_a(x_a: np.ndarray, argp_rad: float, delta_argp_rad: float,
                      step_rad: float) -> float:
    """I_max of Eq. 16 by enumeration over the grid of :func:`enumeration_grid` [A]."""
    nu, argp = enumeration_grid(argp_rad, delta_argp_rad, step_rad)
    return float(np.max(np.abs(law_current_grid_a(x_a, nu, argp))))


@njit(cache=True)
def true_anomaly_after(e: float, nu_rad: float, dt_s: float, a_km: float) -> float:
    """True anomaly dt_s later on the unperturbed Keplerian orbit (Kepler's equation by Newton)."""
    n = math.sqrt(MU_EARTH_KM3_S2 / a_km**3.0)
    ecc_anom = 2.0 * math.atan2(math.sqrt(1.0 - e) * math.sin(nu_rad / 2.0),
                                math.sqrt(1.0 + e) * math.cos(nu_rad / 2.0))
    mean_anom = ecc_anom - e * math.sin(ecc_anom) + n * dt_s
    ecc_anom = mean_anom
    for _ in range(30):
        step = (ecc_anom - e * math.sin(ecc_anom) - mean_anom) / (1.0 - e * math.cos(ecc_anom))
        ecc_anom -= step
        if abs(step) < 1e-15:
            break
    return 2.0 * math.atan2(math.sqrt(1.0 + e) * math.sin(ecc_anom / 2.0),
                            math.sqrt(1.0 - e) * math.cos(ecc_anom / 2.0))


@njit(cache=True)
def _sinc(x: float) -> float:
    return 1.0 if abs(x) < 1e-8 else math.sin(x) / x


@njit(cache=True)
def eq11_a(x_a: np.ndarray, nu_rad: float, two_u_rad: float, gain_1: float = 1.0,
           gain_2: float = 1.0) -> float:
    """Eq. 11, X1 + g1 (X2 cos nu + X3 sin nu) + g2 (X4 cos 2u + X5 sin 2u) [A], with the gains of
    a sampled hold (:func:`hold_gains`; 1 for the continuous law). ``nu_rad`` is the angle of the
    first harmonic: the true anomaly, or u minus the mean perigee for the mean-perigee law."""
    return (x_a[0] + gain_1 * (x_a[1] * math.cos(nu_rad) + x_a[2] * math.sin(nu_rad))
            + gain_2 * (x_a[3] * math.cos(two_u_rad) + x_a[4] * math.sin(two_u_rad)))


@njit(cache=True)
def hold_gains(a_km: float, e: float, nu_mid_rad: float, control_period_s: float) -> tuple[float, float]:
    """(1 / sinc(w dt / 2), 1 / sinc(w dt)) for the first and second harmonics of u held over one
    control period, w = dnu/dt at mid-period (see :func:`sampled_current_a`)."""
    # rate of nu at mid-period, h / r^2 = n (1 + e cos nu)^2 / (1 - e^2)^(3/2)
    rate = (math.sqrt(MU_EARTH_KM3_S2 / a_km**3.0) * (1.0 + e * math.cos(nu_mid_rad)) ** 2.0
            / (1.0 - e * e) ** 1.5)
    half_angle = 0.5 * rate * control_period_s
    return 1.0 / _sinc(half_angle), 1.0 / _sinc(2.0 * half_angle)


@njit(cache=True)
def sampled_current_a(x_a: np.ndarray, elements: Elements, control_period_s: float,
                      current_limit_a: float, overdrive: float = 1.0) -> tuple[float, float]:
    """Current to hold over one control period: Eq. 11 at the predicted mid-period, times the
    overdrive K (1: the paper's law; inf: the sign law) and clipped to the limit.

    Evaluating at the middle of the period instead of its start removes the lag of n dt / 2 in
    the phase of the harmonics. A value held for dt couples to a harmonic of angular rate w
    (w = dnu/dt for nu, twice that for 2u) only through that harmonic's average over the period, which is
    sinc(w dt / 2) of its mid-period value; the harmonics of the law are therefore divided by that
    factor, so that the held sequence has the secular effect of the continuous law (exactly, on a
    circular orbit). Returns (current to hold, unclipped value K law) [A]; for the sign law the
    unclipped value is the law itself.

    The sign law (K = inf) is held as its exact average over the period instead: +-limit, and in
    a period where the law changes sign, limit times the fraction of the period it is positive
    minus the fraction it is negative (crossings located on the Keplerian arc by bisection). Its
    jumps otherwise land on the control grid, which at 60 s periods biases the secular rates by
    ~1e-3 of their size.
    """
    a_km, e, argp, nu = elements[0], elements[1], elements[4], elements[5]
    nu_mid = true_anomaly_after(e, nu, 0.5 * control_period_s, a_km)
    gain_1, gain_2 = hold_gains(a_km, e, nu_mid, control_period_s)
    law = eq11_a(x_a, nu_mid, 2.0 * (nu_mid + argp), gain_1, gain_2)
    if overdrive == 1.0:
        return min(max(law, -current_limit_a), current_limit_a), law
    if math.isinf(overdrive):
        return _sign_law_average_a(x_a, e, nu, argp, a_km, control_period_s, current_limit_a), law
    return overdriven_current_a(law, overdrive, current_limit_a), overdrive * law


SIGN_LAW_PROBES: int = 8
"""Sub-intervals of a control period on which the sign law's crossings are bracketed [-]."""


@njit(cache=True)
def _law_on_arc_a(x_a: np.ndarray, e: float, nu_rad: float, argp_rad: float, a_km: float,
                  t_s: float) -> float:
    """Eq. 11 t_s after the state at nu_rad, along the Keplerian arc [A]."""
    nu_t = true_anomaly_after(e, nu_rad, t_s, a_km) if t_s > 0.0 else nu_rad
    return eq11_a(x_a, nu_t, 2.0 * (nu_t + argp_rad))


@njit(cache=True)
def _sign_law_average_a(x_a: np.ndarray, e: float, nu_rad: float, argp_rad: float, a_km: float,
                        dt_s: float, limit_a: float) -> float:
    """Time average over [0, dt] of limit * sign(law) along the Keplerian arc from nu_rad."""
    times = np.empty(SIGN_LAW_PROBES + 1)
    values = np.empty(SIGN_LAW_PROBES + 1)
    for k in range(SIGN_LAW_PROBES + 1):
        times[k] = dt_s * k / SIGN_LAW_PROBES
        values[k] = _law_on_arc_a(x_a, e, nu_rad, argp_rad, a_km, times[k])
    if np.all(values > 0.0):
        return limit_a
    if np.all(values < 0.0):
        return -limit_a
    signed_time = 0.0
    for k in range(SIGN_LAW_PROBES):
        lo, hi, f_lo, f_hi = times[k], times[k + 1], values[k], values[k + 1]
        if f_lo * f_hi >= 0.0:
            signed_time += (hi - lo) * math.copysign(1.0, f_lo + f_hi) if f_lo + f_hi else 0.0
            continue
        left, right = lo, hi
        for _ in range(40):
            mid = 0.5 * (left + right)
            if (_law_on_arc_a(x_a, e, nu_rad, argp_rad, a_km, mid) > 0.0) == (f_lo > 0.0):
                left = mid
            else:
                right = mid
        cross = 0.5 * (left + right)
        signed_time += math.copysign(cross - lo, f_lo) + math.copysign(hi - cross, f_hi)
    return limit_a * signed_time / dt_s


def continuous_current_a(law: Law, state: np.ndarray, t_s: float, mu: float) -> float:
    """An Eq. 11 ``law`` at the inertial ``state`` [km, km/s] and time ``t_s`` as the plant's
    continuous mode flies it: clip(K law) to its limit (K = inf: the sign law, 0 where the law is
    0), with nu from the mean perigee for a mean-perigee law [A]."""
    cos_nu, sin_nu, cos_u, sin_u = orbit_angles(*state, mu)
    if law.form == LawForm.MEAN_PERIGEE:
        argp_m = mean_perigee_rad(law.argp_ref_rad, law.argp_rate_rad_s, law.t_start_s, t_s)
        cw, sw = math.cos(argp_m), math.sin(argp_m)
        cos_nu, sin_nu = cos_u * cw + sin_u * sw, sin_u * cw - cos_u * sw
    value = law_current_a(np.asarray(law.x_a, dtype=float), cos_nu, sin_nu, cos_u, sin_u)
    return overdriven_current_a(value, law.gain, law.current_limit_a)
