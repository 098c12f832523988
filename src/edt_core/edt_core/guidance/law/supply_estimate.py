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
returns. On a model that carries the ionosphere only the periods against the modelled EMF (thrust)
are fitted: along it the truth's supply voltage is that of the OML profile
(``plasma_environment.supply_power_on_plasma_w``), not the circuit's. The values given out are
held within ``LIMITS`` of the prior. The controller clips with the fitted values, and the guidance
plans its band with them.

The fit's arithmetic is compiled (:func:`take_telemetry`, :func:`fitted_supply`: solved only when
the sums changed) on the arrays :class:`SupplyEstimate` keeps, so that the engine's compiled
stretch of steps (``edt_tools.flight.stretch_kernel``) runs the same on them. Units: A, W, V, ohm.
"""

import math

import numpy as np
from numba import njit

from edt_core.physics.environment import ENV_SIZE, emf_and_field
from edt_core.physics.plasma_environment import carries_ionosphere
from edt_core.physics.python_min_max import py_max, py_min

FORGETTING: float = 0.9995
"""Weight kept per control period by the older observations (a memory of about 2,000 periods) [-]."""
PRIOR_SIGMA: tuple[float, float, float] = (0.2, 0.2, 300.0)
"""1-sigma of the prior: resistance as a fraction of the onboard value [-], EMF scale [-], EMF
bias [V]."""
MIN_CURRENT_A: float = 0.05
"""Periods with a smaller |I| are not fitted (V_s = P / I is not defined at 0 A) [A]."""
MODE_MARGIN_V: float = 100.0
"""On a model with the ionosphere, a period is fitted only if its current flows against the
modelled EMF by more than this: along the EMF (the drag mode) the supply's voltage is the OML
profile's, which V_s = I R - V_emf does not describe, and within it of 0 V the truth's EMF may
have the other sign [V]."""
MIN_OBSERVATIONS: int = 30
"""Observations before the fit is used [-]."""
LIMITS: tuple[tuple[float, float], tuple[float, float], float] = ((0.5, 2.0), (0.5, 2.0), 1000.0)
"""The fitted values given out are held within: resistance [0.5, 2] times the onboard value, EMF
scale [0.5, 2], |EMF bias| 1000 V (a fit beyond them is no model of this supply)."""


N_OBSERVATIONS, N_LAST_STEP, N_HAS_LAST, N_STALE = 0, 1, 2, 3
"""Indices of ``SupplyEstimate.counts``: the periods fitted, the control step last taken, whether
one was (1) or not (0), whether the sums changed since the fit was solved (1) [-]."""


@njit(cache=True)
def add_observation(information: np.ndarray, weighted: np.ndarray, counts: np.ndarray,
                    regressor: np.ndarray, y_v: float) -> None:
    """One period's V_s = regressor . (R, k, b), weighted as one volt of noise, into the forgetting
    sums (in place; ``counts`` as ``SupplyEstimate.counts``)."""
    for row in range(3):
        for col in range(3):
            information[row, col] = FORGETTING * information[row, col] + regressor[row] * regressor[col]
    for row in range(3):
        weighted[row] = FORGETTING * weighted[row] + regressor[row] * y_v
    counts[N_OBSERVATIONS] += 1
    counts[N_STALE] = 1


@njit(cache=True)
def observe_telemetry(information: np.ndarray, weighted: np.ndarray, counts: np.ndarray,
                      state: np.ndarray, t_s: float, current_a: float, power_w: float,
                      params: np.ndarray, env: np.ndarray) -> None:
    """One period's telemetry: ``current_a`` delivered and ``power_w`` drawn from the start of the
    period whose measured inertial ``state`` [km, km/s] and time ``t_s`` are given, with the EMF of
    the onboard model (``params``, ``env``); a period of too little current or no finite power adds
    nothing, nor, where the model carries the ionosphere, one whose current does not flow against
    the modelled EMF by ``MODE_MARGIN_V`` (the model expects the OML profile to set the supply's
    voltage there)."""
    if not (abs(current_a) >= MIN_CURRENT_A and math.isfinite(power_w)):
        return
    emf_model = emf_and_field(state, t_s, params, env)[0]
    if carries_ionosphere(env, ENV_SIZE) and current_a * emf_model > -MODE_MARGIN_V * abs(current_a):
        return
    add_observation(information, weighted, counts, np.array([current_a, -emf_model, -1.0]),
                    power_w / current_a)


@njit(cache=True)
def take_telemetry(information: np.ndarray, weighted: np.ndarray, counts: np.ndarray,
                   last_t_s: np.ndarray, last_state: np.ndarray, step: int, t_s: float,
                   state: np.ndarray, current_a: float, power_w: float, params: np.ndarray,
                   env: np.ndarray) -> None:
    """The measured ``state`` of control step ``step`` at ``t_s`` and the telemetry that came with
    it (the period that ended there, fitted if the step follows the last one taken, whose time and
    state ``last_t_s[0]``, ``last_state`` hold); a step given again adds nothing."""
    taken = counts[N_HAS_LAST] == 1
    if taken and step == counts[N_LAST_STEP]:
        return
    if taken and step == counts[N_LAST_STEP] + 1:
        observe_telemetry(information, weighted, counts, last_state, last_t_s[0], current_a, power_w,
                          params, env)
    counts[N_LAST_STEP] = step
    counts[N_HAS_LAST] = 1
    last_t_s[0] = t_s
    last_state[:] = state


@njit(cache=True)
def is_ready(counts: np.ndarray) -> bool:
    """Enough periods fitted (``MIN_OBSERVATIONS``) for the fit to be used."""
    return counts[N_OBSERVATIONS] >= MIN_OBSERVATIONS


@njit(cache=True)
def solve_fit(information: np.ndarray, weighted: np.ndarray, prior_information: np.ndarray,
              prior_rhs: np.ndarray) -> np.ndarray:
    """The regularised least-squares fit (R [ohm], k [-], b [V]) of the sums and the prior
    (``prior_rhs``: the prior's information times the prior)."""
    return np.linalg.solve(information + prior_information, weighted + prior_rhs)


@njit(cache=True)
def solved_fit(information: np.ndarray, weighted: np.ndarray, counts: np.ndarray,
               prior_information: np.ndarray, prior_rhs: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """``theta``, the fit (:func:`solve_fit`) as last solved, solved again in place if the sums
    changed since (``counts[N_STALE]``)."""
    if counts[N_STALE] == 1:
        theta[:] = solve_fit(information, weighted, prior_information, prior_rhs)
        counts[N_STALE] = 0
    return theta


@njit(cache=True)
def clamped_fit(theta: np.ndarray, model_resistance_ohm: float) -> tuple[float, float, float]:
    """The fit ``theta`` held within ``LIMITS`` of the prior (the onboard resistance
    ``model_resistance_ohm``): (resistance [ohm], EMF scale [-], EMF bias [V])."""
    r0 = model_resistance_ohm
    (r_lo, r_hi), (k_lo, k_hi), bound = LIMITS
    return (py_min(py_max(theta[0], r_lo * r0), r_hi * r0), py_min(py_max(theta[1], k_lo), k_hi),
            py_min(py_max(theta[2], -bound), bound))


@njit(cache=True)
def fitted_supply(information: np.ndarray, weighted: np.ndarray, counts: np.ndarray,
                  prior_information: np.ndarray, prior_rhs: np.ndarray, theta: np.ndarray,
                  model_resistance_ohm: float) -> tuple[float, float, float]:
    """The values given out: the fit held within ``LIMITS`` (:func:`solved_fit`,
    :func:`clamped_fit`), or the prior's (the onboard resistance, 1, 0) until :func:`is_ready`."""
    if not is_ready(counts):
        return model_resistance_ohm, 1.0, 0.0
    return clamped_fit(solved_fit(information, weighted, counts, prior_information, prior_rhs, theta),
                       model_resistance_ohm)


class SupplyEstimate:
    """The recursive fit of (R, k, b) from the supply's telemetry, on the onboard ``model``."""

    def __init__(self, model) -> None:
        self.model = model
        r0 = float(model.resistance_ohm)
        self.prior = np.array([r0, 1.0, 0.0])
        sigma = np.array([PRIOR_SIGMA[0] * max(r0, 1.0), PRIOR_SIGMA[1], PRIOR_SIGMA[2]])
        self.prior_information = np.diag(1.0 / (sigma * sigma))
        self.prior_rhs = self.prior_information @ self.prior
        """The prior's information times the prior [per unit]."""
        self.information = np.zeros((3, 3))
        """The forgetting sum of regressor outer products over the data's variance [per unit^2]."""
        self.weighted = np.zeros(3)
        """The forgetting sum of regressor times observation [per unit]."""
        self.counts = np.zeros(4, dtype=np.int64)
        """The periods fitted, the step last taken and the flags (indices ``N_*``) [-]."""
        self.last_t_s = np.zeros(1)
        """The time of the last step taken: the start of the period reported next [s]."""
        self.last_state = np.zeros(6)
        """The measured state of the last step taken [km, km/s]."""
        self.solved = self.prior.copy()
        """The fit (R, k, b) as last solved (:func:`solved_fit`)."""

    @property
    def observations(self) -> int:
        """The periods fitted [-]."""
        return int(self.counts[N_OBSERVATIONS])

    @property
    def theta(self) -> np.ndarray:
        """The regularised least-squares fit (R [ohm], k [-], b [V])."""
        return solved_fit(self.information, self.weighted, self.counts, self.prior_information,
                          self.prior_rhs, self.solved)

    @property
    def ready(self) -> bool:
        return is_ready(self.counts)

    def fitted(self) -> tuple[float, float, float]:
        """(resistance [ohm], EMF scale [-], EMF bias [V]) as given out (:func:`fitted_supply`)."""
        return fitted_supply(self.information, self.weighted, self.counts, self.prior_information,
                             self.prior_rhs, self.solved, float(self.model.resistance_ohm))

    @property
    def resistance_ohm(self) -> float:
        """The fitted resistance (the onboard value until :attr:`ready`) [ohm]."""
        return self.fitted()[0]

    @property
    def emf_scale(self) -> float:
        """The fitted truth-over-model EMF scale k (1 until :attr:`ready`) [-]."""
        return self.fitted()[1]

    @property
    def emf_bias_v(self) -> float:
        """The fitted EMF bias b (0 until :attr:`ready`) [V]."""
        return self.fitted()[2]

    def emf_v(self, model_emf_v: float) -> float:
        """The truth's V_emf as fitted, k V_o + b, of the model's ``model_emf_v`` [V]."""
        return self.emf_scale * model_emf_v + self.emf_bias_v

    def take(self, step: int, t_s: float, state: np.ndarray, current_a: float, power_w: float) -> None:
        """The measured ``state`` of control step ``step`` at ``t_s`` and the telemetry that came
        with it (:func:`take_telemetry`)."""
        take_telemetry(self.information, self.weighted, self.counts, self.last_t_s, self.last_state,
                       int(step), float(t_s), np.asarray(state, dtype=float), float(current_a),
                       float(power_w), self.model.params, self.model.env)

    def observe(self, state: np.ndarray, t_s: float, current_a: float, power_w: float) -> None:
        """One period's telemetry (:func:`observe_telemetry`)."""
        observe_telemetry(self.information, self.weighted, self.counts, np.asarray(state, dtype=float),
                          float(t_s), float(current_a), float(power_w), self.model.params,
                          self.model.env)

    def update(self, regressor: np.ndarray, y_v: float) -> None:
        """One period's V_s = regressor . (R, k, b), weighted as one volt of noise."""
        add_observation(self.information, self.weighted, self.counts, np.asarray(regressor, dtype=float),
                        float(y_v))
