"""The navigation sensor between the truth and the flight software (ROS-free).

From the truth's inertial state the sensor gives a measured state: every ``period_s`` a new fix,
the truth plus a constant bias (``position_bias_m`` on every position axis) plus Gaussian noise per
axis (``position_sigma_m``, ``velocity_sigma_m_s``; default GPS-grade, 10 m and 0.05 m/s). A fix is
lost with probability ``dropout_probability`` (the last one is kept). Between fixes the flight
software holds the last fix or propagates it on a Kepler orbit (``propagation``). The random draws
come from a numpy Generator seeded with ``seed``: the same seed gives the same measurements.
Units: km, km/s, s (the settings are in m and m/s, as users give them).
"""

import math
from dataclasses import dataclass

import numpy as np

from edt_core.physics.constants import MU_EARTH_KM3_S2
from edt_core.physics.elements import cartesian_to_elements, elements_to_cartesian

PROPAGATIONS: tuple[str, ...] = ("kepler", "hold")


@dataclass(frozen=True)
class NavigationConfig:
    """The sensor's settings (a scenario's ``navigation:`` block)."""

    position_sigma_m: float = 10.0
    velocity_sigma_m_s: float = 0.05
    period_s: float = 10.0
    position_bias_m: float = 0.0
    dropout_probability: float = 0.0
    seed: int = 1
    propagation: str = "kepler"


def kepler_propagate(state: np.ndarray, dt_s: float, mu: float = MU_EARTH_KM3_S2) -> np.ndarray:
    """The inertial state [km, km/s] ``dt_s`` later on its two-body orbit."""
    if dt_s == 0.0:
        return np.array(state, dtype=float)
    y = np.asarray(state, dtype=float)
    el = cartesian_to_elements(y[:3], y[3:], mu)
    a, e, nu = el[0], el[1], el[5]
    ecc_anomaly = 2.0 * math.atan2(math.sqrt(1.0 - e) * math.sin(0.5 * nu),
                                   math.sqrt(1.0 + e) * math.cos(0.5 * nu))
    mean_anomaly = ecc_anomaly - e * math.sin(ecc_anomaly) + math.sqrt(mu / a**3) * dt_s
    big_e = mean_anomaly
    for _ in range(30):  # Newton on Kepler's equation (e < 1)
        step = (big_e - e * math.sin(big_e) - mean_anomaly) / (1.0 - e * math.cos(big_e))
        big_e -= step
        if abs(step) < 1e-15:
            break
    el[5] = 2.0 * math.atan2(math.sqrt(1.0 + e) * math.sin(0.5 * big_e),
                             math.sqrt(1.0 - e) * math.cos(0.5 * big_e))
    r, v = elements_to_cartesian(el, mu)
    return np.concatenate([r, v])


@dataclass(frozen=True)
class Fix:
    """One measurement: its time [s] and measured inertial state [km, km/s]."""

    t_s: float
    state: np.ndarray


class NavigationSensor:
    """Measured states of the truth, one fix per ``period_s`` (the first at the first call)."""

    def __init__(self, config: NavigationConfig) -> None:
        self.config = config
        self.rng = np.random.default_rng(config.seed)
        self.sigma = np.array([config.position_sigma_m * 1e-3] * 3 + [config.velocity_sigma_m_s * 1e-3] * 3)
        self.bias = np.array([config.position_bias_m * 1e-3] * 3 + [0.0] * 3)
        self.last: Fix | None = None
        self.next_fix_s = -math.inf
        self.fresh: Fix | None = None
        """The fix the last :meth:`measure` took (None if it propagated the previous one)."""
        self.fixes = 0
        self.dropouts = 0

    def measure(self, t_s: float, truth_state: np.ndarray) -> np.ndarray:
        """The measured state at ``t_s`` (the truth's state at that time given)."""
        self.fresh = None
        if t_s >= self.next_fix_s - 1e-9:
            # draw noise and dropout every update so a dropout does not shift later draws
            noise = self.rng.standard_normal(6) * self.sigma
            lost = self.rng.random() < self.config.dropout_probability
            if lost and self.last is not None:
                self.dropouts += 1
            else:
                self.last = Fix(t_s, np.asarray(truth_state, dtype=float) + self.bias + noise)
                self.fixes += 1
                self.fresh = self.last
            start = t_s if self.next_fix_s == -math.inf else self.next_fix_s
            self.next_fix_s = start + self.config.period_s
        if self.config.propagation == "hold" or self.fresh is not None:  # a fix is given as taken
            return self.last.state.copy()
        return kepler_propagate(self.last.state, t_s - self.last.t_s)
