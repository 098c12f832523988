"""The environment-aware guidance's onboard model and options: what the flight software believes.

- :class:`PlantModel`: the plant as the guidance knows it (its parameter and environment vectors,
  its current, resistance and power limits, the measured offsets of its own J2 drift rates), built
  from the onboard description, and the first-order J2 secular rates of Omega, omega and M on it.
- :class:`MovingTarget`: the target, another satellite's mean orbit given at its epoch, drifting
  with its own first-order J2 secular rates of Omega and omega (``scenario.target_at_scenario_epoch``
  moves it to the scenario epoch with the same rates).

Units: km, s, kg, A, rad, V, W.
"""

import math
from dataclasses import dataclass

import numpy as np

from edt_core.physics.constants import MU_EARTH_KM3_S2
from edt_core.physics.elements import wrap_2pi
from edt_core.physics.environment import ENV_GRAVITY, ENV_J2, ENV_J2_RADIUS
from edt_core.physics.gravity import j2_secular_rates


@dataclass(frozen=True)
class PlantModel:
    """What the guidance knows of the plant: its parameter and environment vectors and limits."""

    params: np.ndarray
    env: np.ndarray
    """The full environment vector (``TetherPlant.circuit_env``)."""
    current_limit_a: float
    resistance_ohm: float
    power_limit_w: float
    raan_rate_offset_rad_s: float = 0.0
    argp_rate_offset_rad_s: float = 0.0
    """Measured minus first-order J2 rates of the vehicle's own orbit (``aware.drift.measured_offsets``):
    the first-order rates miss the J2^2 terms."""
    authority_gains: tuple[float, ...] = (1.0, 1.0, 1.0, 1.0, 1.0)
    """Per paper-ordered row of the averaged matrix, the measured over the modelled control
    authority (``authority_calibration``; 1: the model as it is) [-]."""
    emf_scale: float = 1.0
    emf_bias_v: float = 0.0
    """The supply's V_emf as fitted to its telemetry, ``emf_scale`` times the model's plus
    ``emf_bias_v`` (``supply_estimate``; 1 and 0: the model as it is) [-], [V]."""

    def supply_emf_v(self, emf_v):
        """The V_emf the current band is taken at, of the model's ``emf_v`` [V] (array or float)."""
        if self.emf_scale == 1.0 and self.emf_bias_v == 0.0:
            return emf_v
        return self.emf_scale * emf_v + self.emf_bias_v

    @property
    def j2_on(self) -> bool:
        return self.env.size > 1 and self.env[ENV_GRAVITY] == 1.0

    @staticmethod
    def build(environment, mass_kg: float, tether_length_km: float, current_limit_a: float,
              resistance_ohm: float, power_limit_w: float, vehicle=None) -> "PlantModel":
        """The model of a plant with these parameters (the guidance node's view of it); with the
        ``vehicle`` (its tether and drag keys) an environment's ionosphere and atmosphere are
        modelled too (the ``plasma_environment`` block)."""
        from edt_core.physics.environment import environment_array
        from edt_core.physics.model_vectors import plant_params

        params = plant_params(mass_kg, tether_length_km, current_limit_a)
        env = environment_array(environment, resistance_ohm, power_limit_w, force_realistic=True)
        if vehicle is not None:
            from edt_core.physics.plasma_environment import with_plasma

            env = with_plasma(env, environment, vehicle)
        return PlantModel(params, env, current_limit_a, resistance_ohm, power_limit_w)

    @property
    def mass_kg(self) -> float:
        """The vehicle's mass the model holds [kg]."""
        return float(self.params[3])

    @property
    def tether_length_km(self) -> float:
        """The tether's length the model holds [km]."""
        return float(self.params[2])

    @staticmethod
    def of(plant) -> "PlantModel":
        veh = plant.vehicle
        return PlantModel(plant.params, plant.circuit_env, veh.current_limit_a, veh.resistance_ohm,
                          veh.power_limit_w)

    def first_order_rates(self, a_km: float, e: float, inclination_rad: float) -> tuple[float, float, float]:
        """(dOmega/dt, domega/dt, dM/dt) [rad/s] to first order in J2; no J2: (0, 0, n)."""
        if not self.j2_on:
            return 0.0, 0.0, math.sqrt(MU_EARTH_KM3_S2 / a_km**3)
        return j2_secular_rates(a_km, max(e, 0.0), inclination_rad, MU_EARTH_KM3_S2,
                                self.env[ENV_J2], self.env[ENV_J2_RADIUS])

    def j2_rates(self, a_km: float, e: float, inclination_rad: float) -> tuple[float, float, float]:
        """The vehicle's own drift rates: first order plus the measured offsets [rad/s]."""
        raan, argp, mean_motion = self.first_order_rates(a_km, e, inclination_rad)
        return raan + self.raan_rate_offset_rad_s, argp + self.argp_rate_offset_rad_s, mean_motion


@dataclass(frozen=True)
class MovingTarget:
    """Target mean elements [a, e, i, Omega, omega] at t = 0 (the epoch), drifting with J2."""

    elements: np.ndarray
    drift: bool = True
    epoch_s: float = 0.0
    """Time the elements are given at (simulation time from the environment's epoch) [s]."""

    def at(self, t_s: float, model: PlantModel) -> np.ndarray:
        out = np.array(self.elements[:5], dtype=float)
        if self.drift:
            raan_rate, argp_rate, _ = model.first_order_rates(out[0], out[1], out[2])
            out[3] = wrap_2pi(out[3] + raan_rate * (t_s - self.epoch_s))
            out[4] = wrap_2pi(out[4] + argp_rate * (t_s - self.epoch_s))
        return out
