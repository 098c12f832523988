"""Orbit averages computed numerically from the plant's own field model (field-aware guidance).

At fixed elements (a, e, i, Omega, omega) the Gauss variational equations of the tether's force per
ampere, f = (L / m) e_r x B(r, t), are weighted with dt = r^2 / h dnu and integrated over one orbit
for each basis current (1, cos nu, sin nu, cos 2u, sin 2u) of Eq. 11 on a uniform grid in nu (the
integrand is smooth and periodic, so the trapezoidal rule converges spectrally). For a rotating field
(tilted dipole, IGRF) the orbit is flown at ``n_phase`` Earth rotation angles spread uniformly over a
sidereal day and the results averaged: a segment lasts many days, and the orbit samples every
longitude. For the paper's aligned dipole this is the exact matrix of ERRATA (a test checks it).

Gauss equations (radial R, along-track S, normal W; p = a (1 - e^2), h = sqrt(mu p), u = omega + nu):
  da/dt = 2 a^2 / h (e sin nu R + p / r S)
  de/dt = (p sin nu R + ((p + r) cos nu + r e) S) / h
  domega/dt = (-p cos nu R + (p + r) sin nu S) / (h e) - r sin u cos i W / (h sin i)
  di/dt = r cos u W / h
  dOmega/dt = r sin u W / (h sin i)
Rows of the matrix: the paper's order (a, e, omega, i, Omega); columns: the basis currents.

Also here: the motional EMF on the enumeration grid of the power-aware TOF scaling.
"""

import math

import numpy as np
from numba import njit

from edt_sim.core.elements import elements_to_cartesian
from edt_sim.core.environment import ENV_OMEGA, emf_and_field, field_t

SIDEREAL_DAY_S: float = 2.0 * math.pi / 7.292115e-5


@njit(cache=True)
def _state(a: float, e: float, inc: float, raan: float, argp: float, nu: float, mu: float) -> np.ndarray:
    el = np.array([a, e, inc, raan, argp, nu])
    r, v = elements_to_cartesian(el, mu)
    y = np.empty(6)
    y[:3] = r
    y[3:] = v
    return y


@njit(cache=True)
def _phase_offsets_s(env: np.ndarray, n_phase: int) -> np.ndarray:
    out = np.zeros(n_phase)
    if env.size > 1 and env[ENV_OMEGA] > 0.0 and n_phase > 1:
        for j in range(n_phase):
            out[j] = j * (2.0 * math.pi / env[ENV_OMEGA]) / n_phase
    return out


