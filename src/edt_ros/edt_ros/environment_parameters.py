"""Node parameters of the realistic plant's environment and the tether circuit (plant, controller).

The defaults are the paper's ideal model: point gravity, the aligned inertial dipole, no power
limit. ``tether_resistance_ohm`` < 0 means "from the length" (1.5 mm^2 of aluminium, 280 ohm for
15 km); ``power_limit_w`` 0 means no power limit.
"""

import math

from edt_core.onboard.flight_software import Onboard
from edt_core.physics.environment import (
    DEFAULT_EPOCH_UTC,
    GRAVITY_NAMES,
    PLASMA_NAMES,
    Environment,
)
from edt_core.physics.geomagnetic_field import FIELD_NAMES, IGRF_MAX_DEGREE
from edt_core.physics.plant import Vehicle
from edt_core.physics.tether_circuit import default_tether_resistance_ohm

from edt_ros.ros_parameters import ParameterError, ParameterSpec

ENVIRONMENT_PARAMETERS = [
    ParameterSpec("env_gravity", "point", "Gravity model: point | j2", read_only=True,
                  choices=GRAVITY_NAMES),
    ParameterSpec("env_field", "aligned_dipole", "Field: aligned_dipole | tilted_dipole | igrf",
                  read_only=True, choices=FIELD_NAMES),
    ParameterSpec("env_tilt_deg", 0.0, "Tilted dipole: colatitude of the pole -e_m [deg]", 0.0, 180.0,
                  True),
    ParameterSpec("env_longitude_deg", 0.0, "Tilted dipole: east longitude of the pole [deg]",
                  -360.0, 360.0, True),
    ParameterSpec("env_igrf_degree", IGRF_MAX_DEGREE, "IGRF: highest degree [-]", 1, IGRF_MAX_DEGREE,
                  True),
    ParameterSpec("env_epoch_utc", DEFAULT_EPOCH_UTC, "Epoch of t = 0, ISO-8601 UTC", read_only=True),
    ParameterSpec("env_plasma", "inertial", "Plasma frame of the EMF: inertial | corotating",
                  read_only=True, choices=PLASMA_NAMES),
    ParameterSpec("tether_resistance_ohm", -1.0, "Tether resistance (< 0: from the length) [ohm]",
                  -1.0, 1e7, True),
    ParameterSpec("power_limit_w", 0.0, "Peak supply-power limit (0: none) [W]", 0.0, 1e9, True),
]


def environment_from_parameters(p: dict) -> Environment:
    """The :class:`Environment` of validated parameter values; ParameterError naming the field."""
    try:
        return Environment(gravity=p["env_gravity"], field=p["env_field"], tilt_deg=p["env_tilt_deg"],
                           longitude_deg=p["env_longitude_deg"], igrf_degree=p["env_igrf_degree"],
                           epoch_utc=p["env_epoch_utc"], plasma=p["env_plasma"])
    except ValueError as err:
        raise ParameterError(f"env_{err}") from None


def circuit_from_parameters(p: dict, tether_length_km: float) -> tuple[float, float]:
    """(resistance [ohm], power limit [W], inf for none)."""
    resistance = p["tether_resistance_ohm"]
    if resistance < 0.0:
        resistance = default_tether_resistance_ohm(tether_length_km)
    power = p["power_limit_w"]
    return float(resistance), (math.inf if power <= 0.0 else float(power))


def onboard_from_parameters(p: dict, current_limit_a: float | None = None) -> Onboard:
    """The vehicle and environment of a node's declared parameters (environment, circuit, mass,
    tether length, current limit; ``current_limit_a`` in place of the parameter's, e.g. a goal's):
    the flight software's onboard description, or the truth of a run's plant."""
    resistance_ohm, power_limit_w = circuit_from_parameters(p, p["tether_length_km"])
    limit_a = p["current_limit_a"] if current_limit_a is None else current_limit_a
    vehicle = Vehicle(mass_kg=p["mass_kg"], tether_length_km=p["tether_length_km"], current_limit_a=limit_a,
                      tether_resistance_ohm=resistance_ohm, power_limit_w=power_limit_w)
    return Onboard(vehicle, environment_from_parameters(p))
