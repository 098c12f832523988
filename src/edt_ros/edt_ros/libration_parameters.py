"""Node parameters of the librating tether (docs/libration.md): the truth's dumbbell and its
attitude sensor (plant), the controller's envelope (current controller).

Angles in rad and rates in rad/s, as the core holds them, so that the graph starts from the same
floats as the in-process engine. ``libration_enabled`` false is the rigid tether along the
vertical; ``envelope_pitch_limit_rad`` 0 means no shaping.
"""

import math

from edt_core.guidance.law.libration_shaping import LibrationShaper
from edt_core.physics.attitude_sensor import AttitudeSensor, AttitudeSensorConfig
from edt_core.physics.libration import Libration, MassDistribution

from edt_ros.ros_parameters import ParameterError, ParameterSpec

_SENSOR = AttitudeSensorConfig()
HALF_PI = 0.5 * math.pi

PLANT_LIBRATION_PARAMETERS = [
    ParameterSpec("libration_enabled", False, "The tether librates (environment.libration: dumbbell)",
                  read_only=True),
    ParameterSpec("tip_mass_kg", 0.0, "Tip mass at the upper end [kg]", 0.0, 1e6, True),
    ParameterSpec("tether_mass_kg", 0.0, "The tether's own mass [kg]", 0.0, 1e6, True),
    ParameterSpec("libration_pitch_rad", 0.0, "Initial pitch [rad]", -10.0, 10.0, True),
    ParameterSpec("libration_roll_rad", 0.0, "Initial roll [rad]", -HALF_PI, HALF_PI, True),
    ParameterSpec("libration_pitch_rate_rad_s", 0.0, "Initial pitch rate [rad/s]", -1.0, 1.0, True),
    ParameterSpec("libration_roll_rate_rad_s", 0.0, "Initial roll rate [rad/s]", -1.0, 1.0, True),
    ParameterSpec("libration_angle_sigma_rad", _SENSOR.angle_sigma_rad,
                  "With nav_enabled: the attitude sensor's noise on each angle [rad]", 0.0, HALF_PI, True),
    ParameterSpec("libration_rate_sigma_rad_s", _SENSOR.rate_sigma_rad_s,
                  "With nav_enabled: the attitude sensor's noise on each rate [rad/s]", 0.0, 1.0, True),
    ParameterSpec("libration_period_s", _SENSOR.period_s,
                  "With nav_enabled: time between attitude measurements [s]", 1e-3, 1e5, True),
]

CONTROLLER_LIBRATION_PARAMETERS = [
    ParameterSpec("envelope_pitch_limit_rad", 0.0,
                  "Libration envelope: |pitch| kept below this by shaping the current (0: none) [rad]",
                  0.0, HALF_PI, True),
    ParameterSpec("envelope_roll_limit_rad", 0.0, "Libration envelope: |roll| limit [rad]", 0.0, HALF_PI,
                  True),
    ParameterSpec("libration_moment_sign", 1.0,
                  "Sign of the current profile's first moment about the centre of mass [-]", -1.0, 1.0,
                  True),
]


def libration_from_parameters(p: dict) -> Libration | None:
    """The truth's dumbbell of the plant's parameters (None: rigid); ParameterError naming the field."""
    if not p["libration_enabled"]:
        return None
    try:
        masses = MassDistribution(p["mass_kg"], p["tip_mass_kg"], p["tether_mass_kg"])
        return Libration(masses, p["libration_pitch_rad"], p["libration_roll_rad"],
                         p["libration_pitch_rate_rad_s"], p["libration_roll_rate_rad_s"])
    except ValueError as err:
        raise ParameterError(str(err)) from None


def attitude_sensor_from_parameters(p: dict) -> AttitudeSensor | None:
    """The plant's attitude sensor (with ``nav_enabled``, seeded with ``nav_seed``); None: the flight
    software sees the truth's attitude."""
    if not (p["libration_enabled"] and p["nav_enabled"]):
        return None
    return AttitudeSensor(AttitudeSensorConfig(p["libration_angle_sigma_rad"],
                                               p["libration_rate_sigma_rad_s"], p["libration_period_s"],
                                               p["nav_seed"]))


def libration_values(libration: Libration | None, sensor: AttitudeSensorConfig | None) -> dict:
    """The plant's libration parameter values of a scenario's dumbbell and sensor settings."""
    if libration is None:
        return {"libration_enabled": False}
    config = _SENSOR if sensor is None else sensor
    return {"libration_enabled": True, "tip_mass_kg": float(libration.masses.tip_mass_kg),
            "tether_mass_kg": float(libration.masses.tether_mass_kg),
            "libration_pitch_rad": float(libration.pitch_rad),
            "libration_roll_rad": float(libration.roll_rad),
            "libration_pitch_rate_rad_s": float(libration.pitch_rate_rad_s),
            "libration_roll_rate_rad_s": float(libration.roll_rate_rad_s),
            "libration_angle_sigma_rad": float(config.angle_sigma_rad),
            "libration_rate_sigma_rad_s": float(config.rate_sigma_rad_s),
            "libration_period_s": float(config.period_s)}


def shaper_from_parameters(p: dict, model) -> LibrationShaper | None:
    """The controller's shaper of the envelope parameters on its onboard model
    (``onboard_model.PlantModel``: its field); None without an envelope."""
    if p["envelope_pitch_limit_rad"] <= 0.0:
        return None
    return LibrationShaper(model.params, model.env, p["envelope_pitch_limit_rad"],
                           p["envelope_roll_limit_rad"], p["libration_moment_sign"])


def envelope_values(envelope, libration: Libration | None) -> dict:
    """The controller's envelope parameter values of a scenario's ``libration:`` block (None: none)
    and its dumbbell (the first moment's sign)."""
    if envelope is None or libration is None:
        return {"envelope_pitch_limit_rad": 0.0}
    return {"envelope_pitch_limit_rad": float(envelope.pitch_limit_rad),
            "envelope_roll_limit_rad": float(envelope.roll_limit_rad),
            "libration_moment_sign": 1.0 if libration.masses.moment_fraction >= 0.0 else -1.0}
