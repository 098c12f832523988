"""Dipole field (Eq. 3) and tether force (Eqs. 1, 2 and 5) in the core's units.

With the tether along the local vertical, I = I e_r (Eq. 2), and B of Eq. 3,
F = L I e_r x B = (L I mu_m / r^3) (e_r x e_m), since e_r x e_r = 0. Divided by the mass this is an
acceleration in km/s^2 when L is in km (see the package docstring).
"""

import math

import numpy as np
from numba import njit


@njit(cache=True)
def dipole_field_t(r_km: np.ndarray, dipole_axis: np.ndarray, mu_m_t_km3: float) -> np.ndarray:
    """Magnetic field B [T] of a centred dipole with unit axis e_m at position r [km] (Eq. 3)."""
    rn = math.sqrt(r_km[0] ** 2 + r_km[1] ** 2 + r_km[2] ** 2)
    e_r = r_km / rn
    return (mu_m_t_km3 / rn**3) * (dipole_axis - 3.0 * (dipole_axis @ e_r) * e_r)


@njit(cache=True)
def tether_acceleration_km_s2(r_km: np.ndarray, current_a: float, mass_kg: float,
                              tether_length_km: float, dipole_axis: np.ndarray,
                              mu_m_t_km3: float) -> np.ndarray:
    """Acceleration F/m [km/s^2] of a vertical tether carrying current_a [A] (Eqs. 1, 2, 5)."""
    rn = math.sqrt(r_km[0] ** 2 + r_km[1] ** 2 + r_km[2] ** 2)
    scale = tether_length_km * current_a * mu_m_t_km3 / (mass_kg * rn**4)
    return scale * np.cross(r_km, dipole_axis)
