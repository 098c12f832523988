"""The librating tether: a rigid dumbbell whose attitude is integrated with the orbit (docs/libration.md).

The tether direction, from its lower end (the main body) to its upper end (the tip mass), is
u = (cos b cos a, cos b sin a, sin b) in the orbit frame (e_r radial, e_t along-track, e_h orbit
normal), with pitch a in the orbit plane and roll b out of it. On an orbit whose frame turns at
theta' = h / r^2 about e_h (theta'' its rate of change), Lagrange's equations of the dumbbell with
moment of inertia m* L^2 are (docs/libration.md, Eqs. L5-L6)

    a'' = -theta'' + 2 (a' + theta') b' tan b - 3 (mu / r^3) sin a cos a + Q_a / (m* L^2 cos^2 b)
    b'' = -sin b cos b [(a' + theta')^2 + 3 (mu / r^3) cos^2 a] + Q_b / (m* L^2)

with the electrodynamic generalised forces Q_q = [(u x B) . du/dq] Phi, Phi the first moment of the
current about the centre of mass; for a uniform current I, Phi = I L^2 (1/2 - x_c / L), x_c the
centre of mass's distance from the lower end. The tether force is L I (u x B) and the EMF
L (v_rel x B) . u.

State of the compiled right-hand side: the orbit's inertial [r (km), v (km/s)] followed by
[a, b (rad), a', b' (rad/s)]. The two mass-distribution constants ride at the end of ``params``
(:func:`libration_params`): ``PARAM_MSTAR`` m* [kg] and ``PARAM_MOMENT`` (1/2 - x_c / L) [-].
"""

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from edt_core.physics.environment import (
    ENV_GRAVITY,
    ENV_J2,
    ENV_J2_RADIUS,
    ENV_POWER_LIMIT,
    ENV_RESISTANCE,
    field_t,
    plasma_rate_rad_s,
)
from edt_core.physics.gravity import j2_acceleration_km_s2
from edt_core.physics.tether_circuit import clip_current

MODELS: tuple[str, ...] = ("dumbbell",)
PARAM_MSTAR = 8
PARAM_MOMENT = 9
STATE_SIZE = 10
"""Orbit (6) and attitude (4) in the state of the librating plant."""


@dataclass(frozen=True)
class MassDistribution:
    """The vehicle's mass along the tether: the main body at the lower end, a tip mass at the upper
    end and the tether's own mass spread uniformly between them (all in kg)."""

    mass_kg: float
    """Total mass [kg]."""
    tip_mass_kg: float = 0.0
    tether_mass_kg: float = 0.0

    def __post_init__(self) -> None:
        for name in ("mass_kg", "tip_mass_kg", "tether_mass_kg"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name}: must be finite and >= 0, got {value!r}")
        if self.body_mass_kg < 0.0:
            raise ValueError(f"tip_mass_kg: tip and tether ({self.tip_mass_kg + self.tether_mass_kg} kg) "
                             f"exceed the total mass ({self.mass_kg} kg)")
        if not self.reduced_mass_kg > 0.0:
            raise ValueError("tip_mass_kg: the tether needs a tip mass or its own mass to librate "
                             "(the moment of inertia is 0)")

    @property
    def body_mass_kg(self) -> float:
        return self.mass_kg - self.tip_mass_kg - self.tether_mass_kg

    @property
    def centre_fraction(self) -> float:
        """x_c / L: the centre of mass's distance from the lower end over the length [-]."""
        return (self.tip_mass_kg + 0.5 * self.tether_mass_kg) / self.mass_kg

    @property
    def reduced_mass_kg(self) -> float:
        """m* = J / L^2, J the moment of inertia about the centre of mass [kg]."""
        c = self.centre_fraction
        return (self.body_mass_kg * c * c + self.tip_mass_kg * (1.0 - c) ** 2
                + self.tether_mass_kg * (1.0 / 3.0 - c + c * c))

    @property
    def moment_fraction(self) -> float:
        """Phi / (I L^2) of a uniform current I: 1/2 - x_c / L [-]."""
        return 0.5 - self.centre_fraction


