"""The costate current law: the current that moves the targeted elements fastest towards the goal.

At the state y and time t the rates of the elements per ampere are b(y, t) = Gauss's equations of
the force per ampere (L / m) e_r x B(r, t), B on the ONBOARD field model (``field_t``), on the
osculating elements of y (rows as ``numerical_average.gauss_rates``: the paper's order
(a, e, omega, i, Omega), or ``nodal`` (a, e cos omega, e sin omega, i, Omega)), with nu measured
from a given perigee omega_m if one is given: u - omega_m, u the osculating argument of latitude.
With e ~ 1e-3 J2's short-period terms move the osculating perigee all around the orbit, so the e
row's cos nu taken from it no longer acts on the mean eccentricity the guidance steers (the
environment-aware plans give the predicted mean perigee, as their Eq. 11 laws fly it:
``mean_perigee_law``); the nodal rows depend on u alone, to order e. With the costates
lambda (one per row; zero on rows not steered) the switching function is s = lambda . b and the
command is

- K finite: I = clip(K s) into the band (an energy-weighted law that saturates; K s in A);
- K = inf: the band's end with the sign of s (the time-optimal bang-bang of ``costate.least_tof``),

where the band [I_lo(V_emf), I_hi(V_emf)] is ``tether_circuit.current_band_a``: |I| <= I_max and the
supply's peak power I (I R - V_emf) <= P_max, V_emf on the same onboard model.

On the paper's aligned dipole and a circular orbit, b is a combination of (1, cos u, sin u, cos 2u,
sin 2u), so the linear law lambda . b is Eq. 11 with X = C^T lambda (a test shows it). Units: km,
s, rad, A, V, W.
"""

import math

import numpy as np
from numba import njit

from edt_core.physics.available_band import available_band_a
from edt_core.physics.elements import cartesian_to_elements, orbit_angles
from edt_core.physics.environment import emf_and_field
from edt_core.physics.numerical_average import gauss_rates, rsw_axes
from edt_core.physics.tether_circuit import BOUND_CURRENT, BOUND_NONE, BOUND_POWER, current_band_a

OSCULATING_PERIGEE: float = math.nan
"""The ``perigee_rad`` of :func:`instant_rates` that measures nu from the osculating perigee."""


@njit(cache=True)
def instant_rates(y: np.ndarray, t_s: float, params: np.ndarray, env: np.ndarray,
                  nodal: bool, perigee_rad: float = OSCULATING_PERIGEE) -> tuple:
    """(b, V_emf): b[5] the instantaneous element rates per ampere [element/s per A] at the
    inertial state ``y`` [km, km/s] and time ``t_s``, V_emf [V] there, both on the model
    ``params``, ``env``; nu (and omega) measured from ``perigee_rad`` [rad] unless it is
    ``OSCULATING_PERIGEE`` (NaN)."""
    mu = params[0]
    el = cartesian_to_elements(y[:3], y[3:], mu)
    elements = np.array([el[0], el[1], el[2], el[3], el[4]])
    cos_nu, sin_nu, cos_u, sin_u = orbit_angles(y[0], y[1], y[2], y[3], y[4], y[5], mu)
    if not math.isnan(perigee_rad):
        elements[4] = perigee_rad
        cw, sw = math.cos(perigee_rad), math.sin(perigee_rad)
        cos_nu, sin_nu = cos_u * cw + sin_u * sw, sin_u * cw - cos_u * sw
    rn = math.sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2])
    erx, ery, erz, esx, esy, esz, ewx, ewy, ewz = rsw_axes(y)
    emf, bx, by, bz = emf_and_field(y, t_s, params, env)
    k_force = params[2] / params[3]
    fx = k_force * (ery * bz - erz * by)
    fy = k_force * (erz * bx - erx * bz)
    fz = k_force * (erx * by - ery * bx)
    geo = np.empty((1, 5))
    geo[0, 0], geo[0, 1], geo[0, 2], geo[0, 3], geo[0, 4] = rn, cos_nu, sin_nu, cos_u, sin_u
    force = np.empty((1, 1, 2))
    force[0, 0, 0] = fx * esx + fy * esy + fz * esz
    force[0, 0, 1] = fx * ewx + fy * ewy + fz * ewz
    return gauss_rates(elements, mu, geo, force, nodal)[0, 0], emf


def band_bound(current_a: float, emf_v: float, resistance_ohm: float, current_limit_a: float,
               power_limit_w: float) -> int:
    """Which limit a command at an end of the band sits on (``tether_circuit``'s BOUND_*): the
    ends are feasible, so ``clip_current`` reports them as unclipped."""
    if abs(current_a) == current_limit_a:
        return BOUND_CURRENT
    lo, hi = current_band_a(emf_v, resistance_ohm, current_limit_a, power_limit_w)
    return BOUND_POWER if current_a in (lo, hi) else BOUND_NONE


@njit(cache=True)
def command_a(switching: float, gain: float, lo_a: float, hi_a: float) -> float:
    """The command of the switching value s within [lo, hi]: clip(K s), or for K = inf the end
    with the sign of s (0, inside every band, where s is exactly 0)."""
    if math.isinf(gain):
        if switching > 0.0:
            return hi_a
        if switching < 0.0:
            return lo_a
        return min(max(0.0, lo_a), hi_a)
    return min(max(gain * switching, lo_a), hi_a)


@njit(cache=True)
def costate_current_a(costates: np.ndarray, gain: float, y: np.ndarray, t_s: float,
                      params: np.ndarray, env: np.ndarray, resistance_ohm: float,
                      current_limit_a: float, power_limit_w: float, nodal: bool,
                      emf_scale: float = 1.0, emf_bias_v: float = 0.0,
                      perigee_rad: float = OSCULATING_PERIGEE) -> tuple:
    """(I [A], s, V_emf [V]) of the costate law with ``costates`` (5, rows as :func:`instant_rates`,
    nu from ``perigee_rad``) and K = ``gain`` at the state ``y``, all on the model (``params``,
    ``env``, the limits), the band taken at the model's V_emf times ``emf_scale`` plus
    ``emf_bias_v`` (``supply_estimate``)."""
    rates, emf = instant_rates(y, t_s, params, env, nodal, perigee_rad)
    emf = emf_scale * emf + emf_bias_v
    s = 0.0
    for k in range(5):
        if costates[k] != 0.0:
            s += costates[k] * rates[k]
    lo, hi = available_band_a(*current_band_a(emf, resistance_ohm, current_limit_a, power_limit_w), y, t_s,
                              params, env, power_limit_w)
    return command_a(s, gain, lo, hi), s, emf
