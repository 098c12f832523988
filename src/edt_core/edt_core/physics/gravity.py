"""Earth gravity beyond the point mass: the J2 zonal term and its first-order secular rates.

Frame: inertial, Z along the Earth's rotation axis (the equator of the epoch; precession and
nutation are ignored over a transfer). Units: km, s, rad.

Acceleration of the J2 term (potential U = -(mu/r) J2 (R/r)^2 P2(z/r)):
  a = -(3/2) J2 mu R^2 / r^5 [x (1 - 5 z^2/r^2), y (1 - 5 z^2/r^2), z (3 - 5 z^2/r^2)].

Secular rates to first order in J2 (mean elements; Vallado, Fundamentals of Astrodynamics, 9.41):
  dOmega/dt = -(3/2) n J2 (R/p)^2 cos i
  domega/dt = (3/4) n J2 (R/p)^2 (5 cos^2 i - 1)
  dM/dt     = n [1 + (3/4) J2 (R/p)^2 sqrt(1 - e^2) (3 cos^2 i - 1)]
with p = a (1 - e^2), n = sqrt(mu / a^3).
"""

import math

from numba import njit

J2_EARTH: float = 1.08262668e-3
"""Second zonal harmonic of the Earth's gravity field [-]."""
R_EARTH_J2_KM: float = 6378.137
"""Reference radius of J2 [km]."""


@njit(cache=True)
def j2_acceleration_km_s2(rx: float, ry: float, rz: float, mu: float, j2: float,
                          r_ref_km: float) -> tuple:
    """The J2 perturbing acceleration [km/s^2] at inertial position (rx, ry, rz) [km]."""
    r2 = rx * rx + ry * ry + rz * rz
    rn = math.sqrt(r2)
    zz = rz * rz / r2
    k = -1.5 * j2 * mu * r_ref_km * r_ref_km / (r2 * r2 * rn)
    return k * rx * (1.0 - 5.0 * zz), k * ry * (1.0 - 5.0 * zz), k * rz * (3.0 - 5.0 * zz)


def j2_secular_rates(a_km: float, e: float, inclination_rad: float, mu: float,
                     j2: float = J2_EARTH, r_ref_km: float = R_EARTH_J2_KM) -> tuple[float, float, float]:
    """(dOmega/dt, domega/dt, dM/dt) [rad/s] to first order in J2 (see the module docstring)."""
    n = math.sqrt(mu / a_km**3)
    p = a_km * (1.0 - e * e)
    k = j2 * (r_ref_km / p) ** 2
    ci = math.cos(inclination_rad)
    raan_rate = -1.5 * n * k * ci
    argp_rate = 0.75 * n * k * (5.0 * ci * ci - 1.0)
    mean_anomaly_rate = n * (1.0 + 0.75 * k * math.sqrt(1.0 - e * e) * (3.0 * ci * ci - 1.0))
    return raan_rate, argp_rate, mean_anomaly_rate
