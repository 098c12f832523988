"""Orbit averages computed numerically from the plant's own field model (field-aware guidance).

At fixed elements (a, e, i, Omega, omega) the Gauss variational equations of the tether's force per
ampere, f = (L / m) e_r x B(r, t), are weighted with dt = r^2 / h dnu and integrated over one orbit
for each basis current (1, cos nu, sin nu, cos 2u, sin 2u) of Eq. 11 on a uniform grid in nu (the
integrand is smooth and periodic, so the trapezoidal rule converges spectrally). For a rotating field
(tilted dipole, IGRF) the orbit is flown at ``n_phase`` Earth rotation angles spread uniformly over a
sidereal day and the results averaged: a segment lasts many days, and the orbit samples every
longitude. For the paper's aligned dipole this is the exact matrix of docs/paper_notes.md (a test checks it).

Gauss equations (radial R, along-track S, normal W; p = a (1 - e^2), h = sqrt(mu p), u = omega + nu):
  da/dt = 2 a^2 / h (e sin nu R + p / r S)
  de/dt = (p sin nu R + ((p + r) cos nu + r e) S) / h
  domega/dt = (-p cos nu R + (p + r) sin nu S) / (h e) - r sin u cos i W / (h sin i)
  di/dt = r cos u W / h
  dOmega/dt = r sin u W / (h sin i)
Rows of the matrix: the paper's order (a, e, omega, i, Omega); columns: the basis currents.

The grid (``orbit_samples``, ``force_grid``) and the Gauss equations (``gauss_rates``) serve the
clipped average of ``edt_core.guidance.aware.power_overdrive`` too. Also here: the motional EMF on the
enumeration grid of the power-aware TOF scaling.
"""

import math

import numpy as np
from numba import njit

from edt_core.physics.elements import elements_to_cartesian, keplerian_period_s
from edt_core.physics.environment import ENV_OMEGA, emf_and_field, field_t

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
def rsw_axes(y: np.ndarray) -> tuple:
    """The radial, along-track and orbit-normal unit vectors (e_r, e_s, e_w) at the inertial state
    ``y`` [km, km/s], as nine floats."""
    rn = math.sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2])
    erx, ery, erz = y[0] / rn, y[1] / rn, y[2] / rn
    hx = y[1] * y[5] - y[2] * y[4]
    hy = y[2] * y[3] - y[0] * y[5]
    hz = y[0] * y[4] - y[1] * y[3]
    hn = math.sqrt(hx * hx + hy * hy + hz * hz)
    ewx, ewy, ewz = hx / hn, hy / hn, hz / hn
    return (erx, ery, erz, ewy * erz - ewz * ery, ewz * erx - ewx * erz, ewx * ery - ewy * erx,
            ewx, ewy, ewz)


@njit(cache=True)
def phase_offsets_s(env: np.ndarray, n_phase: int) -> np.ndarray:
    """The times [s] of the ``n_phase`` Earth rotation angles spread over a sidereal day (zeros for a
    field that does not rotate or ``n_phase`` 1)."""
    out = np.zeros(n_phase)
    if env.size > 1 and env[ENV_OMEGA] > 0.0 and n_phase > 1:
        for j in range(n_phase):
            out[j] = j * (2.0 * math.pi / env[ENV_OMEGA]) / n_phase
    return out


