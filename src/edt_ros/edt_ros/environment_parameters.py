"""Node parameters of the realistic plant's environment and the tether circuit (plant, controller).

The defaults are the paper's ideal model: point gravity, the aligned inertial dipole, no power
limit. ``tether_resistance_ohm`` < 0 means "from the length" (1.5 mm^2 of aluminium, 280 ohm for
15 km); ``power_limit_w`` 0 means no power limit. The plasma (``env_ionosphere``,
``env_atmosphere``, the space weather, the bare tape ``tether_*`` and the drag area) is that of the
scenario's ``environment:`` and ``vehicle:`` (docs/plasma.md); ``tether_width_mm`` 0 means no
``vehicle.tether`` block (the default tape).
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
from edt_core.physics.oml_collection import ALUMINIUM_CONDUCTIVITY_S_M
from edt_core.physics.plant import Vehicle
from edt_core.physics.plasma_environment import ATMOSPHERE_NAMES, IONOSPHERE_NAMES, BareTether
from edt_core.physics.plasma_grid import SpaceWeather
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
    ParameterSpec("env_ionosphere", "none", "Ionosphere bounding the collected current: none | iri",
                  read_only=True, choices=IONOSPHERE_NAMES),
    ParameterSpec("env_atmosphere", "none", "Atmosphere of the drag: none | nrlmsis", read_only=True,
                  choices=ATMOSPHERE_NAMES),
    ParameterSpec("env_f107_sfu", SpaceWeather.f107_sfu, "Space weather: F10.7 of the day [sfu]",
                  50.0, 400.0, True),
    ParameterSpec("env_f107a_sfu", SpaceWeather.f107a_sfu, "Space weather: F10.7, 81-day mean [sfu]",
                  50.0, 400.0, True),
    ParameterSpec("env_ap", SpaceWeather.ap, "Space weather: daily Ap [-]", 0.0, 400.0, True),
    ParameterSpec("tether_width_mm", 0.0, "Bare tape width (0: the default tape) [mm]", 0.0, 1e4, True),
    ParameterSpec("tether_thickness_mm", BareTether.thickness_mm, "Bare tape thickness [mm]",
                  1e-6, 1e3, True),
    ParameterSpec("tether_conductivity_s_m", ALUMINIUM_CONDUCTIVITY_S_M, "Tape conductivity [S/m]",
                  1.0, 1e9, True),
    ParameterSpec("emitter_drop_v", BareTether.emitter_drop_v, "Cathodic emitter voltage drop [V]",
                  0.0, 1e5, True),
    ParameterSpec("drag_area_m2", 0.0, "Body drag area, the tape's added [m^2]", 0.0, 1e6, True),
    ParameterSpec("drag_coefficient", 2.2, "Drag coefficient C_D of the body and the tape [-]",
                  0.0, 100.0, True),
]


def environment_from_parameters(p: dict) -> Environment:
    """The :class:`Environment` of validated parameter values; ParameterError naming the field."""
    try:
        return Environment(gravity=p["env_gravity"], field=p["env_field"], tilt_deg=p["env_tilt_deg"],
                           longitude_deg=p["env_longitude_deg"], igrf_degree=p["env_igrf_degree"],
                           epoch_utc=p["env_epoch_utc"], plasma=p["env_plasma"],
                           ionosphere=p["env_ionosphere"], atmosphere=p["env_atmosphere"],
                           space_weather=SpaceWeather(p["env_f107_sfu"], p["env_f107a_sfu"], p["env_ap"]))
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
                      tether_resistance_ohm=resistance_ohm, power_limit_w=power_limit_w,
                      tether=tether_from_parameters(p), drag_area_m2=p["drag_area_m2"],
                      drag_coefficient=p["drag_coefficient"])
    return Onboard(vehicle, environment_from_parameters(p))


def tether_from_parameters(p: dict) -> BareTether | None:
    """The bare tape of the ``tether_*`` parameters; None for ``tether_width_mm`` 0 (the default)."""
    if p["tether_width_mm"] <= 0.0:
        return None
    try:
        return BareTether(p["tether_width_mm"], p["tether_thickness_mm"], p["tether_conductivity_s_m"],
                          p["emitter_drop_v"])
    except ValueError as err:
        raise ParameterError(str(err).removeprefix("vehicle.")) from None


def tether_values(tether: BareTether | None) -> dict:
    """The ``tether_*`` parameter values of a vehicle's tape (None: the default tape's, width 0)."""
    tape = BareTether() if tether is None else tether
    return {"tether_width_mm": 0.0 if tether is None else float(tape.width_mm),
            "tether_thickness_mm": float(tape.thickness_mm),
            "tether_conductivity_s_m": float(tape.conductivity_s_m),
            "emitter_drop_v": float(tape.emitter_drop_v)}