@njit(cache=True)
def averaged_matrix_numeric(elements: np.ndarray, t_s: float, params: np.ndarray, env: np.ndarray,
                            n_nu: int, n_phase: int, nodal: bool = False) -> np.ndarray:
    """The 5 x 5 orbit-averaged rates per ampere of each basis current (see the module docstring).

    ``elements`` [a, e, i, Omega, omega] in the plant's frame (inertial: equatorial for a realistic
    environment); ``t_s`` the time (from the epoch) the orbit starts at; ``params``, ``env`` the
    plant's vectors. ``nodal``: rows (a, e cos omega, e sin omega, i, Omega) and basis
    (1, cos u, sin u, cos 2u, sin 2u) instead: the form for near-circular orbits (no 1/e).
    """
    mu = params[0]
    a, e, inc, raan, argp = elements[0], elements[1], elements[2], elements[3], elements[4]
    p = a * (1.0 - e * e)
    h = math.sqrt(mu * p)
    period = 2.0 * math.pi * math.sqrt(a * a * a / mu)
    ci, si = math.cos(inc), math.sin(inc)
    inv_e = 1.0 / e if e > 0.0 else 0.0
    inv_si = 1.0 / si if abs(si) > 1e-12 else 0.0
    k_force = params[2] / params[3]
    offsets = _phase_offsets_s(env, n_phase)
    out = np.zeros((5, 5))
    dnu = 2.0 * math.pi / n_nu
    ecc_factor = math.sqrt((1.0 - e) / (1.0 + e))
    for k in range(n_nu):
        nu = k * dnu
        cn, sn = math.cos(nu), math.sin(nu)
        u = argp + nu
        cu, su = math.cos(u), math.sin(u)
        r = p / (1.0 + e * cn)
        # time since periapsis (Kepler), to place the Earth's rotation along the orbit
        ecc_anom = 2.0 * math.atan(ecc_factor * math.tan(0.5 * nu)) if abs(nu - math.pi) > 1e-12 else math.pi
        mean_anom = ecc_anom - e * math.sin(ecc_anom)
        if mean_anom < 0.0:
            mean_anom += 2.0 * math.pi
        t_orbit = mean_anom / (2.0 * math.pi) * period
        y = _state(a, e, inc, raan, argp, nu, mu)
        rn = math.sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2])
        # RSW unit vectors
        erx, ery, erz = y[0] / rn, y[1] / rn, y[2] / rn
        hx = y[1] * y[5] - y[2] * y[4]
        hy = y[2] * y[3] - y[0] * y[5]
        hz = y[0] * y[4] - y[1] * y[3]
        hn = math.sqrt(hx * hx + hy * hy + hz * hz)
        ewx, ewy, ewz = hx / hn, hy / hn, hz / hn
        esx = ewy * erz - ewz * ery
        esy = ewz * erx - ewx * erz
        esz = ewx * ery - ewy * erx
        s_sum = 0.0
        w_sum = 0.0
        for j in range(n_phase):
            bx, by, bz = field_t(y[0], y[1], y[2], t_s + t_orbit + offsets[j], params, env)
            fx = k_force * (ery * bz - erz * by)
            fy = k_force * (erz * bx - erx * bz)
            fz = k_force * (erx * by - ery * bx)
            s_sum += fx * esx + fy * esy + fz * esz
            w_sum += fx * ewx + fy * ewy + fz * ewz
        s_f = s_sum / n_phase
        w_f = w_sum / n_phase
        weight = r * r / h * dnu / period
        rates = np.empty(5)
        rates[0] = 2.0 * a * a / h * (p / r) * s_f
        rates[1] = ((p + r) * cn + r * e) * s_f / h
        rates[2] = (p + r) * sn * s_f / h * inv_e - r * su * ci * w_f / h * inv_si
        rates[3] = r * cu * w_f / h
        rates[4] = r * su * w_f / h * inv_si
        if nodal:
            e_dot = rates[1]
            e_argp_dot = (p + r) * sn * s_f / h - e * r * su * ci * w_f / h * inv_si
            cw, sw = math.cos(argp), math.sin(argp)
            rates[1] = e_dot * cw - e_argp_dot * sw
            rates[2] = e_dot * sw + e_argp_dot * cw
            basis = (1.0, cu, su, math.cos(2.0 * u), math.sin(2.0 * u))
        else:
            basis = (1.0, cn, sn, math.cos(2.0 * u), math.sin(2.0 * u))
        for row in range(5):
            for col in range(5):
                out[row, col] += rates[row] * basis[col] * weight
    return out


@njit(cache=True)
def emf_grid_v(elements: np.ndarray, argp_values: np.ndarray, nu_values: np.ndarray, t_s: float,
               params: np.ndarray, env: np.ndarray, n_phase: int) -> np.ndarray:
    """V_emf [V] at (phase, omega, nu): shape (n_phase, len(argp_values), len(nu_values))."""
    mu = params[0]
    offsets = _phase_offsets_s(env, n_phase)
    out = np.empty((n_phase, argp_values.size, nu_values.size))
    for j in range(n_phase):
        for q in range(argp_values.size):
            for k in range(nu_values.size):
                y = _state(elements[0], elements[1], elements[2], elements[3], argp_values[q],
                           nu_values[k], mu)
                out[j, q, k] = emf_and_field(y, t_s + offsets[j], params, env)[0]
    return out
