"""The tether as an electric circuit: resistance, motional EMF, supply power and the limits.

Sign conventions (the paper's: a positive current flows along +e_r, away from the Earth, Eq. 2):

- **Motional EMF** V_emf = L (v_rel x B) . e_r [V]: the EMF induced along the tether from its lower
  to its upper end by its motion relative to the plasma (v_rel = v in the inertial plasma frame, or
  v - omega_E x r when the plasma co-rotates with the Earth). V_emf > 0 drives a positive current.
- **Supply power** P = I (I R - V_emf) [W]: what the vehicle's power system must deliver to make the
  current I flow (I^2 R lost in the tether, -I V_emf exchanged with the orbit). The supply voltage,
  in the direction of I, is V_supply = I R - V_emf.
  * P > 0: the supply delivers power. Always so when I opposes the EMF (I V_emf < 0): that is the
    *thrust* (motor) mode, which adds orbital energy L I (e_r x B) . v_rel - and costs power.
  * P < 0: power is harvested. Possible only with the EMF (0 < I V_emf and |I| < |V_emf| / R): the
    *drag* (generator) mode, in which the orbit loses energy.
  Contactor and plasma-sheath impedances are not modelled (they add to R).
- **Limits**: |I| <= I_limit and P <= P_max (peak supply power). The feasible set of currents is an
  interval that always contains 0 (P(0) = 0); a commanded current outside it is clipped to its
  nearer end (:func:`clip_current`). The power roots are pulled towards zero by a relative
  ``POWER_MARGIN`` so that rounding can never put P above P_max.

Units: V, A, ohm, W; the EMF is computed from km, km/s and T (factor 1e6: km * km/s * T = 1e6 V).
"""

import math

import numpy as np
from numba import njit

ALUMINIUM_RESISTIVITY_OHM_M: float = 2.8e-8
"""Resistivity of aluminium near room temperature [ohm m]."""
DEFAULT_CROSS_SECTION_MM2: float = 1.5
"""Default conductor cross-section of the tether [mm^2]."""
POWER_MARGIN: float = 1e-12
"""Relative shrink of the power-limited current interval (rounding guard) [-]."""

BOUND_NONE: int = 0
BOUND_CURRENT: int = 1
BOUND_POWER: int = 2
BOUND_PLASMA: int = 3
"""The plasma's collection (``plasma_environment``) set the current."""
BOUND_NAMES: tuple[str, ...] = ("none", "current", "power", "plasma")


def default_tether_resistance_ohm(tether_length_km: float,
                                  cross_section_mm2: float = DEFAULT_CROSS_SECTION_MM2,
                                  resistivity_ohm_m: float = ALUMINIUM_RESISTIVITY_OHM_M) -> float:
    """R = rho L / A [ohm]: 280 ohm for 15 km of 1.5 mm^2 aluminium."""
    return resistivity_ohm_m * tether_length_km * 1e3 / (cross_section_mm2 * 1e-6)


@njit(cache=True)
def motional_emf_v(rx: float, ry: float, rz: float, vx: float, vy: float, vz: float,
                   bx: float, by: float, bz: float, tether_length_km: float,
                   plasma_rotation_rad_s: float) -> float:
    """V_emf = L (v_rel x B) . e_r [V]; v_rel = v - w x r with w = (0, 0, plasma rotation rate).

    Position [km], velocity [km/s] and B [T] in the same inertial axes; the plasma rotation rate is
    0 for an inertial plasma, the Earth's rate for a co-rotating one.
    """
    wr = plasma_rotation_rad_s
    ux = vx + wr * ry
    uy = vy - wr * rx
    uz = vz
    rn = math.sqrt(rx * rx + ry * ry + rz * rz)
    cross_r = (uy * bz - uz * by) * rx + (uz * bx - ux * bz) * ry + (ux * by - uy * bx) * rz
    return 1e6 * tether_length_km * cross_r / rn


@njit(cache=True)
def supply_power_w(current_a: float, emf_v: float, resistance_ohm: float) -> float:
    """P = I (I R - V_emf) [W]; > 0 delivered by the supply, < 0 harvested."""
    return current_a * (current_a * resistance_ohm - emf_v)