@njit(cache=True)
def orbit_samples(elements: np.ndarray, mu: float, n_nu: int, nodal: bool) -> tuple:
    """The orbit ``elements`` [a, e, i, Omega, omega] at the nodes nu_k = 2 pi k / n_nu of the
    average: (geo, t, weight, y, rsw, basis). geo[k] = (r [km], cos nu, sin nu, cos u, sin u)
    (u = omega + nu), t[k] the time since periapsis [s] (Kepler: where the Earth has turned to
    there), weight[k] the node's share of the period, r^2 / h dnu / T [-], y[k] the state
    [km, km/s], rsw[k] the unit vectors e_r, e_s, e_w (rows), basis[k] the basis currents
    (1, cos nu, sin nu, cos 2u, sin 2u), with cos u, sin u in place of cos nu, sin nu if ``nodal``."""
    a, e, inc, raan, argp = elements[0], elements[1], elements[2], elements[3], elements[4]
    p = a * (1.0 - e * e)
    h = math.sqrt(mu * p)
    period = keplerian_period_s(a, mu)
    dnu = 2.0 * math.pi / n_nu
    ecc_factor = math.sqrt((1.0 - e) / (1.0 + e))
    geo = np.empty((n_nu, 5))
    t_orbit = np.empty(n_nu)
    weight = np.empty(n_nu)
    states = np.empty((n_nu, 6))
    rsw = np.empty((n_nu, 3, 3))
    basis = np.empty((n_nu, 5))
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
        geo[k, 0], geo[k, 1], geo[k, 2], geo[k, 3], geo[k, 4] = r, cn, sn, cu, su
        t_orbit[k] = mean_anom / (2.0 * math.pi) * period
        weight[k] = r * r / h * dnu / period
        y = _state(a, e, inc, raan, argp, nu, mu)
        states[k] = y
        (rsw[k, 0, 0], rsw[k, 0, 1], rsw[k, 0, 2], rsw[k, 1, 0], rsw[k, 1, 1], rsw[k, 1, 2],
         rsw[k, 2, 0], rsw[k, 2, 1], rsw[k, 2, 2]) = rsw_axes(y)
        basis[k, 0] = 1.0
        basis[k, 1], basis[k, 2] = (cu, su) if nodal else (cn, sn)
        basis[k, 3], basis[k, 4] = math.cos(2.0 * u), math.sin(2.0 * u)
    return geo, t_orbit, weight, states, rsw, basis


@njit(cache=True)
def force_grid(elements: np.ndarray, t_s: float, params: np.ndarray, env: np.ndarray, n_nu: int,
               n_phase: int, nodal: bool, with_emf: bool) -> tuple:
    """The grid of the average: (geo, weight, basis, force, emf), geo, weight, basis as
    :func:`orbit_samples`, force[j, k] = (S, W) [km/s^2 per A] of the force per ampere
    (L / m) e_r x B at the node k and the Earth rotation angle j (the time t_s + t[k] + the j-th
    of :func:`phase_offsets_s`), emf[j, k] the motional EMF [V] there (``with_emf``; else no rows)."""
    geo, t_orbit, weight, y, rsw, basis = orbit_samples(elements, params[0], n_nu, nodal)
    offsets = phase_offsets_s(env, n_phase)
    k_force = params[2] / params[3]
    force = np.empty((n_phase, n_nu, 2))
    emf = np.zeros((n_phase if with_emf else 0, n_nu))
    for k in range(n_nu):
        y_k = y[k]
        erx, ery, erz = rsw[k, 0, 0], rsw[k, 0, 1], rsw[k, 0, 2]
        esx, esy, esz = rsw[k, 1, 0], rsw[k, 1, 1], rsw[k, 1, 2]
        ewx, ewy, ewz = rsw[k, 2, 0], rsw[k, 2, 1], rsw[k, 2, 2]
        for j in range(n_phase):
            t_here = t_s + t_orbit[k] + offsets[j]
            if with_emf:
                emf[j, k], bx, by, bz = emf_and_field(y_k, t_here, params, env)
            else:
                bx, by, bz = field_t(y_k[0], y_k[1], y_k[2], t_here, params, env)
            fx = k_force * (ery * bz - erz * by)
            fy = k_force * (erz * bx - erx * bz)
            fz = k_force * (erx * by - ery * bx)
            force[j, k, 0] = fx * esx + fy * esy + fz * esz
            force[j, k, 1] = fx * ewx + fy * ewy + fz * ewz
    return geo, weight, basis, force, emf


