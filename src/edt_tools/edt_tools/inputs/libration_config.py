"""Scenario keys of the librating tether (docs/libration.md): the truth's attitude model, the mass
distribution and the controller's envelope.

Format (all optional; without ``environment.libration`` the tether stays along the vertical)::

    vehicle: {mass_kg: 1000, tip_mass_kg: 50, tether_mass_kg: 20}   # main body = the rest
    environment:
      libration: dumbbell         # or {model: dumbbell, pitch_deg: 5, roll_deg: 2,
                                  #     pitch_rate_deg_s: 0, roll_rate_deg_s: 0}
    libration: {pitch_limit_deg: 20, roll_limit_deg: 15}   # the controller keeps inside this
    navigation: {libration_angle_sigma_deg: 0.1, libration_rate_sigma_deg_s: 1.0e-4,
                 libration_period_s: 10, ...}   # the attitude sensor (with the navigation keys)

Each function raises ValueError whose message starts with the dotted field name.
"""

import math
from dataclasses import dataclass
from typing import Any

from edt_core.bounded_text import bounded_repr
from edt_core.physics.attitude_sensor import AttitudeSensorConfig
from edt_core.physics.libration import MODELS, Libration, MassDistribution

from edt_tools.inputs import limits

MASS_KEYS = {"tip_mass_kg", "tether_mass_kg"}
ATTITUDE_KEYS = {"model", "pitch_deg", "roll_deg", "pitch_rate_deg_s", "roll_rate_deg_s"}
ENVELOPE_KEYS = {"pitch_limit_deg", "roll_limit_deg"}
SENSOR_BOUNDS = {"libration_angle_sigma_deg": (0.0, 90.0), "libration_rate_sigma_deg_s": (0.0, 10.0),
                 "libration_period_s": (1.0e-3, 1.0e5)}


@dataclass(frozen=True)
class LibrationEnvelope:
    """The libration the controller keeps the measured attitude inside [rad]."""

    pitch_limit_rad: float
    roll_limit_rad: float


def masses_from_dict(vehicle_block: dict, mass_kg: float) -> MassDistribution:
    values = {}
    for key in sorted(MASS_KEYS):
        value = limits.finite_number(vehicle_block.get(key, 0.0), f"vehicle.{key}")
        if value < 0.0:
            raise ValueError(f"vehicle.{key}: must be >= 0, got {value}")
        values[key] = value
    try:
        return MassDistribution(mass_kg, **values)
    except ValueError as err:
        raise ValueError(f"vehicle.{err}") from None


def libration_from_dict(value: Any, vehicle_block: dict, mass_kg: float) -> Libration | None:
    """``environment.libration`` (a model name or a mapping) over ``vehicle:``'s masses; None if absent."""
    if value is None:
        if MASS_KEYS & set(vehicle_block):
            key = sorted(MASS_KEYS & set(vehicle_block))[0]
            raise ValueError(f"vehicle.{key}: only with environment.libration")
        return None
    block = {"model": value} if isinstance(value, str) else value
    if not isinstance(block, dict):
        raise ValueError(f"environment.libration: must be a model name ({', '.join(MODELS)}) or a "
                         f"mapping, got {bounded_repr(value)}")
    unknown = sorted(set(block) - ATTITUDE_KEYS, key=str)
    if unknown:
        raise ValueError(f"environment.libration.{unknown[0]}: unknown key (allowed: "
                         f"{', '.join(sorted(ATTITUDE_KEYS))})")
    model = block.get("model", "dumbbell")
    if model not in MODELS:
        raise ValueError(f"environment.libration.model: must be one of {', '.join(MODELS)}, "
                         f"got {bounded_repr(model)}")
    angles = {}
    for key in ("pitch_deg", "roll_deg", "pitch_rate_deg_s", "roll_rate_deg_s"):
        angles[key] = math.radians(limits.finite_number(block.get(key, 0.0), f"environment.libration.{key}"))
    if not abs(angles["roll_deg"]) < 0.5 * math.pi:
        raise ValueError(f"environment.libration.roll_deg: must be inside (-90, 90), "
                         f"got {math.degrees(angles['roll_deg'])}")
    return Libration(masses_from_dict(vehicle_block, mass_kg), angles["pitch_deg"], angles["roll_deg"],
                     angles["pitch_rate_deg_s"], angles["roll_rate_deg_s"], model)


def envelope_from_dict(value: Any) -> LibrationEnvelope | None:
    """The top-level ``libration:`` block; None if absent."""
    if value is None:
        return None
    if not isinstance(value, dict):
        raise ValueError(f"libration: must be a mapping, got {bounded_repr(value)}")
    unknown = sorted(set(value) - ENVELOPE_KEYS, key=str)
    if unknown:
        raise ValueError(f"libration.{unknown[0]}: unknown key (allowed: {', '.join(sorted(ENVELOPE_KEYS))})")
    limits_rad = []
    for key in ("pitch_limit_deg", "roll_limit_deg"):
        if key not in value:
            raise ValueError(f"libration.{key}: missing (required)")
        deg = limits.finite_number(value[key], f"libration.{key}")
        if not 0.0 < deg < 90.0:
            raise ValueError(f"libration.{key}: must be in (0, 90), got {deg}")
        limits_rad.append(math.radians(deg))
    return LibrationEnvelope(*limits_rad)


def attitude_sensor_from_dict(navigation_block: dict) -> AttitudeSensorConfig | None:
    """The ``navigation:`` block's ``libration_*`` keys (the seed is the navigation's); None if none."""
    given = {k: v for k, v in navigation_block.items() if k in SENSOR_BOUNDS}
    if not given:
        return None
    values = {}
    for key, (low, high) in SENSOR_BOUNDS.items():
        default = {"libration_angle_sigma_deg": 0.1, "libration_rate_sigma_deg_s": 1.0e-4,
                   "libration_period_s": 10.0}[key]
        value = limits.finite_number(given.get(key, default), f"navigation.{key}")
        if not low <= value <= high:
            raise ValueError(f"navigation.{key}: must be in [{low:g}, {high:g}], got {value:g}")
        values[key] = value
    return AttitudeSensorConfig(math.radians(values["libration_angle_sigma_deg"]),
                                math.radians(values["libration_rate_sigma_deg_s"]),
                                values["libration_period_s"])