@njit(cache=True)
def power_interval_a(emf_v: float, resistance_ohm: float, power_limit_w: float) -> tuple:
    """(lo, hi) [A]: the currents with P(I) <= power_limit_w (inf: no limit; a limit must be >= 0).

    P(I) = R I^2 - V I <= P_max between the roots (V -+ sqrt(V^2 + 4 R P_max)) / (2 R), written in
    the cancellation-free forms; with R = 0 the set is a half line. Shrunk by ``POWER_MARGIN``.
    """
    if not power_limit_w < math.inf:
        return -math.inf, math.inf
    p = power_limit_w * (1.0 - POWER_MARGIN)
    v = emf_v
    if resistance_ohm <= 0.0:
        if v > 0.0:
            return -p / v, math.inf
        if v < 0.0:
            return -math.inf, -p / v
        return -math.inf, math.inf
    disc = math.sqrt(v * v + 4.0 * resistance_ohm * p)
    if v >= 0.0:
        hi = (v + disc) / (2.0 * resistance_ohm)
        lo = -2.0 * p / (v + disc) if v + disc > 0.0 else 0.0
    else:
        lo = (v - disc) / (2.0 * resistance_ohm)
        hi = 2.0 * p / (disc - v)
    return lo * (1.0 - POWER_MARGIN), hi * (1.0 - POWER_MARGIN)


@njit(cache=True)
def current_band_a(emf_v: float, resistance_ohm: float, current_limit_a: float,
                   power_limit_w: float) -> tuple:
    """(lo, hi) [A]: the currents within |I| <= I_max and P(I) <= P_max at ``emf_v``
    (:func:`power_interval_a` within +-I_max; every law, planner and the controller clip into it)."""
    p_lo, p_hi = power_interval_a(emf_v, resistance_ohm, power_limit_w)
    return max(p_lo, -current_limit_a), min(p_hi, current_limit_a)


@njit(cache=True)
def current_band_grid_a(emf_v: np.ndarray, resistance_ohm: float, current_limit_a: float,
                        power_limit_w: float) -> tuple:
    """:func:`current_band_a` at every EMF of the contiguous 1-D ``emf_v``: (lo[n], hi[n]) [A]."""
    lo = np.empty(emf_v.size)
    hi = np.empty(emf_v.size)
    for k in range(emf_v.size):
        lo[k], hi[k] = current_band_a(emf_v[k], resistance_ohm, current_limit_a, power_limit_w)
    return lo, hi


def current_band_on_a(emf_v: np.ndarray, resistance_ohm: float, current_limit_a: float,
                      power_limit_w: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`current_band_a` on an array of EMFs of any shape: (lo, hi) of that shape [A]."""
    emf = np.asarray(emf_v, dtype=float)
    lo, hi = current_band_grid_a(np.ascontiguousarray(emf).ravel(), resistance_ohm, current_limit_a,
                                 power_limit_w)
    return lo.reshape(emf.shape), hi.reshape(emf.shape)


@njit(cache=True)
def _within_power(current_a: float, emf_v: float, resistance_ohm: float, power_limit_w: float) -> float:
    """``current_a`` pulled towards 0 until P(I) <= P_max holds in floating point (0 at worst)."""
    for _ in range(8):
        if current_a * (current_a * resistance_ohm - emf_v) <= power_limit_w:
            return current_a
        current_a *= 1.0 - 1e-9
    return 0.0


@njit(cache=True)
def clip_current(current_a: float, emf_v: float, resistance_ohm: float, current_limit_a: float,
                 power_limit_w: float) -> tuple:
    """Clip a commanded current into {|I| <= I_limit} and {P(I) <= P_max}; (current, bound).

    ``bound`` is BOUND_NONE (commanded value feasible), BOUND_CURRENT or BOUND_POWER (the limit
    that set the returned value; the current limit when both coincide). P_max = inf: no power limit.
    """
    p_lo, p_hi = power_interval_a(emf_v, resistance_ohm, power_limit_w)
    if current_a > current_limit_a or current_a > p_hi:
        if p_hi < current_limit_a:
            return _within_power(p_hi, emf_v, resistance_ohm, power_limit_w), BOUND_POWER
        return current_limit_a, BOUND_CURRENT
    if current_a < -current_limit_a or current_a < p_lo:
        if p_lo > -current_limit_a:
            return _within_power(p_lo, emf_v, resistance_ohm, power_limit_w), BOUND_POWER
        return -current_limit_a, BOUND_CURRENT
    return current_a, BOUND_NONE
