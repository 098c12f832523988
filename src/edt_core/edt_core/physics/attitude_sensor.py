"""The libration sensor between the truth's attitude and the flight software (ROS-free).

Every ``period_s`` a new measurement of the tether's pitch and roll (rad) and their rates (rad/s):
the truth plus Gaussian noise (``angle_sigma_rad`` on each angle, ``rate_sigma_rad_s`` on each
rate); between measurements the flight software holds the last one. The draws come from a numpy
Generator seeded with ``(seed, 1)``, ``seed`` the navigation sensor's: the same seed gives the same
measurements, and a stream apart from the navigation's.
"""

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class AttitudeSensorConfig:
    """The sensor's settings (the ``navigation:`` block's ``libration_*`` keys), in rad, rad/s, s."""

    angle_sigma_rad: float = math.radians(0.1)
    rate_sigma_rad_s: float = math.radians(1e-4)
    period_s: float = 10.0
    seed: int = 1


class AttitudeSensor:
    """Measured [pitch, roll, pitch rate, roll rate] of the truth, one per ``period_s``."""

    def __init__(self, config: AttitudeSensorConfig) -> None:
        self.config = config
        self.rng = np.random.default_rng((config.seed, 1))
        self.sigma = np.array([config.angle_sigma_rad] * 2 + [config.rate_sigma_rad_s] * 2)
        self.last: np.ndarray | None = None
        self.last_t_s = -math.inf
        self.next_s = -math.inf

    def measure(self, t_s: float, truth_attitude: np.ndarray) -> np.ndarray:
        """The measurement the flight software holds at ``t_s`` (the truth's attitude then given)."""
        if t_s >= self.next_s - 1e-9:
            self.last = np.asarray(truth_attitude, dtype=float) + self.rng.standard_normal(4) * self.sigma
            self.last_t_s = t_s
            start = t_s if self.next_s == -math.inf else self.next_s
            self.next_s = start + self.config.period_s
        return self.last.copy()
