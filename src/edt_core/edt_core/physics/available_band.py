"""The current band limited by the plasma's availability, on a model that carries an ionosphere.

A model (``PlantModel.env``) with the ``plasma_environment`` block bounds the band's passive end
(the currents that flow with the motional EMF) by the average current the bare tether collects
there with its supply aiding the EMF within the band's power limit
(``plasma_environment.available_current_a``, the truth's own cap): the costate law commands within
it and the bound (``guidance.costate.least_tof``) takes each cell's band within it, so that the
bound of a plant flown with that ionosphere remains a bound. Against the EMF the band is the supply's
(``tether_circuit.current_band_a``).
"""

import numpy as np
from numba import njit

from edt_core.physics.environment import ENV_OMEGA, ENV_SIZE, ENV_THETA0, emf_and_field, plasma_rate_rad_s
from edt_core.physics.numerical_average import orbit_samples, phase_offsets_s
from edt_core.physics.plasma_environment import available_current_a


@njit(cache=True)
def available_band_a(lo_a: float, hi_a: float, y: np.ndarray, t_s: float, params: np.ndarray,
                     env: np.ndarray, power_limit_w: float) -> tuple:
    """(lo, hi) [A] with the passive end within the plasma's availability at the state y, time t_s,
    the supply aiding within ``power_limit_w`` [W] (the band's; unchanged on a model without the
    ionosphere block)."""
    if env.size <= ENV_SIZE:
        return lo_a, hi_a
    _, bx, by, bz = emf_and_field(y, t_s, params, env)
    rate = plasma_rate_rad_s(env)
    return (available_current_a(lo_a, y, t_s, params, env, ENV_SIZE, env[ENV_THETA0], env[ENV_OMEGA],
                                rate, bx, by, bz, power_limit_w),
            available_current_a(hi_a, y, t_s, params, env, ENV_SIZE, env[ENV_THETA0], env[ENV_OMEGA],
                                rate, bx, by, bz, power_limit_w))


@njit(cache=True)
def available_band_grid(lo: np.ndarray, hi: np.ndarray, elements: np.ndarray, t_s: float,
                        params: np.ndarray, env: np.ndarray, power_limit_w: float) -> tuple:
    """``lo``, ``hi`` [A] of shape (n_theta, n_u) (the cells of ``numerical_average.force_grid``
    at ``elements`` and ``t_s``) with each cell's passive end within the availability there."""
    n_theta, n_u = lo.shape
    out_lo = lo.copy()
    out_hi = hi.copy()
    if env.size <= ENV_SIZE:
        return out_lo, out_hi
    _, t_orbit, _, y, _, _ = orbit_samples(elements, params[0], n_u, False)
    offsets = phase_offsets_s(env, n_theta)
    for k in range(n_u):
        for j in range(n_theta):
            out_lo[j, k], out_hi[j, k] = available_band_a(lo[j, k], hi[j, k], y[k],
                                                          t_s + t_orbit[k] + offsets[j], params, env,
                                                          power_limit_w)
    return out_lo, out_hi