@dataclass(frozen=True)
class Libration:
    """The truth's attitude model and its initial state (angles in rad, rates in rad/s)."""

    masses: MassDistribution
    pitch_rad: float = 0.0
    roll_rad: float = 0.0
    pitch_rate_rad_s: float = 0.0
    roll_rate_rad_s: float = 0.0
    model: str = "dumbbell"

    def __post_init__(self) -> None:
        if self.model not in MODELS:
            raise ValueError(f"model: must be one of {', '.join(MODELS)}, got {self.model!r}")
        for name in ("pitch_rad", "roll_rad", "pitch_rate_rad_s", "roll_rate_rad_s"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{name}: must be finite, got {getattr(self, name)!r}")
        if not abs(self.roll_rad) < 0.5 * math.pi:
            raise ValueError(f"roll_rad: must be inside (-pi/2, pi/2), got {self.roll_rad}")

    @property
    def initial_attitude(self) -> np.ndarray:
        return np.array([self.pitch_rad, self.roll_rad, self.pitch_rate_rad_s, self.roll_rate_rad_s])


def libration_params(params: np.ndarray, masses: MassDistribution) -> np.ndarray:
    """``params`` with the mass-distribution constants appended (``PARAM_MSTAR``, ``PARAM_MOMENT``)."""
    return np.concatenate([np.asarray(params, dtype=float)[:PARAM_MSTAR],
                           [masses.reduced_mass_kg, masses.moment_fraction]])


@njit(cache=True)
def orbit_frame(y: np.ndarray) -> tuple:
    """(e_r, e_t, e_h as 9 floats, r [km], r' [km/s], h [km^2/s]) of the inertial state ``y``."""
    rx, ry, rz, vx, vy, vz = y[0], y[1], y[2], y[3], y[4], y[5]
    rn = math.sqrt(rx * rx + ry * ry + rz * rz)
    hx, hy, hz = ry * vz - rz * vy, rz * vx - rx * vz, rx * vy - ry * vx
    hn = math.sqrt(hx * hx + hy * hy + hz * hz)
    erx, ery, erz = rx / rn, ry / rn, rz / rn
    ehx, ehy, ehz = hx / hn, hy / hn, hz / hn
    etx, ety, etz = ehy * erz - ehz * ery, ehz * erx - ehx * erz, ehx * ery - ehy * erx
    rdot = (rx * vx + ry * vy + rz * vz) / rn
    return erx, ery, erz, etx, ety, etz, ehx, ehy, ehz, rn, rdot, hn


@njit(cache=True)
def tether_direction(y: np.ndarray) -> tuple:
    """The inertial unit vector u (lower to upper end) of the librating state ``y``."""
    erx, ery, erz, etx, ety, etz, ehx, ehy, ehz, _, _, _ = orbit_frame(y)
    ca, sa = math.cos(y[6]), math.sin(y[6])
    cb, sb = math.cos(y[7]), math.sin(y[7])
    u1, u2, u3 = cb * ca, cb * sa, sb
    return (u1 * erx + u2 * etx + u3 * ehx, u1 * ery + u2 * ety + u3 * ehy,
            u1 * erz + u2 * etz + u3 * ehz)


@njit(cache=True)
def emf_along_v(y: np.ndarray, ux: float, uy: float, uz: float, bx: float, by: float, bz: float,
                tether_length_km: float, plasma_rotation_rad_s: float) -> float:
    """V_emf = L (v_rel x B) . u [V] (km, km/s, T; v_rel as ``tether_circuit.motional_emf_v``)."""
    wr = plasma_rotation_rad_s
    wx = y[3] + wr * y[1]
    wy = y[4] - wr * y[0]
    wz = y[5]
    return 1e6 * tether_length_km * ((wy * bz - wz * by) * ux + (wz * bx - wx * bz) * uy
                                     + (wx * by - wy * bx) * uz)


@njit(cache=True)
def libration_emf_and_field(y: np.ndarray, t_s: float, params: np.ndarray, env: np.ndarray) -> tuple:
    """(V_emf along u [V], bx, by, bz [T]) of the librating state ``y`` at t_s."""
    bx, by, bz = field_t(y[0], y[1], y[2], t_s, params, env)
    ux, uy, uz = tether_direction(y)
    return emf_along_v(y, ux, uy, uz, bx, by, bz, params[2], plasma_rate_rad_s(env)), bx, by, bz


@njit(cache=True)
def libration_rhs(y: np.ndarray, out: np.ndarray, t_s: float, params: np.ndarray, env: np.ndarray,
                  current_a: float) -> float:
    """d/dt of the orbit and the dumbbell's attitude (module docstring); return the current flown [A].

    ``env`` is a full environment vector (gravity, field, the supply's power limit, applied at the
    EMF along u)."""
    mu = params[0]
    rx, ry, rz = y[0], y[1], y[2]
    erx, ery, erz, etx, ety, etz, ehx, ehy, ehz, rn, rdot, hn = orbit_frame(y)
    alpha, beta, alpha_dot, beta_dot = y[6], y[7], y[8], y[9]
    ca, sa = math.cos(alpha), math.sin(alpha)
    cb, sb = math.cos(beta), math.sin(beta)
    u1, u2, u3 = cb * ca, cb * sa, sb
    ux = u1 * erx + u2 * etx + u3 * ehx
    uy = u1 * ery + u2 * ety + u3 * ehy
    uz = u1 * erz + u2 * etz + u3 * ehz
    bx, by, bz = field_t(rx, ry, rz, t_s, params, env)
    current = current_a
    if env[ENV_POWER_LIMIT] < math.inf:
        emf = emf_along_v(y, ux, uy, uz, bx, by, bz, params[2], plasma_rate_rad_s(env))
        current, _ = clip_current(current_a, emf, env[ENV_RESISTANCE], params[4], env[ENV_POWER_LIMIT])
    # u x B (inertial), the tether force per unit current and length
    cx, cy, cz = uy * bz - uz * by, uz * bx - ux * bz, ux * by - uy * bx
    k = params[2] * current / params[3]
    fx, fy, fz = k * cx, k * cy, k * cz
    if env[ENV_GRAVITY] == 1.0:
        jx, jy, jz = j2_acceleration_km_s2(rx, ry, rz, mu, env[ENV_J2], env[ENV_J2_RADIUS])
        fx += jx
        fy += jy
        fz += jz
    grav = -mu / (rn * rn * rn)
    out[0] = y[3]
    out[1] = y[4]
    out[2] = y[5]
    out[3] = grav * rx + fx
    out[4] = grav * ry + fy
    out[5] = grav * rz + fz
    # the orbit frame's rate theta' = h / r^2 and its derivative (Keplerian part and the
    # perturbation's along-track component: h' = r f_t)
    theta_dot = hn / (rn * rn)
    f_t = fx * etx + fy * ety + fz * etz
    theta_ddot = f_t / rn - 2.0 * rdot * theta_dot / rn
    n2 = mu / (rn * rn * rn)
    # generalised forces over the moment of inertia: I Phi' (u x B) . du/dq / m*
    q_scale = current * params[PARAM_MOMENT] / params[PARAM_MSTAR]
    c1 = cx * erx + cy * ery + cz * erz
    c2 = cx * etx + cy * ety + cz * etz
    c3 = cx * ehx + cy * ehy + cz * ehz
    q_alpha = q_scale * (-cb * sa * c1 + cb * ca * c2)
    q_beta = q_scale * (-sb * ca * c1 - sb * sa * c2 + cb * c3)
    w = alpha_dot + theta_dot
    out[6] = alpha_dot
    out[7] = beta_dot
    out[8] = (-theta_ddot + 2.0 * w * beta_dot * sb / cb - 3.0 * n2 * sa * ca
              + q_alpha / (cb * cb))
    out[9] = -sb * cb * (w * w + 3.0 * n2 * ca * ca) + q_beta
    return current
