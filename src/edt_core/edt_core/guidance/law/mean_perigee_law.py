"""The environment-aware scheme's law in the sampled controller: Eq. 11 with nu measured from the
mean perigee.

With e ~ 1e-3 J2's short-period terms move the *osculating* perigee all around the orbit, so the
law's cos nu and sin nu, if taken from the osculating nu, no longer act on the mean eccentricity
vector. The law of an aware plan (``aware.plan``) is therefore flown with nu = u - omega_m(t), u the
osculating argument of latitude and omega_m the predicted mean perigee:
``dop853.MODE_MEAN_PERIGEE`` in continuous current, :func:`sampled_mean_perigee_law_a` in the
sampled controller (``CurrentController``).

Units: km, s, A, rad.
"""

import numpy as np
from numba import njit

from edt_core.guidance.law.current_law import Elements, eq11_a, hold_gains, true_anomaly_after
from edt_core.guidance.law.law import mean_perigee_rad


@njit(cache=True)
def sampled_mean_perigee_law_a(x_a: np.ndarray, elements: Elements, t_s: float,
                               control_period_s: float, current_limit_a: float, argp_ref_rad: float,
                               argp_rate_rad_s: float, t_ref_s: float) -> tuple[float, float]:
    """The current to hold over one control period for the mean-perigee law X with
    omega_m(t) = argp_ref + argp_rate (t - t_ref): evaluated at the predicted mid-period (Kepler)
    with the harmonics divided by the sinc of their phase advance over the period (as
    ``current_law.sampled_current_a``, compiled as it is). Returns (clipped to the current limit,
    unclipped) [A]."""
    a_km, e, argp, nu = elements[0], elements[1], elements[4], elements[5]
    if not (a_km > 0.0 and 0.0 <= e < 1.0):  # not a bound orbit: nothing the law can do
        return 0.0, 0.0
    nu_mid = true_anomaly_after(e, nu, 0.5 * control_period_s, a_km)
    gain_1, gain_2 = hold_gains(a_km, e, nu_mid, control_period_s)
    u_mid = argp + nu_mid
    argp_m = mean_perigee_rad(argp_ref_rad, argp_rate_rad_s, t_ref_s, t_s + 0.5 * control_period_s)
    law = eq11_a(x_a, u_mid - argp_m, 2.0 * u_mid, gain_1, gain_2)
    return min(max(law, -current_limit_a), current_limit_a), law
