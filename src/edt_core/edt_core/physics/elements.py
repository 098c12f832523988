"""Cartesian state <-> classical osculating elements (a, e, i, Omega, omega, nu).

Element vector order: ``[a_km, e, inclination_rad, raan_rad, argp_rad, true_anomaly_rad]``.
The state is expressed in the frame the elements refer to (for the plant: the geomagnetic frame,
whose Z axis is the magnetic north pole -e_m, see :func:`geomagnetic_rotation`).

Conventions (no NaN anywhere, also at e = 0 and i = 0 or 180 deg):
- i in [0, pi]; Omega, omega and nu wrapped to [0, 2 pi).
- If the orbit is equatorial (node vector shorter than ``DEGENERATE`` times |h|), Omega = 0 and the
  node direction is taken as the +X axis, so omega is then measured from +X.
- If the orbit is circular (e < ``DEGENERATE``), omega = 0 and nu is the argument of latitude
  (the angle from the node direction, in the direction of motion).
These choices make :func:`elements_to_cartesian` the exact inverse for every input it accepts.
"""

import math

import numpy as np
from numba import njit

DEGENERATE: float = 1e-11
"""Relative size below which the node vector or the eccentricity vector is taken as zero [-]."""

TWO_PI: float = 2.0 * math.pi


@njit(cache=True)
def wrap_2pi(angle_rad: float) -> float:
    """Wrap an angle to [0, 2 pi)."""
    wrapped = angle_rad % TWO_PI
    return 0.0 if wrapped >= TWO_PI else wrapped


@njit(cache=True)
def wrap_pi(angle_rad: float) -> float:
    """Wrap an angle to (-pi, pi]."""
    wrapped = -((-angle_rad + math.pi) % TWO_PI) + math.pi
    return wrapped


@njit(cache=True)
def keplerian_period_s(a_km: float, mu: float) -> float:
    """The Keplerian period 2 pi sqrt(a^3 / mu) [s] (``a**3.0`` compiles to the C library's ``pow``,
    as CPython's ``a**3`` is)."""
    return 2.0 * math.pi * math.sqrt(a_km**3.0 / mu)


@njit(cache=True)
def orbit_angles(px: float, py: float, pz: float, vx: float, vy: float, vz: float,
                 mu: float) -> tuple:
    """Angles the current law needs: (cos nu, sin nu, cos u, sin u) with u = omega + nu.

    Computed from the state (position p [km], velocity v [km/s]) without trigonometric inverses
    or allocations (it runs in every right-hand-side evaluation), with this module's conventions.
    """
    hx = py * vz - pz * vy
    hy = pz * vx - px * vz
    hz = px * vy - py * vx
    h = math.sqrt(hx * hx + hy * hy + hz * hz)
    hx /= h
    hy /= h
    hz /= h
    rn = math.sqrt(px * px + py * py + pz * pz)
    rx, ry, rz = px / rn, py / rn, pz / rn
    # node vector z x h_hat = (-hy, hx, 0)
    nn = math.sqrt(hx * hx + hy * hy)
    if nn < DEGENERATE:
        nx, ny = 1.0, 0.0
    else:
        nx, ny = -hy / nn, hx / nn
    cos_u = nx * rx + ny * ry
    # (n x r) . h
    sin_u = (ny * rz) * hx + (-nx * rz) * hy + (nx * ry - ny * rx) * hz
    # eccentricity vector (v x h)/mu - r_hat, with the unnormalised h
    hxu, hyu, hzu = hx * h, hy * h, hz * h
    ex = (vy * hzu - vz * hyu) / mu - rx
    ey = (vz * hxu - vx * hzu) / mu - ry
    ez = (vx * hyu - vy * hxu) / mu - rz
    e = math.sqrt(ex * ex + ey * ey + ez * ez)
    if e < DEGENERATE:
        return cos_u, sin_u, cos_u, sin_u
    ex /= e
    ey /= e
    ez /= e
    cos_nu = ex * rx + ey * ry + ez * rz
    sin_nu = (ey * rz - ez * ry) * hx + (ez * rx - ex * rz) * hy + (ex * ry - ey * rx) * hz
    return cos_nu, sin_nu, cos_u, sin_u


