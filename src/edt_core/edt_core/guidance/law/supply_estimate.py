"""What the flight software learns of the supply it does not know exactly: the tether's resistance
and the error of its modelled motional EMF, fitted to the supply's own telemetry.

Each control period the vehicle's power system reports the current it delivered and the power it
drew (``OrbitalElements.current_a``, ``supply_power_w``): P = I (I R - V_emf) on the truth, so its
voltage V_s = P / I = I R - V_emf. With the truth's EMF written as the onboard model's V_o times a
scale k plus a bias b (a tether length or field strength that differs scales it; a field model of
low degree adds a part that wanders along the orbit), V_s = R I - k V_o - b is linear in (R, k, b):
a least-squares fit with exponential forgetting, kept in information form (the sum of each
period's outer product, which stays positive however long the data leave a direction unexcited,
as the bang-bang current at the power limit, a function of V_emf alone, does for long stretches),
regularised by the prior (the onboard resistance, k = 1, no bias), to which an unexcited direction
returns. The values given out are held within ``LIMITS`` of the prior. The controller clips with
the fitted values, and the guidance plans its band with them. Units: A, W, V, ohm.
"""

import math

import numpy as np

from edt_core.physics.environment import emf_and_field

FORGETTING: float = 0.9995
"""Weight kept per control period by the older observations (a memory of about 2,000 periods) [-]."""
PRIOR_SIGMA: tuple[float, float, float] = (0.2, 0.2, 300.0)
"""1-sigma of the prior: resistance as a fraction of the onboard value [-], EMF scale [-], EMF
bias [V]."""
MIN_CURRENT_A: float = 0.05
"""Periods with a smaller |I| are not fitted (V_s = P / I is not defined at 0 A) [A]."""
MIN_OBSERVATIONS: int = 30
"""Observations before the fit is used [-]."""
LIMITS: tuple[tuple[float, float], tuple[float, float], float] = ((0.5, 2.0), (0.5, 2.0), 1000.0)
"""The fitted values given out are held within: resistance [0.5, 2] times the onboard value, EMF
scale [0.5, 2], |EMF bias| 1000 V (a fit beyond them is no model of this supply)."""


class SupplyEstimate:
    """The recursive fit of (R, k, b) from the supply's telemetry, on the onboard ``model``."""

    def __init__(self, model) -> None:
        self.model = model
        r0 = float(model.resistance_ohm)
        self.prior = np.array([r0, 1.0, 0.0])
        sigma = np.array([PRIOR_SIGMA[0] * max(r0, 1.0), PRIOR_SIGMA[1], PRIOR_SIGMA[2]])
        self.prior_information = np.diag(1.0 / (sigma * sigma))
        self.information = np.zeros((3, 3))
        """The forgetting sum of regressor outer products over the data's variance [per unit^2]."""
        self.weighted = np.zeros(3)
        """The forgetting sum of regressor times observation [per unit]."""
        self._theta: np.ndarray | None = self.prior.copy()
        """The fit (R, k, b), solved when read after an update (None: not solved yet)."""
        self.observations = 0
        self.last_taken: tuple | None = None
        """(step, t_s, state) of the last step taken: the start of the period reported next."""

    @property
    def theta(self) -> np.ndarray:
        """The regularised least-squares fit (R [ohm], k [-], b [V])."""
        if self._theta is None:
            self._theta = np.linalg.solve(self.information + self.prior_information,
                                          self.weighted + self.prior_information @ self.prior)
        return self._theta

    @property
    def ready(self) -> bool:
        return self.observations >= MIN_OBSERVATIONS

    @property
    def resistance_ohm(self) -> float:
        """The fitted resistance (the onboard value until :attr:`ready`), at least 0 [ohm]."""
        r0 = float(self.model.resistance_ohm)
        if not self.ready:
            return r0
        lo, hi = LIMITS[0]
        return min(max(float(self.theta[0]), lo * r0), hi * r0)

    @property
    def emf_scale(self) -> float:
        """The fitted truth-over-model EMF scale k (1 until :attr:`ready`) [-]."""
        lo, hi = LIMITS[1]
        return min(max(float(self.theta[1]), lo), hi) if self.ready else 1.0

    @property
    def emf_bias_v(self) -> float:
        """The fitted EMF bias b (0 until :attr:`ready`) [V]."""
        bound = LIMITS[2]
        return min(max(float(self.theta[2]), -bound), bound) if self.ready else 0.0

    def emf_v(self, model_emf_v: float) -> float:
        """The truth's V_emf as fitted, k V_o + b, of the model's ``model_emf_v`` [V]."""
        return self.emf_scale * model_emf_v + self.emf_bias_v

    def take(self, step: int, t_s: float, state: np.ndarray, current_a: float, power_w: float) -> None:
        """The measured ``state`` of control step ``step`` at ``t_s`` and the telemetry that came
        with it (the period that ended there); a step given again adds nothing."""
        last = self.last_taken
        if last is not None and step == last[0]:
            return
        if last is not None and step == last[0] + 1:
            self.observe(last[2], last[1], current_a, power_w)
        self.last_taken = (step, t_s, np.array(state, dtype=float))

    def adopt(self, information: np.ndarray, weighted: np.ndarray, observations: int,
              last_taken: tuple | None, updated: bool) -> None:
        """The sums as the same :meth:`take` calls made elsewhere left them (a compiled stretch of
        steps); ``updated``: they changed, so the fit is solved again when read."""
        self.information, self.weighted, self.observations = information, weighted, observations
        self.last_taken = last_taken
        if updated:
            self._theta = None

    def observe(self, state: np.ndarray, t_s: float, current_a: float, power_w: float) -> None:
        """One period's telemetry: ``current_a`` delivered and ``power_w`` drawn from the start of
        the period whose measured inertial ``state`` [km, km/s] and time ``t_s`` are given."""
        if not (abs(current_a) >= MIN_CURRENT_A and math.isfinite(power_w)):
            return
        emf_model = float(emf_and_field(state, t_s, self.model.params, self.model.env)[0])
        self.update(np.array([current_a, -emf_model, -1.0]), power_w / current_a)

    def update(self, regressor: np.ndarray, y_v: float) -> None:
        """One period's V_s = regressor . (R, k, b), weighted as one volt of noise."""
        self.information = FORGETTING * self.information + np.outer(regressor, regressor)
        self.weighted = FORGETTING * self.weighted + regressor * y_v
        self._theta = None
        self.observations += 1
