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
from numba import njit

T_LAST, T_NEXT = 0, 1
"""Indices of the sensor's times (:func:`take_attitude`'s ``times``): the last measurement's, the
next one's [s]."""


@njit(cache=True)
def take_attitude(t_s: float, truth_attitude: np.ndarray, rng: np.random.Generator, sigma: np.ndarray,
                  period_s: float, held: np.ndarray, times: np.ndarray) -> None:
    """The measurement held at ``t_s``, in place: when one is due (``times[T_NEXT]``, within 1 ns),
    ``held`` becomes the truth plus ``Generator.standard_normal(4)`` times ``sigma`` and the next is
    due one period after the one just due (after ``t_s`` for the first); else nothing changes."""
    if t_s >= times[T_NEXT] - 1e-9:
        held[:] = truth_attitude + rng.standard_normal(4) * sigma
        times[T_LAST] = t_s
        start = t_s if times[T_NEXT] == -math.inf else times[T_NEXT]
        times[T_NEXT] = start + period_s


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
        self.held = np.zeros(4)
        """The measurement held since ``last_t_s`` (zeros before the first)."""
        self.times = np.array([-math.inf, -math.inf])
        """The last measurement's time and the next one's [s] (``T_LAST``, ``T_NEXT``)."""

    @property
    def last_t_s(self) -> float:
        return float(self.times[T_LAST])

    @property
    def next_s(self) -> float:
        return float(self.times[T_NEXT])

    def measure(self, t_s: float, truth_attitude: np.ndarray) -> np.ndarray:
        """The measurement the flight software holds at ``t_s`` (the truth's attitude then given)."""
        take_attitude(float(t_s), np.asarray(truth_attitude, dtype=float), self.rng, self.sigma,
                      float(self.config.period_s), self.held, self.times)
        return self.held.copy()