@njit(cache=True)
def cartesian_to_elements(r: np.ndarray, v: np.ndarray, mu: float) -> np.ndarray:
    """Osculating elements ``[a, e, i, Omega, omega, nu]`` of a bound state (r [km], v [km/s])."""
    rn = math.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
    v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    a = 1.0 / (2.0 / rn - v2 / mu)
    h = np.cross(r, v)
    hn = math.sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2])
    inclination = math.atan2(math.sqrt(h[0] * h[0] + h[1] * h[1]), h[2])
    e_vec = np.cross(v, h) / mu - r / rn
    e = math.sqrt(e_vec[0] ** 2 + e_vec[1] ** 2 + e_vec[2] ** 2)
    nn = math.sqrt(h[0] * h[0] + h[1] * h[1])
    if nn < DEGENERATE * hn:
        raan = 0.0
        nx, ny = 1.0, 0.0
    else:
        nx, ny = -h[1] / nn, h[0] / nn
        raan = math.atan2(ny, nx)
    hx, hy, hz = h[0] / hn, h[1] / hn, h[2] / hn
    # argument of latitude of the position, measured in the direction of motion
    u = math.atan2((ny * r[2]) * hx - (nx * r[2]) * hy + (nx * r[1] - ny * r[0]) * hz,
                   nx * r[0] + ny * r[1])
    if e < DEGENERATE:
        argp = 0.0
    else:
        argp = math.atan2((ny * e_vec[2]) * hx - (nx * e_vec[2]) * hy
                          + (nx * e_vec[1] - ny * e_vec[0]) * hz,
                          nx * e_vec[0] + ny * e_vec[1])
    out = np.empty(6)
    out[0] = a
    out[1] = e
    out[2] = inclination
    out[3] = wrap_2pi(raan)
    out[4] = wrap_2pi(argp)
    out[5] = wrap_2pi(u - argp)
    return out


@njit(cache=True)
def rotated_state_elements(rotation: np.ndarray, state: np.ndarray, mu: float) -> np.ndarray:
    """:func:`cartesian_to_elements` of an inertial ``state`` [km, km/s] expressed in the frame of
    ``rotation`` (r' = rotation r, v' = rotation v): one compiled call, no array temporaries in
    Python (the plant's elements every control step)."""
    r = np.empty(3)
    v = np.empty(3)
    for row in range(3):
        r[row] = rotation[row, 0] * state[0] + rotation[row, 1] * state[1] + rotation[row, 2] * state[2]
        v[row] = rotation[row, 0] * state[3] + rotation[row, 1] * state[4] + rotation[row, 2] * state[5]
    return cartesian_to_elements(r, v, mu)


@njit(cache=True)
def elements_to_cartesian(elements: np.ndarray, mu: float) -> tuple:
    """Position [km] and velocity [km/s] of ``[a, e, i, Omega, omega, nu]`` (inverse of the above)."""
    a, e, inc, raan, argp, nu = (elements[0], elements[1], elements[2],
                                 elements[3], elements[4], elements[5])
    p = a * (1.0 - e * e)
    rn = p / (1.0 + e * math.cos(nu))
    sqrt_mu_p = math.sqrt(mu / p)
    r_pf = np.array([rn * math.cos(nu), rn * math.sin(nu), 0.0])
    v_pf = np.array([-sqrt_mu_p * math.sin(nu), sqrt_mu_p * (e + math.cos(nu)), 0.0])
    co, so = math.cos(raan), math.sin(raan)
    cw, sw = math.cos(argp), math.sin(argp)
    ci, si = math.cos(inc), math.sin(inc)
    rot = np.array([
        [co * cw - so * sw * ci, -co * sw - so * cw * ci, so * si],
        [so * cw + co * sw * ci, -so * sw + co * cw * ci, -co * si],
        [sw * si, cw * si, ci],
    ])
    return rot @ r_pf, rot @ v_pf


def geomagnetic_rotation(dipole_axis: np.ndarray) -> np.ndarray:
    """Rotation from inertial to geomagnetic axes (rows: x_m, y_m, z_m in inertial coordinates).

    z_m is the magnetic north pole -e_m; x_m is the inertial X axis projected onto the magnetic
    equator (the inertial Y axis if X is along the pole). For e_m = -Z this is the identity.
    """
    axis = np.asarray(dipole_axis, dtype=float)
    z_m = -axis / np.linalg.norm(axis)
    ref = np.array([1.0, 0.0, 0.0]) if abs(z_m[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x_m = ref - (ref @ z_m) * z_m
    x_m /= np.linalg.norm(x_m)
    return np.vstack([x_m, np.cross(z_m, x_m), z_m])


def elements_from_degrees(a_km: float, e: float, inclination_deg: float, raan_deg: float,
                          argp_deg: float, nu_deg: float) -> np.ndarray:
    """The element vector (rad, angles wrapped to [0, 2 pi)) from user-facing degrees.

    The one conversion used by scenario files and node parameters, so both give bit-identical
    initial states.
    """
    return np.array([a_km, e, math.radians(inclination_deg), math.radians(raan_deg) % TWO_PI,
                     math.radians(argp_deg) % TWO_PI, math.radians(nu_deg) % TWO_PI])
