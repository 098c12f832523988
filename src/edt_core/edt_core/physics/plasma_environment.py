"""The ionosphere's limit on the current and the atmosphere's drag, packed for the compiled RHS.

A plant whose environment has ``ionosphere: iri`` or ``atmosphere: nrlmsis`` carries, after the
``environment`` vector (``env[:ENV_SIZE]``), a block read by :func:`plasma_terms`:

- **Current** (``ionosphere``): where the current flows with the motional EMF (the drag mode,
  I V_emf > 0) it is at most the average current the bare tether collects from the local electron
  density with its supply aiding the EMF within the supply's power limit
  (``oml_aided.aided_average_current``, the emitter's drop included; a current within the passive
  tether's, ``oml_collection.passive_average_current``, needs no aid: the supply loads the tether).
  The supply then spends P = I_end V_s (:func:`supply_power_on_plasma_w`; < 0 where it loads). Against the EMF
  (thrust) the supply drives the current within its own current and power limits.
- **Drag** (``atmosphere``): a = -(1/2) rho (C_D A / m) |v_rel| v_rel, v_rel relative to the
  co-rotating atmosphere, rho from the NRLMSIS grid.

Densities come from ``plasma_grid`` at the geodetic position and the UT of the epoch's day.
Layout of the block (offsets ``PB_*`` from its start): ionosphere flag, atmosphere flag,
conductivity [S/m], conductor area [m^2], h = 2 A / p [m], emitter drop [V], C_D A / m [m^2/kg],
UT of t = 0 [h], offset of the IRI grid, offset of the NRLMSIS grid (from ``env[0]``; -1: none),
then the grids (``plasma_grid.GRID_SIZE`` each).
"""

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from edt_core.physics import plasma_grid
from edt_core.physics.oml_aided import aided_average_current, aided_supply_power_w
from edt_core.physics.oml_collection import ALUMINIUM_CONDUCTIVITY_S_M, passive_average_current
from edt_core.physics.tether_circuit import motional_emf_v, supply_power_w

IONOSPHERE_NAMES: tuple[str, ...] = ("none", "iri")
ATMOSPHERE_NAMES: tuple[str, ...] = ("none", "nrlmsis")

PB_IONO, PB_ATMO, PB_SIGMA, PB_AREA, PB_H, PB_DROP, PB_DRAG, PB_UT0, PB_IRI, PB_MSIS = range(10)
PB_HEADER = 10
OMEGA_ATMOSPHERE_RAD_S = 7.292115e-5
"""The atmosphere co-rotates with the Earth [rad/s]."""
AIDED_POWER_MARGIN = 1e-9
"""Relative shrink of the power the aided cap allows the supply (the cap and the power figure solve
for the supply's voltage apart; rounding must never put the figure above P_max) [-]."""


