"""Scenario keys of the realistic plant: the ``environment:`` block, the vehicle's circuit and the
guidance's free elements.

Format (all optional; without them the paper's ideal model is used, its results unchanged)::

    environment:
      gravity: j2                 # point (default) | j2
      field: igrf                 # aligned_dipole (default, the paper) | tilted_dipole | igrf
      tilt_deg: 11.0              # tilted_dipole: colatitude of the pole -e_m, Earth-fixed [deg]
      longitude_deg: -70.0        # tilted_dipole: east longitude of that pole [deg]
      igrf_degree: 13             # igrf: highest degree, 1..13 (default 13)
      epoch_utc: 2003-01-01T00:00:00Z   # t = 0: Earth rotation angle and IGRF coefficients
      plasma: corotating          # inertial (default) | corotating: plasma frame of the EMF
      ionosphere: iri             # none (default) | iri: the plasma bounds the passive current
      atmosphere: nrlmsis         # none (default) | nrlmsis: drag
      space_weather: {f107_sfu: 150, f107a_sfu: 150, ap: 15}   # of IRI and NRLMSIS (defaults)
    vehicle: {tether_resistance_ohm: 280, power_limit_W: 5000}   # default: from the length; none
    vehicle: {tether: {width_mm: 30, thickness_mm: 0.05, conductivity_S_m: 3.57e7,
                       emitter_drop_V: 30},                       # the bare tape (defaults)
              drag_area_m2: 2, drag_coefficient: 2.2}             # the body's (the tape's added)
    guidance: {free: [argp, raan]}    # elements the transfer may leave where they end up

Each function raises ValueError whose message starts with the dotted field name; ``scenario``
turns it into a ScenarioError.
"""

import datetime as _dt
import math
from typing import Any

from edt_core.bounded_text import bounded_repr
from edt_core.guidance.element_order import FREE_ELEMENTS
from edt_core.guidance.request_checks import free_problem
from edt_core.physics.environment import GRAVITY_NAMES, PLASMA_NAMES, Environment, parse_epoch_utc
from edt_core.physics.geomagnetic_field import FIELD_NAMES, IGRF_MAX_DEGREE
from edt_core.physics.plasma_environment import ATMOSPHERE_NAMES, IONOSPHERE_NAMES, BareTether
from edt_core.physics.plasma_grid import SpaceWeather

from edt_tools.inputs import limits

ENVIRONMENT_KEYS = {"gravity", "field", "tilt_deg", "longitude_deg", "igrf_degree", "epoch_utc",
                    "plasma", "ionosphere", "atmosphere", "space_weather"}
CIRCUIT_KEYS = {"tether_resistance_ohm", "power_limit_W", "tether", "drag_area_m2", "drag_coefficient"}
TETHER_KEYS = {"width_mm": "width_mm", "thickness_mm": "thickness_mm",
               "conductivity_S_m": "conductivity_s_m", "emitter_drop_V": "emitter_drop_v"}
WEATHER_KEYS = ("f107_sfu", "f107a_sfu", "ap")
FREE_NAMES: tuple[str, ...] = tuple(FREE_ELEMENTS)


def _choice(block: dict, key: str, names: tuple[str, ...], default: str) -> str:
    value = block.get(key, default)
    if value not in names:
        raise ValueError(f"environment.{key}: must be one of {', '.join(names)}, got {bounded_repr(value)}")
    return value


def environment_from_dict(block: Any) -> Environment:
    """The ``environment:`` mapping as an :class:`Environment` (None or {}: the paper's model)."""
    if block is None:
        return Environment()
    if not isinstance(block, dict):
        raise ValueError(f"environment: must be a mapping, got {type(block).__name__}")
    unknown = sorted(set(block) - ENVIRONMENT_KEYS, key=str)
    if unknown:
        raise ValueError(f"environment.{unknown[0]}: unknown key (allowed: "
                         f"{', '.join(sorted(ENVIRONMENT_KEYS))})")
    gravity = _choice(block, "gravity", GRAVITY_NAMES, "point")
    field = _choice(block, "field", FIELD_NAMES, "aligned_dipole")
    plasma = _choice(block, "plasma", PLASMA_NAMES, "inertial")
    for key, needs in (("tilt_deg", "tilted_dipole"), ("longitude_deg", "tilted_dipole"),
                       ("igrf_degree", "igrf")):
        if key in block and field != needs:
            raise ValueError(f"environment.{key}: only with field: {needs} (field is {field})")
    tilt = limits.finite_number(block.get("tilt_deg", 0.0), "environment.tilt_deg")
    if not 0.0 <= tilt <= 180.0:
        raise ValueError(f"environment.tilt_deg: must be in [0, 180], got {tilt}")
    longitude = limits.finite_number(block.get("longitude_deg", 0.0), "environment.longitude_deg")
    limits.check_range(longitude, (-limits.MAX_ANGLE_DEG, limits.MAX_ANGLE_DEG), "environment.longitude_deg",
                       "deg")
    degree = block.get("igrf_degree", IGRF_MAX_DEGREE)
    if isinstance(degree, bool) or not isinstance(degree, int) or not 1 <= degree <= IGRF_MAX_DEGREE:
        raise ValueError(f"environment.igrf_degree: must be an integer in [1, {IGRF_MAX_DEGREE}], "
                         f"got {bounded_repr(degree)}")
    epoch, when = parse_epoch_value(block.get("epoch_utc", "2003-01-01T00:00:00Z"), "environment.epoch_utc")
    if field == "igrf" and not _dt.datetime(1900, 1, 1) <= when <= _dt.datetime(2030, 1, 1):
        raise ValueError(f"environment.epoch_utc: {epoch} outside IGRF-14 (1900 to 2030)")
    ionosphere = _choice(block, "ionosphere", IONOSPHERE_NAMES, "none")
    atmosphere = _choice(block, "atmosphere", ATMOSPHERE_NAMES, "none")
    return Environment(gravity=gravity, field=field, tilt_deg=tilt, longitude_deg=longitude,
                       igrf_degree=degree, epoch_utc=epoch, plasma=plasma, ionosphere=ionosphere,
                       atmosphere=atmosphere, space_weather=_space_weather(block.get("space_weather")))


