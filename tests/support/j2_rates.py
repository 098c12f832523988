"""Secular rates of the node and the perigee under J2, in closed form (an independent truth).

Vallado, Fundamentals of Astrodynamics and Applications, Eqs. 9-41 and 9-42 (first order in J2,
mean elements), with p = a (1 - e^2) and n = sqrt(mu / a^3):
  dOmega/dt = -(3/2) n J2 (R / p)^2 cos i
  domega/dt = (3/2) n J2 (R / p)^2 (2 - (5/2) sin^2 i)
"""

import math

from support.constants import J2, MU, R_J2_KM

SOLAR_YEAR_S = 365.2421897 * 86400.0
"""The tropical year [s]: a sun-synchronous node turns 2 pi in it."""


def nodal_rate(a_km: float, e: float, inclination_rad: float) -> float:
    """dOmega/dt [rad/s]."""
    n = math.sqrt(MU / a_km**3)
    p = a_km * (1.0 - e * e)
    return -1.5 * n * J2 * (R_J2_KM / p) ** 2 * math.cos(inclination_rad)


def apsidal_rate(a_km: float, e: float, inclination_rad: float) -> float:
    """domega/dt [rad/s]."""
    n = math.sqrt(MU / a_km**3)
    p = a_km * (1.0 - e * e)
    return 1.5 * n * J2 * (R_J2_KM / p) ** 2 * (2.0 - 2.5 * math.sin(inclination_rad) ** 2)
