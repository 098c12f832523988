"""The orbit average of the Gauss variational equations under the tether force, by quadrature.

An independent truth for the matrix A of Eq. 14: the standard Gauss variational equations
(Vallado, Fundamentals of Astrodynamics, Eq. 9-24; Battin Sec. 10.4) in the radial / transverse /
normal frame, driven by the tether acceleration computed as a direct cross product
L I e_r x B / m with the dipole field of Eq. 3 (not Eqs. 5, 6 or 8), and averaged over one orbit at
fixed elements with dt = r^2 / h dnu. The integrands are smooth and periodic in nu, so the
periodic trapezoid rule converges spectrally.
"""

import math

import numpy as np

from support.constants import MU, MU_MAGNETIC

N_NU = 512
"""Trapezoid nodes in nu: far more than spectral convergence needs at e <= 0.1."""


def _rotation(raan: float, inc: float, argp: float) -> np.ndarray:
    """Perifocal -> inertial: R3(-Omega) R1(-i) R3(-omega), built from elementary rotations."""

    def r3(angle: float) -> np.ndarray:
        c, s = math.cos(angle), math.sin(angle)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    def r1(angle: float) -> np.ndarray:
        c, s = math.cos(angle), math.sin(angle)
        return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])

    return r3(raan) @ r1(inc) @ r3(argp)


def orbit_averaged_rates(a: float, e: float, inc: float, argp: float, mass_kg: float,
                         tether_length_km: float, raan: float = 0.7, n_nu: int = N_NU) -> np.ndarray:
    """Orbit-averaged rates of (a, e, omega, i, Omega) per ampere of each basis current
    (1, cos nu, sin nu, cos 2u, sin 2u): a 5 x 5 matrix, rows the elements, columns the currents."""
    nu = 2.0 * math.pi * np.arange(n_nu) / n_nu
    p = a * (1.0 - e * e)
    h = math.sqrt(MU * p)
    r = p / (1.0 + e * np.cos(nu))
    u = nu + argp
    rot = _rotation(raan, inc, argp)
    # RSW basis in inertial coordinates, one column per node
    e_r = rot @ np.vstack([np.cos(nu), np.sin(nu), np.zeros_like(nu)])
    e_t = rot @ np.vstack([-np.sin(nu), np.cos(nu), np.zeros_like(nu)])
    e_w = np.repeat(rot[:, 2:3], n_nu, axis=1)
    e_m = np.array([0.0, 0.0, -1.0])[:, None]  # dipole axis: -Z of the geomagnetic frame
    b_field = (MU_MAGNETIC / r**3) * (e_m - 3.0 * np.sum(e_m * e_r, axis=0) * e_r)  # Eq. 3 [T]
    accel = (tether_length_km / mass_kg) * np.cross(e_r, b_field, axis=0)  # per ampere [km/s^2]
    f_r = np.sum(accel * e_r, axis=0)
    f_t = np.sum(accel * e_t, axis=0)
    f_w = np.sum(accel * e_w, axis=0)
    si, ci = math.sin(inc), math.cos(inc)
    da = 2.0 * a * a / h * (e * np.sin(nu) * f_r + p / r * f_t)
    de = (p * np.sin(nu) * f_r + ((p + r) * np.cos(nu) + r * e) * f_t) / h
    di = r * np.cos(u) * f_w / h
    draan = r * np.sin(u) * f_w / (h * si)
    dargp = (-p * np.cos(nu) * f_r + (p + r) * np.sin(nu) * f_t) / (h * e) - draan * ci
    rates = np.vstack([da, de, dargp, di, draan])
    basis = np.vstack([np.ones_like(nu), np.cos(nu), np.sin(nu), np.cos(2 * u), np.sin(2 * u)])
    period = 2.0 * math.pi * math.sqrt(a**3 / MU)
    weight = (r * r / h) * (2.0 * math.pi / n_nu) / period  # dt / T per node
    return (rates * weight) @ basis.T


def row_scale(matrix: np.ndarray) -> np.ndarray:
    """The largest |entry| of each row (a column vector): the scale rows are compared on."""
    return np.max(np.abs(matrix), axis=1, keepdims=True)