def _space_weather(block: Any) -> SpaceWeather:
    if block is None:
        return SpaceWeather()
    if not isinstance(block, dict):
        raise ValueError(f"environment.space_weather: must be a mapping, got {type(block).__name__}")
    unknown = sorted(set(block) - set(WEATHER_KEYS), key=str)
    if unknown:
        raise ValueError(f"environment.space_weather.{unknown[0]}: unknown key (allowed: "
                         f"{', '.join(WEATHER_KEYS)})")
    values = {k: limits.finite_number(block[k], f"environment.space_weather.{k}") for k in block}
    try:
        return SpaceWeather(**values)
    except ValueError as err:
        raise ValueError(f"environment.{err}") from None


def _tether(block: Any) -> BareTether:
    if not isinstance(block, dict):
        raise ValueError(f"vehicle.tether: must be a mapping, got {type(block).__name__}")
    unknown = sorted(set(block) - set(TETHER_KEYS), key=str)
    if unknown:
        raise ValueError(f"vehicle.tether.{unknown[0]}: unknown key (allowed: {', '.join(TETHER_KEYS)})")
    return BareTether(**{TETHER_KEYS[k]: limits.finite_number(v, f"vehicle.tether.{k}")
                         for k, v in block.items()})


def parse_epoch_value(value: Any, where: str) -> tuple[str, _dt.datetime]:
    """(the epoch as an ISO-8601 UTC string, the naive UTC datetime) of an ``epoch_utc`` value (a
    string, or the datetime YAML makes of an unquoted timestamp); errors name ``where``."""
    if isinstance(value, _dt.datetime):
        if value.tzinfo is None:
            raise ValueError(f"{where}: must give the time zone (UTC, e.g. 'Z'), got {value}")
        value = value.astimezone(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%S.%fZ")
    try:
        return value, parse_epoch_utc(value)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{where}: {err}") from None


def epoch_offset_s(value: Any, where: str, environment: Environment) -> tuple[str, float]:
    """(the epoch as an ISO-8601 UTC string, its time after the environment's epoch [s]) of an
    ``epoch_utc`` value (:func:`parse_epoch_value`)."""
    value, when = parse_epoch_value(value, where)
    return value, (when - environment.epoch).total_seconds()


def circuit_from_dict(vehicle_block: dict) -> dict[str, float | None]:
    """``tether_resistance_ohm`` (>= 0; None: from the length), ``power_limit_W`` (> 0; inf), the
    bare ``tether`` and the drag keys (as given)."""
    out: dict[str, Any] = {"tether_resistance_ohm": None, "power_limit_w": math.inf}
    if "tether_resistance_ohm" in vehicle_block:
        value = limits.finite_number(vehicle_block["tether_resistance_ohm"], "vehicle.tether_resistance_ohm")
        if value < 0.0:
            raise ValueError(f"vehicle.tether_resistance_ohm: must be >= 0, got {value}")
        limits.check_range(value, (0.0, limits.MAX_RESISTANCE_OHM), "vehicle.tether_resistance_ohm", "ohm")
        out["tether_resistance_ohm"] = value
    if "power_limit_W" in vehicle_block:
        value = limits.finite_number(vehicle_block["power_limit_W"], "vehicle.power_limit_W")
        if value <= 0.0:
            raise ValueError(f"vehicle.power_limit_W: must be > 0, got {value}")
        limits.check_range(value, (0.0, limits.MAX_POWER_W), "vehicle.power_limit_W", "W")
        out["power_limit_w"] = value
    if "tether" in vehicle_block:
        out["tether"] = _tether(vehicle_block["tether"])
    for key, low in (("drag_area_m2", 0.0), ("drag_coefficient", 0.0)):
        if key in vehicle_block:
            value = limits.finite_number(vehicle_block[key], f"vehicle.{key}")
            if not low <= value <= 1e4:
                raise ValueError(f"vehicle.{key}: must be in [0, 1e4], got {value}")
            out[key] = value
    return out


def free_from_value(value: Any) -> tuple[str, ...]:
    """``guidance.free``: a list drawn from argp, raan (no repeats)."""
    if value is None:
        return ()
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise ValueError(f"guidance.free: must be a list of {', '.join(FREE_NAMES)}, "
                         f"got {bounded_repr(value)}")
    problem = free_problem(value, "guidance.free")
    if problem is not None:
        raise ValueError(problem)
    return tuple(value)