@dataclass(frozen=True)
class BareTether:
    """The bare tether as a conductor: a tape (width and thickness) of a given conductivity, and the
    voltage its cathodic emitter (a hollow cathode) needs."""

    width_mm: float = 30.0
    thickness_mm: float = 0.05
    conductivity_s_m: float = ALUMINIUM_CONDUCTIVITY_S_M
    emitter_drop_v: float = 30.0

    def __post_init__(self) -> None:
        for name in ("width_mm", "thickness_mm", "conductivity_s_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"vehicle.tether.{name}: must be a finite number > 0, got {value!r}")
        if not (math.isfinite(self.emitter_drop_v) and self.emitter_drop_v >= 0.0):
            raise ValueError(f"vehicle.tether.emitter_drop_v: must be a finite number >= 0, "
                             f"got {self.emitter_drop_v!r}")

    @property
    def area_m2(self) -> float:
        return self.width_mm * self.thickness_mm * 1e-6

    @property
    def h_m(self) -> float:
        """2 A / p [m] (the thickness, for a thin tape)."""
        return 2.0 * self.area_m2 / (2.0 * (self.width_mm + self.thickness_mm) * 1e-3)

    def resistance_ohm(self, length_km: float) -> float:
        return length_km * 1e3 / (self.conductivity_s_m * self.area_m2)


def plasma_block(offset: int, ionosphere: str, atmosphere: str, tether: BareTether,
                 drag_area_m2: float, drag_coefficient: float, mass_kg: float, tether_length_km: float,
                 epoch, weather: plasma_grid.SpaceWeather) -> np.ndarray:
    """The block appended at ``env[offset:]`` (an empty array when neither model is on).

    The drag area is the body's plus the tape's mean projected area 2 L w / pi (the tape turning
    about its own axis)."""
    if ionosphere == "none" and atmosphere == "none":
        return np.zeros(0)
    head = np.full(PB_HEADER, -1.0)
    head[PB_IONO] = float(ionosphere != "none")
    head[PB_ATMO] = float(atmosphere != "none")
    head[PB_SIGMA] = tether.conductivity_s_m
    head[PB_AREA] = tether.area_m2
    head[PB_H] = tether.h_m
    head[PB_DROP] = tether.emitter_drop_v
    area = drag_area_m2 + 2.0 * tether_length_km * 1e3 * tether.width_mm * 1e-3 / math.pi
    head[PB_DRAG] = drag_coefficient * area / mass_kg
    head[PB_UT0] = epoch.hour + epoch.minute / 60.0 + (epoch.second + epoch.microsecond * 1e-6) / 3600.0
    parts = [head]
    at = offset + PB_HEADER
    day = epoch.date()
    if ionosphere != "none":
        head[PB_IRI] = at
        parts.append(plasma_grid.ionosphere_grid(day, weather.f107_sfu).ravel())
        at += plasma_grid.GRID_SIZE
    if atmosphere != "none":
        head[PB_MSIS] = at
        parts.append(plasma_grid.atmosphere_grid(day, weather).ravel())
    return np.concatenate(parts)


def with_plasma(env: np.ndarray, environment, vehicle) -> np.ndarray:
    """``env`` with the block of the ``environment``'s ionosphere and atmosphere for the
    ``vehicle`` (``plant.Vehicle``: its tether, drag area, mass and length) after it; ``env``
    itself without them."""
    if not environment.has_plasma:
        return env
    return np.concatenate([env, plasma_block(
        env.size, environment.ionosphere, environment.atmosphere, vehicle.conductor,
        vehicle.drag_area_m2, vehicle.drag_coefficient, vehicle.mass_kg, vehicle.tether_length_km,
        environment.epoch, environment.space_weather)])


@njit(cache=True)
def _where(y: np.ndarray, t_s: float, env: np.ndarray, base: int, theta0: float,
           omega: float) -> tuple:
    theta = theta0 + omega * t_s
    ct, st = math.cos(theta), math.sin(theta)
    lat, lon, alt = plasma_grid.geodetic(ct * y[0] + st * y[1], -st * y[0] + ct * y[1], y[2])
    return env[base + PB_UT0] + t_s / 3600.0, alt, lat, lon


@njit(cache=True)
def electron_density_m3(y: np.ndarray, t_s: float, env: np.ndarray, base: int, theta0: float,
                        omega: float) -> float:
    """N_e [m^-3] of the IRI grid at the state y and time t_s (0 without the ionosphere)."""
    if env[base + PB_IONO] == 0.0:
        return 0.0
    ut, alt, lat, lon = _where(y, t_s, env, base, theta0, omega)
    return plasma_grid.grid_density(env, int(env[base + PB_IRI]), ut, alt, lat, lon)


@njit(cache=True)
def _passive_mode(current_a: float, y: np.ndarray, params: np.ndarray, env: np.ndarray, base: int,
                  plasma_rate: float, bx: float, by: float, bz: float, where: tuple) -> tuple:
    """(|E_m| [V/m], N_e [m^-3], the passive tether's average current [A]) where ``current_a``
    flows with the EMF on a model with the ionosphere; (0, 0, -1) elsewhere."""
    if env[base + PB_IONO] == 0.0 or current_a == 0.0:
        return 0.0, 0.0, -1.0
    emf = motional_emf_v(y[0], y[1], y[2], y[3], y[4], y[5], bx, by, bz, params[2], plasma_rate)
    if current_a * emf <= 0.0:
        return 0.0, 0.0, -1.0
    length_m = params[2] * 1e3
    ut, alt, lat, lon = where
    ne = plasma_grid.grid_density(env, int(env[base + PB_IRI]), ut, alt, lat, lon)
    field = abs(emf) / length_m
    return field, ne, passive_average_current(length_m, env[base + PB_SIGMA], env[base + PB_AREA],
                                              env[base + PB_H], field, ne, env[base + PB_DROP])


@njit(cache=True)
def _cap(current_a: float, y: np.ndarray, params: np.ndarray, env: np.ndarray, base: int,
         plasma_rate: float, bx: float, by: float, bz: float, where: tuple, power_limit_w: float) -> float:
    field, ne, passive = _passive_mode(current_a, y, params, env, base, plasma_rate, bx, by, bz, where)
    if abs(current_a) <= passive or passive < 0.0:
        return current_a
    cap = passive
    if power_limit_w > 0.0:
        cap = aided_average_current(params[2] * 1e3, env[base + PB_SIGMA], env[base + PB_AREA],
                                    env[base + PB_H], field, ne, env[base + PB_DROP],
                                    power_limit_w * (1.0 - AIDED_POWER_MARGIN))
    if abs(current_a) <= cap:
        return current_a
    return cap if current_a > 0.0 else -cap


@njit(cache=True)
def available_current_a(current_a: float, y: np.ndarray, t_s: float, params: np.ndarray,
                        env: np.ndarray, base: int, theta0: float, omega: float, plasma_rate: float,
                        bx: float, by: float, bz: float, power_limit_w: float) -> float:
    """``current_a`` within what the plasma lets the tether carry along the EMF (drag mode) with
    its supply aiding the EMF within ``power_limit_w`` [W] (inf: no bound beyond the current
    limit's, which ``current_a`` is already within; 0: the passive tether); unchanged against
    the EMF or without the ionosphere."""
    return _cap(current_a, y, params, env, base, plasma_rate, bx, by, bz,
                _where(y, t_s, env, base, theta0, omega), power_limit_w)


@njit(cache=True)
def carries_ionosphere(env: np.ndarray, base: int) -> bool:
    """Whether the model ``env`` (its plasma block at ``base``) bounds the current along the EMF by
    the ionosphere's collection (``ionosphere: iri``)."""
    return env.size > base and env[base + PB_IONO] != 0.0


@njit(cache=True)
def supply_power_on_plasma_w(current_a: float, emf_v: float, resistance_ohm: float, y: np.ndarray,
                             t_s: float, params: np.ndarray, env: np.ndarray, base: int, theta0: float,
                             omega: float, plasma_rate: float, bx: float, by: float, bz: float) -> float:
    """The supply's power [W] for the delivered ``current_a``: P = I (I R - V_emf)
    (``tether_circuit.supply_power_w``), except along the EMF on a model with the ionosphere, where
    P = I_end V_s of the OML profile (``oml_aided.aided_supply_power_w``): the supply aids the EMF
    beyond the passive tether's current and loads the tether (V_s <= 0, harvesting) within it."""
    power = supply_power_w(current_a, emf_v, resistance_ohm)
    if env.size <= base:
        return power
    field, ne, passive = _passive_mode(current_a, y, params, env, base, plasma_rate, bx, by, bz,
                                       _where(y, t_s, env, base, theta0, omega))
    if passive < 0.0:
        return power
    return aided_supply_power_w(current_a, params[2] * 1e3, env[base + PB_SIGMA], env[base + PB_AREA],
                                env[base + PB_H], field, ne, env[base + PB_DROP])


@njit(cache=True)
def _drag(y: np.ndarray, env: np.ndarray, base: int, where: tuple) -> tuple:
    if env[base + PB_ATMO] == 0.0:
        return 0.0, 0.0, 0.0
    ut, alt, lat, lon = where
    rho = plasma_grid.grid_density(env, int(env[base + PB_MSIS]), ut, alt, lat, lon)
    w = OMEGA_ATMOSPHERE_RAD_S
    ux, uy, uz = y[3] + w * y[1], y[4] - w * y[0], y[5]
    k = -0.5 * rho * env[base + PB_DRAG] * 1e3 * math.sqrt(ux * ux + uy * uy + uz * uz)
    return k * ux, k * uy, k * uz


@njit(cache=True)
def drag_acceleration_km_s2(y: np.ndarray, t_s: float, env: np.ndarray, base: int, theta0: float,
                            omega: float) -> tuple:
    """(ax, ay, az) [km/s^2] of the atmosphere's drag at the state y (zeros without it)."""
    return _drag(y, env, base, _where(y, t_s, env, base, theta0, omega))


@njit(cache=True)
def plasma_terms(current_a: float, y: np.ndarray, t_s: float, params: np.ndarray, env: np.ndarray,
                 base: int, theta0: float, omega: float, plasma_rate: float, bx: float, by: float,
                 bz: float, power_limit_w: float) -> tuple:
    """(the current the plasma allows [A], the drag acceleration (3) [km/s^2]) at one stage:
    :func:`available_current_a` and :func:`drag_acceleration_km_s2` from one geodetic position."""
    where = _where(y, t_s, env, base, theta0, omega)
    ax, ay, az = _drag(y, env, base, where)
    return _cap(current_a, y, params, env, base, plasma_rate, bx, by, bz, where, power_limit_w), ax, ay, az
