"""Constants of the independent truths, written here from their sources (not taken from the code).

MU: the Earth's gravitational parameter of WGS-84 / EGM-96 [km^3/s^2].
MU_MAGNETIC: the dipole moment of the paper's Eq. 3, 8e6 T km^3.
J2, R_J2_KM: the second zonal harmonic of EGM-96 (-sqrt(5) C20, C20 = -0.484165371736e-3, to nine
digits) and its reference radius (the WGS-84 equatorial radius).
"""

MU = 398600.4418
MU_MAGNETIC = 8.0e6
J2 = 1.08262668e-3
R_J2_KM = 6378.137
