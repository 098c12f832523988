"""Environment options of the realistic plant, packed for the compiled right-hand side.

An :class:`Environment` (gravity, field model, plasma frame, epoch) and the vehicle's circuit become
one float array ``env`` that ``dop853._rhs`` receives beside ``params``. ``env[0] == 0`` is the
paper's ideal model and leaves the paper's code path untouched (bit-identical results); any other
environment, even gravity ``point`` with the ``aligned_dipole``, goes through
:func:`environment_rhs`.

Layout of ``env`` (indices are the ``ENV_*`` constants): flag, gravity, field, plasma, Earth rate
[rad/s], Greenwich angle at t = 0 [rad], J2, J2 radius [km], power limit [W] (inf: none), tether
resistance [ohm], IGRF degree, IGRF radius [km], tilted-dipole pole (ECEF unit vector, 3), then the
unnormalised IGRF coefficients g' and h' [nT] as two (14 x 14) blocks.
"""

import datetime as _dt
import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from edt_core.physics import geomagnetic_field as gf
from edt_core.physics.gravity import J2_EARTH, R_EARTH_J2_KM, j2_acceleration_km_s2
from edt_core.physics.plasma_environment import ATMOSPHERE_NAMES, IONOSPHERE_NAMES, plasma_terms
from edt_core.physics.plasma_grid import SpaceWeather
from edt_core.physics.tether_circuit import clip_current, motional_emf_v

GRAVITY_NAMES: tuple[str, ...] = ("point", "j2")
PLASMA_NAMES: tuple[str, ...] = ("inertial", "corotating")
DEFAULT_EPOCH_UTC: str = "2003-01-01T00:00:00Z"

ENV_FLAG, ENV_GRAVITY, ENV_FIELD, ENV_PLASMA, ENV_OMEGA, ENV_THETA0 = 0, 1, 2, 3, 4, 5
ENV_J2, ENV_J2_RADIUS, ENV_POWER_LIMIT, ENV_RESISTANCE, ENV_DEGREE, ENV_IGRF_RADIUS = 6, 7, 8, 9, 10, 11
ENV_POLE = 12
ENV_COEFFS = 15
_NC = gf._NC
ENV_SIZE = ENV_COEFFS + 2 * _NC * _NC


def parse_epoch_utc(text: str) -> _dt.datetime:
    """An ISO-8601 UTC epoch ('2003-01-01T00:00:00Z'), returned naive in UTC; ValueError if bad."""
    if not isinstance(text, str):
        raise ValueError(f"must be an ISO-8601 UTC string, got {text!r}")
    value = _dt.datetime.fromisoformat(text.replace("Z", "+00:00"))
    if value.tzinfo is None:
        raise ValueError(f"must give the time zone (UTC, e.g. 'Z'), got {text!r}")
    return value.astimezone(_dt.UTC).replace(tzinfo=None)