@njit(cache=True)
def gauss_rates(elements: np.ndarray, mu: float, geo: np.ndarray, force: np.ndarray,
                nodal: bool) -> np.ndarray:
    """rates[j, k]: the Gauss equations (module docstring; ``nodal``: rows a, e cos omega,
    e sin omega, i, Omega) at the node ``geo[k]`` of :func:`orbit_samples` of the force per ampere
    ``force[j, k]`` = (S, W) [km/s^2 per A]."""
    a, e, inc, argp = elements[0], elements[1], elements[2], elements[4]
    p = a * (1.0 - e * e)
    h = math.sqrt(mu * p)
    ci, si = math.cos(inc), math.sin(inc)
    inv_e = 1.0 / e if e > 0.0 else 0.0
    inv_si = 1.0 / si if abs(si) > 1e-12 else 0.0
    cw, sw = math.cos(argp), math.sin(argp)
    rates = np.empty((force.shape[0], force.shape[1], 5))
    for k in range(geo.shape[0]):
        r, cn, sn, cu, su = geo[k, 0], geo[k, 1], geo[k, 2], geo[k, 3], geo[k, 4]
        for j in range(force.shape[0]):
            s_f, w_f = force[j, k, 0], force[j, k, 1]
            rates[j, k, 0] = 2.0 * a * a / h * (p / r) * s_f
            rates[j, k, 1] = ((p + r) * cn + r * e) * s_f / h
            rates[j, k, 2] = (p + r) * sn * s_f / h * inv_e - r * su * ci * w_f / h * inv_si
            rates[j, k, 3] = r * cu * w_f / h
            rates[j, k, 4] = r * su * w_f / h * inv_si
            if nodal:
                e_dot = rates[j, k, 1]
                e_argp_dot = (p + r) * sn * s_f / h - e * r * su * ci * w_f / h * inv_si
                rates[j, k, 1] = e_dot * cw - e_argp_dot * sw
                rates[j, k, 2] = e_dot * sw + e_argp_dot * cw
    return rates


@njit(cache=True)
def averaged_matrix_numeric(elements: np.ndarray, t_s: float, params: np.ndarray, env: np.ndarray,
                            n_nu: int, n_phase: int, nodal: bool = False) -> np.ndarray:
    """The 5 x 5 orbit-averaged rates per ampere of each basis current (see the module docstring).

    ``elements`` [a, e, i, Omega, omega] in the plant's frame (inertial: equatorial for a realistic
    environment); ``t_s`` the time (from the epoch) the orbit starts at; ``params``, ``env`` the
    plant's vectors. ``nodal``: rows (a, e cos omega, e sin omega, i, Omega) and basis
    (1, cos u, sin u, cos 2u, sin 2u) instead: the form for near-circular orbits (no 1/e).
    """
    geo, weight, basis, force, _ = force_grid(elements, t_s, params, env, n_nu, n_phase, nodal, False)
    mean = np.empty((1, n_nu, 2))  # over the Earth's rotation
    for k in range(n_nu):
        s_sum = 0.0
        w_sum = 0.0
        for j in range(n_phase):
            s_sum += force[j, k, 0]
            w_sum += force[j, k, 1]
        mean[0, k, 0] = s_sum / n_phase
        mean[0, k, 1] = w_sum / n_phase
    rates = gauss_rates(elements, params[0], geo, mean, nodal)
    out = np.zeros((5, 5))
    for k in range(n_nu):
        for row in range(5):
            for col in range(5):
                out[row, col] += rates[0, k, row] * basis[k, col] * weight[k]
    return out


@njit(cache=True)
def emf_grid_v(elements: np.ndarray, argp_values: np.ndarray, nu_values: np.ndarray, t_s: float,
               params: np.ndarray, env: np.ndarray, n_phase: int) -> np.ndarray:
    """V_emf [V] at (phase, omega, nu): shape (n_phase, len(argp_values), len(nu_values))."""
    mu = params[0]
    offsets = phase_offsets_s(env, n_phase)
    out = np.empty((n_phase, argp_values.size, nu_values.size))
    for j in range(n_phase):
        for q in range(argp_values.size):
            for k in range(nu_values.size):
                y = _state(elements[0], elements[1], elements[2], elements[3], argp_values[q],
                           nu_values[k], mu)
                out[j, q, k] = emf_and_field(y, t_s + offsets[j], params, env)[0]
    return out
