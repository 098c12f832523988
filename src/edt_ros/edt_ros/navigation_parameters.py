"""The navigation sensor's node parameters (the plant node's ``nav_*``; a scenario's ``navigation:``).

``nav_enabled`` false (the default): the flight software is given the truth's elements, as without
a ``navigation:`` block. True: the plant node measures its state with
``edt_core.physics.navigation.NavigationSensor`` and publishes the measured elements on
``elements`` and the truth on ``elements_truth``.
"""

from dataclasses import fields

from edt_core.physics.navigation import PROPAGATIONS, NavigationConfig

from edt_ros.ros_parameters import ParameterSpec

NAVIGATION_PARAMETERS = [
    ParameterSpec("nav_enabled", False, "Measure the state with the navigation sensor (the flight "
                  "software sees only the measurement) [-]", read_only=True),
    ParameterSpec("nav_position_sigma_m", 10.0, "Position noise, sigma per axis [m]", 0.0, 1e6, True),
    ParameterSpec("nav_velocity_sigma_m_s", 0.05, "Velocity noise, sigma per axis [m/s]", 0.0, 1e4, True),
    ParameterSpec("nav_period_s", 10.0, "Time between fixes [s]", 0.001, 86400.0, True),
    ParameterSpec("nav_position_bias_m", 0.0, "Position bias on every axis [m]", -1e6, 1e6, True),
    ParameterSpec("nav_dropout_probability", 0.0, "Probability that a fix is lost [-]", 0.0, 1.0, True),
    ParameterSpec("nav_seed", 1, "Seed of the sensor's random draws [-]", 0, 2**62, True),
    ParameterSpec("nav_propagation", "kepler", "Between fixes: kepler | hold", read_only=True,
                  choices=PROPAGATIONS),
]


PREFIX = "nav_"
"""``nav_<field>`` is the parameter of each ``NavigationConfig`` field."""


def navigation_from_parameters(p: dict) -> NavigationConfig | None:
    """The sensor's settings from declared ``nav_*`` values; None when ``nav_enabled`` is false."""
    if not p["nav_enabled"]:
        return None
    return NavigationConfig(**{f.name: p[PREFIX + f.name] for f in fields(NavigationConfig)})


def navigation_parameters(config: NavigationConfig) -> dict:
    """The ``nav_*`` values (each of its parameter's type) that give the plant ``config``."""
    types = {spec.name: type(spec.default) for spec in NAVIGATION_PARAMETERS}
    return {"nav_enabled": True} | {PREFIX + f.name: types[PREFIX + f.name](getattr(config, f.name))
                                    for f in fields(NavigationConfig)}