@dataclass(frozen=True)
class Environment:
    """Physical environment of the plant. The default is the paper's ideal model."""

    gravity: str = "point"
    """``point`` or ``j2``."""
    field: str = "aligned_dipole"
    """``aligned_dipole`` (the paper), ``tilted_dipole`` or ``igrf``."""
    tilt_deg: float = 0.0
    """Tilted dipole: colatitude of the pole -e_m in the Earth-fixed frame [deg]."""
    longitude_deg: float = 0.0
    """Tilted dipole: east longitude of the pole -e_m [deg]."""
    igrf_degree: int = gf.IGRF_MAX_DEGREE
    epoch_utc: str = DEFAULT_EPOCH_UTC
    """Epoch of t = 0 (UTC): Earth rotation angle and IGRF coefficients."""
    plasma: str = "inertial"
    """Frame of the plasma for the motional EMF: ``inertial`` or ``corotating``."""
    ionosphere: str = "none"
    """``none`` (the supply delivers what its limits allow) or ``iri`` (the plasma bounds the
    passive current: ``plasma_environment``)."""
    atmosphere: str = "none"
    """``none`` or ``nrlmsis`` (drag)."""
    space_weather: SpaceWeather = SpaceWeather()
    """F10.7, its 81-day mean and ap of the ionosphere and the atmosphere."""

    def __post_init__(self) -> None:
        if self.ionosphere not in IONOSPHERE_NAMES:
            raise ValueError(f"ionosphere: must be one of {', '.join(IONOSPHERE_NAMES)}, "
                             f"got {self.ionosphere!r}")
        if self.atmosphere not in ATMOSPHERE_NAMES:
            raise ValueError(f"atmosphere: must be one of {', '.join(ATMOSPHERE_NAMES)}, "
                             f"got {self.atmosphere!r}")
        if self.gravity not in GRAVITY_NAMES:
            raise ValueError(f"gravity: must be one of {', '.join(GRAVITY_NAMES)}, got {self.gravity!r}")
        if self.field not in gf.FIELD_NAMES:
            raise ValueError(f"field: must be one of {', '.join(gf.FIELD_NAMES)}, got {self.field!r}")
        if self.plasma not in PLASMA_NAMES:
            raise ValueError(f"plasma: must be one of {', '.join(PLASMA_NAMES)}, got {self.plasma!r}")
        if not (isinstance(self.igrf_degree, int) and 1 <= self.igrf_degree <= gf.IGRF_MAX_DEGREE):
            raise ValueError(f"igrf_degree: must be an integer in [1, {gf.IGRF_MAX_DEGREE}], "
                             f"got {self.igrf_degree!r}")
        for name in ("tilt_deg", "longitude_deg"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{name}: must be finite, got {getattr(self, name)!r}")
        if not 0.0 <= self.tilt_deg <= 180.0:
            raise ValueError(f"tilt_deg: must be in [0, 180], got {self.tilt_deg}")
        try:
            parse_epoch_utc(self.epoch_utc)
        except ValueError as err:
            raise ValueError(f"epoch_utc: {err}") from None

    @property
    def is_ideal(self) -> bool:
        """True for the paper's model (point gravity, inertial aligned dipole, no EMF needed)."""
        return self.gravity == "point" and self.field == "aligned_dipole" and not self.has_plasma

    @property
    def has_plasma(self) -> bool:
        """True with an ionosphere or an atmosphere (the ``plasma_environment`` block)."""
        return self.ionosphere != "none" or self.atmosphere != "none"

    @property
    def epoch(self) -> _dt.datetime:
        return parse_epoch_utc(self.epoch_utc)

    @property
    def plasma_rotation_rad_s(self) -> float:
        return gf.OMEGA_EARTH_RAD_S if self.plasma == "corotating" else 0.0


def environment_array(environment: Environment, resistance_ohm: float = 0.0,
                      power_limit_w: float = math.inf, force_realistic: bool = False) -> np.ndarray:
    """The ``env`` array of ``dop853._rhs``; ``np.zeros(1)`` for the paper's model.

    ``power_limit_w`` is the truth's supply limit, applied inside the right-hand side in every
    current mode. With the ideal environment, no power limit and not ``force_realistic``, the
    paper's path is used.
    """
    if environment.is_ideal and not force_realistic and not power_limit_w < math.inf:
        return np.zeros(1)
    env = np.zeros(ENV_SIZE)
    env[ENV_FLAG] = 1.0
    env[ENV_GRAVITY] = GRAVITY_NAMES.index(environment.gravity)
    env[ENV_FIELD] = gf.FIELD_NAMES.index(environment.field)
    env[ENV_PLASMA] = PLASMA_NAMES.index(environment.plasma)
    env[ENV_OMEGA] = gf.OMEGA_EARTH_RAD_S
    env[ENV_THETA0] = gf.gmst_rad(environment.epoch)
    env[ENV_J2] = J2_EARTH
    env[ENV_J2_RADIUS] = R_EARTH_J2_KM
    env[ENV_POWER_LIMIT] = power_limit_w
    env[ENV_RESISTANCE] = resistance_ohm
    env[ENV_DEGREE] = environment.igrf_degree
    env[ENV_IGRF_RADIUS] = gf.IGRF_REFERENCE_RADIUS_KM
    tilt = math.radians(environment.tilt_deg)
    lon = math.radians(environment.longitude_deg)
    env[ENV_POLE:ENV_POLE + 3] = (math.sin(tilt) * math.cos(lon), math.sin(tilt) * math.sin(lon),
                                  math.cos(tilt))
    if environment.field == "igrf":
        env[ENV_COEFFS:] = gf.pack_coefficients(*gf.unnormalised(*gf.igrf_coefficients_nt(environment.epoch)))
    return env


@njit(cache=True)
def field_t(rx: float, ry: float, rz: float, t_s: float, params: np.ndarray, env: np.ndarray) -> tuple:
    """B [T] in inertial axes at inertial position [km] and time t_s since the epoch [s]."""
    model = int(env[ENV_FIELD])
    if model == gf.FIELD_ALIGNED_DIPOLE:
        return gf.dipole_field_components_t(rx, ry, rz, params[5], params[6], params[7], params[1])
    theta = env[ENV_THETA0] + env[ENV_OMEGA] * t_s
    ct, st = math.cos(theta), math.sin(theta)
    if model == gf.FIELD_TILTED_DIPOLE:
        px = env[ENV_POLE]
        py = env[ENV_POLE + 1]
        return gf.dipole_field_components_t(rx, ry, rz, -(ct * px - st * py), -(st * px + ct * py),
                                            -env[ENV_POLE + 2], params[1])
    xe = ct * rx + st * ry
    ye = -st * rx + ct * ry
    bx, by, bz = gf.spherical_harmonic_field_nt(xe, ye, rz, env, ENV_COEFFS, int(env[ENV_DEGREE]),
                                                env[ENV_IGRF_RADIUS])
    return ((ct * bx - st * by) * gf.NT_TO_T, (st * bx + ct * by) * gf.NT_TO_T, bz * gf.NT_TO_T)


POLARITY_SAMPLE_RADIUS_KM: float = 7000.0
"""Radius of the equatorial ring on which :func:`field_polarity` samples B_z [km]."""


def field_polarity(params: np.ndarray, env: np.ndarray) -> float:
    """+1 if the field points like the paper's dipole (south at the equator, B_z < 0), -1 if the
    other way (the Earth's real field, IGRF): the sign the paper's law X must carry on this field.

    Decided by the mean B_z over 12 longitudes of an equatorial ring at t = 0; ``params`` and
    ``env`` are a plant's or an onboard model's vectors (``env`` the full one, as
    ``TetherPlant.circuit_env``)."""
    bz = 0.0
    r = POLARITY_SAMPLE_RADIUS_KM
    for k in range(12):
        lon = 2.0 * math.pi * k / 12.0
        bz += field_t(r * math.cos(lon), r * math.sin(lon), 0.0, 0.0, params, env)[2]
    return 1.0 if bz < 0.0 else -1.0


@njit(cache=True)
def plasma_rate_rad_s(env: np.ndarray) -> float:
    return env[ENV_OMEGA] if env[ENV_PLASMA] == 1.0 else 0.0


@njit(cache=True)
def emf_and_field(y: np.ndarray, t_s: float, params: np.ndarray, env: np.ndarray) -> tuple:
    """(V_emf [V], bx, by, bz [T]) at the state y (inertial, km, km/s) and time t_s."""
    bx, by, bz = field_t(y[0], y[1], y[2], t_s, params, env)
    emf = motional_emf_v(y[0], y[1], y[2], y[3], y[4], y[5], bx, by, bz, params[2],
                         plasma_rate_rad_s(env))
    return emf, bx, by, bz


@njit(cache=True)
def environment_rhs(y: np.ndarray, out: np.ndarray, t_s: float, params: np.ndarray,
                    env: np.ndarray, current_a: float) -> float:
    """dy/dt with the environment's gravity and field; return the current flown [A].

    The (already current-limited) current is clipped also to the supply's power limit at the
    instantaneous V_emf: the supply delivers at most P_max whatever it is asked (a held command of
    the sampled mode as well as the continuous law).
    """
    mu = params[0]
    rx, ry, rz = y[0], y[1], y[2]
    r2 = rx * rx + ry * ry + rz * rz
    rn = math.sqrt(r2)
    bx, by, bz = field_t(rx, ry, rz, t_s, params, env)
    current = current_a
    if env[ENV_POWER_LIMIT] < math.inf:
        emf = motional_emf_v(rx, ry, rz, y[3], y[4], y[5], bx, by, bz, params[2], plasma_rate_rad_s(env))
        current, _ = clip_current(current_a, emf, env[ENV_RESISTANCE], params[4], env[ENV_POWER_LIMIT])
    grav = -mu / (r2 * rn)
    ax, ay, az = grav * rx, grav * ry, grav * rz
    if env[ENV_GRAVITY] == 1.0:
        jx, jy, jz = j2_acceleration_km_s2(rx, ry, rz, mu, env[ENV_J2], env[ENV_J2_RADIUS])
        ax += jx
        ay += jy
        az += jz
    if env.size > ENV_SIZE:  # the plasma_environment block: the plasma's current, drag
        current, dx, dy, dz = plasma_terms(current, y, t_s, params, env, ENV_SIZE, env[ENV_THETA0],
                                           env[ENV_OMEGA], plasma_rate_rad_s(env), bx, by, bz,
                                           env[ENV_POWER_LIMIT])
        ax += dx
        ay += dy
        az += dz
    k = params[2] * current / (params[3] * rn)
    out[0] = y[3]
    out[1] = y[4]
    out[2] = y[5]
    out[3] = ax + k * (ry * bz - rz * by)
    out[4] = ay + k * (rz * bx - rx * bz)
    out[5] = az + k * (rx * by - ry * bx)
    return current
