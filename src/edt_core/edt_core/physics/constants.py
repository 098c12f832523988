"""Physical constants and vehicle defaults of the paper, in the core's units (km, s, kg, A, T)."""

MU_EARTH_KM3_S2: float = 398600.4418
"""Gravitational parameter of the Earth [km^3/s^2]."""

MU_MAGNETIC_T_KM3: float = 8.0e6
"""Magnetic moment of the Earth's dipole, mu_m of Eq. 3 [T km^3] (= 8e15 T m^3)."""

R_EARTH_KM: float = 6378.137
"""Equatorial radius of the Earth [km], used for the perigee-altitude check."""

DEFAULT_MASS_KG: float = 1000.0
DEFAULT_TETHER_LENGTH_KM: float = 15.0
DEFAULT_CURRENT_LIMIT_A: float = 5.0
DEFAULT_DIPOLE_AXIS: tuple[float, float, float] = (0.0, 0.0, -1.0)
"""Unit vector e_m of the dipole, fixed in inertial space (the paper's model): along -Z."""

DEFAULT_RTOL: float = 1e-10
DEFAULT_ATOL: float = 1e-10
