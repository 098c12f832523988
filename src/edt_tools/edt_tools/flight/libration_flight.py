"""The librating tether in the flight loop: the attitude sensor, the shaping of each command and the
figures of the flight (docs/libration.md).

With ``environment.libration`` the truth librates; the flight software sees only the attitude
sensor's measurement (the truth's attitude without ``navigation:``) and, with the scenario's
``libration:`` envelope, shapes each command of the controller with it
(``guidance.law.libration_shaping``). The figures are taken on the truth's attitude at every control
step: the largest |pitch| and |roll|, whether the envelope held, the share of the law's current
withheld, and a series sampled every ``SERIES_PERIOD_S`` for the report.
"""

import math
from dataclasses import dataclass, field

import numpy as np
from edt_core.guidance.law.libration_shaping import LibrationShaper
from edt_core.physics.attitude_sensor import AttitudeSensor, AttitudeSensorConfig
from edt_core.physics.plant import TetherPlant
from edt_core.physics.python_min_max import py_max
from numba import njit

from edt_tools.inputs.scenario import Scenario

SERIES_PERIOD_S: float = 60.0
"""Sampling interval of the recorded pitch, roll and currents [s]."""
F_PITCH, F_ROLL, F_NEXT_SAMPLE = 0, 1, 2
"""Indices of the loop's figures (:func:`record_attitude`'s ``figures``): the largest |pitch|,
|roll| [rad], the next sample's time [s]."""


@njit(cache=True)
def record_attitude(figures: np.ndarray, t_s: float, pitch_rad: float, roll_rad: float,
                    series_period_s: float) -> bool:
    """The truth's attitude at a control step into ``figures`` (in place); True if the step is
    sampled for the series (the first at or after the next sample's time, within 1 ns)."""
    figures[F_PITCH] = py_max(figures[F_PITCH], abs(pitch_rad))
    figures[F_ROLL] = py_max(figures[F_ROLL], abs(roll_rad))
    if t_s >= figures[F_NEXT_SAMPLE] - 1e-9:
        figures[F_NEXT_SAMPLE] = t_s + series_period_s
        return True
    return False


@dataclass
class LibrationLoop:
    """What the flight loop adds with a librating truth."""

    sensor: AttitudeSensor | None
    shaper: LibrationShaper | None
    envelope_deg: tuple[float, float] | None
    figures_now: np.ndarray = field(default_factory=lambda: np.zeros(3))
    """The largest |pitch| and |roll| so far [rad], the series' next sample [s] (``F_*``)."""
    series: dict[str, list[float]] = field(default_factory=lambda: {
        "t_s": [], "pitch_deg": [], "roll_deg": [], "nominal_A": [], "shaped_A": []})

    @property
    def max_abs_pitch_rad(self) -> float:
        return float(self.figures_now[F_PITCH])

    @property
    def max_abs_roll_rad(self) -> float:
        return float(self.figures_now[F_ROLL])

    def measured(self, t_s: float, plant: TetherPlant) -> np.ndarray:
        """The attitude the flight software holds at ``t_s``."""
        if self.sensor is None:
            return plant.attitude.copy()
        return self.sensor.measure(t_s, plant.attitude)

    def command_a(self, current_a: float, t_s: float, state: np.ndarray, plant: TetherPlant,
                  period_s: float) -> float:
        """The controller's command shaped to the measured libration (as it is without an envelope),
        and the truth's attitude recorded."""
        attitude = self.measured(t_s, plant)
        shaped = (current_a if self.shaper is None else
                  self.shaper.shape(current_a, state, attitude, t_s, period_s))
        truth = plant.attitude
        if record_attitude(self.figures_now, t_s, float(truth[0]), float(truth[1]), SERIES_PERIOD_S):
            self.sample(t_s, float(truth[0]), float(truth[1]), current_a, shaped)
        return shaped

    def sample(self, t_s: float, pitch_rad: float, roll_rad: float, nominal_a: float,
               shaped_a: float) -> None:
        """One sample of the series: the truth's attitude, the nominal and the shaped command."""
        for key, value in (("t_s", t_s), ("pitch_deg", math.degrees(pitch_rad)),
                           ("roll_deg", math.degrees(roll_rad)), ("nominal_A", nominal_a),
                           ("shaped_A", shaped_a)):
            self.series[key].append(float(value))

    def figures(self) -> dict:
        """The flight's libration figures (JSON-ready)."""
        pitch, roll = math.degrees(self.max_abs_pitch_rad), math.degrees(self.max_abs_roll_rad)
        inside = None if self.envelope_deg is None else (pitch <= self.envelope_deg[0]
                                                         and roll <= self.envelope_deg[1])
        return {"max_abs_pitch_deg": pitch, "max_abs_roll_deg": roll,
                "envelope_deg": None if self.envelope_deg is None else list(self.envelope_deg),
                "inside_envelope": inside,
                "withheld_share": 0.0 if self.shaper is None else self.shaper.withheld_share,
                "series": self.series}


def libration_loop(scenario: Scenario, model_params: np.ndarray,
                   model_env: np.ndarray) -> LibrationLoop | None:
    """The loop's libration part for a scenario (None without ``environment.libration``); the
    shaping works on the onboard field model (``model_params``, ``model_env``)."""
    lib = scenario.libration
    if lib is None:
        return None
    sensor = None
    if scenario.navigation is not None:
        config = scenario.attitude_sensor or AttitudeSensorConfig()
        sensor = AttitudeSensor(AttitudeSensorConfig(config.angle_sigma_rad, config.rate_sigma_rad_s,
                                                     config.period_s, scenario.navigation.seed))
    env = scenario.envelope
    shaper = None
    if env is not None:
        shaper = LibrationShaper(model_params, model_env, env.pitch_limit_rad, env.roll_limit_rad,
                                 1.0 if lib.masses.moment_fraction >= 0.0 else -1.0)
    return LibrationLoop(sensor, shaper, None if env is None else
                         (math.degrees(env.pitch_limit_rad), math.degrees(env.roll_limit_rad)))
