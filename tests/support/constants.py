"""Constants of the independent truths, written here from their sources (not taken from the code).

MU: the Earth's gravitational parameter of WGS-84 / EGM-96 [km^3/s^2].
MU_MAGNETIC: the dipole moment of the paper's Eq. 3, 8e6 T km^3.
J2, R_J2_KM: the second zonal harmonic and its reference radius (EGM-96 as tabulated in Vallado,
Fundamentals of Astrodynamics and Applications, Table D-1; WGS-84 equatorial radius).
"""

MU = 398600.4418
MU_MAGNETIC = 8.0e6
J2 = 0.0010826267
R_J2_KM = 6378.137
