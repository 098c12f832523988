"""The current controller: the law in hand plus the measured state and the limits in, a command out.

The one algorithm the controller node and every in-process flight run each control step (the
node converts messages to these arguments and the :class:`Command` back):

- an Eq. 11 law: its value at the predicted middle of the control period held over the period
  (``current_law.sampled_current_a``, times the law's overdrive K and clipped to its limit), or the
  environment-aware scheme's mean-perigee form (``mean_perigee_law.sampled_mean_perigee_law_a``);
- a costate law: clip(K lambda . b) within the band of both limits at the step's state on the
  onboard field (``costate_law.costate_current_a``);
- then the command is clipped into the interval feasible under both |I| <= I_limit and the supply's
  peak power P = I (I R - V_emf) <= P_max (``tether_circuit.clip_current``), with V_emf of the
  onboard field model at the measured state: the controller never sees the truth. Under a power
  limit R and a bias of V_emf are fitted to the supply's telemetry (``supply_estimate``; fed by
  :meth:`CurrentController.telemetry`) and used in that clip.

A step the law in hand does not cover waits for the next law (:meth:`CurrentController.answer`
gives None); once the law is declared lost (:meth:`lose_law`, the node's watchdog after
``law_timeout_s`` of wall time) a waiting step is answered with 0 A (:meth:`coast`). A law is
taken only if ``law_check`` passes it. Units: s, ns, A, V, W, km, km/s, rad.
"""

import dataclasses
import math
from typing import NamedTuple

import numpy as np
from numba import njit

from edt_core.guidance.law.costate_law import band_bound, costate_current_a
from edt_core.guidance.law.current_law import Elements, sampled_current_a
from edt_core.guidance.law.law import Law, LawForm
from edt_core.guidance.law.law_check import law_problem
from edt_core.guidance.law.mean_perigee_law import sampled_mean_perigee_law_a
from edt_core.guidance.law.supply_estimate import SupplyEstimate
from edt_core.guidance.onboard_model import PlantModel
from edt_core.physics.constants import MU_EARTH_KM3_S2
from edt_core.physics.elements import elements_to_cartesian
from edt_core.physics.environment import emf_and_field
from edt_core.physics.sim_time import NS_PER_S
from edt_core.physics.tether_circuit import BOUND_CURRENT, BOUND_NONE, clip_current, supply_power_w


class Command(NamedTuple):
    """One control period's command and the circuit figures it was clipped with (a named tuple:
    immutable, and built every control step at a tuple's cost)."""

    current_a: float
    """Current to hold over the control period [A]."""
    unclipped_current_a: float
    """The law's value before the limits [A]."""
    emf_v: float
    """V_emf of the onboard field model at the measured state [V] (0 if not evaluated)."""
    power_w: float
    """Supply power at that V_emf, P = I (I R - V_emf) [W]."""
    bound: int
    """Which limit set the current (``tether_circuit.BOUND_*``)."""
    law_active: bool = True
    """False for the 0 A of a coast after the law was lost."""

    @property
    def saturated(self) -> bool:
        return self.bound != BOUND_NONE


COAST = Command(0.0, 0.0, 0.0, 0.0, BOUND_NONE, law_active=False)
"""The command of a step flown without a law (law lost)."""


class CurrentController:
    """Evaluates the law in hand against the limits of the onboard ``model``.

    ``vehicle_limit_a``: a law whose limit exceeds it is refused. ``with_emf`` False skips V_emf
    where no power limit needs it (the paper's ideal plant: the figures are then 0)."""

    def __init__(self, model: PlantModel, vehicle_limit_a: float, with_emf: bool = True) -> None:
        self.model = model
        self.power_limit_w = model.power_limit_w
        self.supply = SupplyEstimate(model) if math.isfinite(model.power_limit_w) else None
        """The fit of the supply's resistance and EMF bias to its telemetry (with a power limit)."""
        self.vehicle_limit_a = vehicle_limit_a
        self.with_emf = with_emf or math.isfinite(model.power_limit_w)
        self.law: Law | None = None
        self.law_lost = False
        self.refused_laws = 0

    def warm_up(self, elements: Elements = (7000.0, 0.01, 0.5, 0.0, 0.0, 0.0)) -> None:
        """Evaluate every law form once at ``elements`` (as the caller will pass them: the node's
        tuple), so that numba loads their functions now (about 26 ms from its cache, seconds to
        compile without one), not on the first control step of a flight. No state changes."""
        r_km, v_km_s = elements_to_cartesian(np.asarray(elements, dtype=float), MU_EARTH_KM3_S2)
        state = np.concatenate([r_km, v_km_s])
        eq11 = Law(0, 1, 0, 1.0, 1.0, np.zeros(5), self.vehicle_limit_a)
        forms = ({}, {"gain": math.inf}, {"form": LawForm.MEAN_PERIGEE}, {"form": LawForm.COSTATE})
        for form in forms:
            self.command(dataclasses.replace(eq11, **form), 0, state, elements, 1.0)

    def fitted_supply(self) -> tuple[float, float, float]:
        """(resistance [ohm], V_emf scale [-], V_emf bias [V]) the controller clips with: the
        supply's fit (``SupplyEstimate.fitted``), or the model's (R, 1, 0) without a power limit."""
        return (self.model.resistance_ohm, 1.0, 0.0) if self.supply is None else self.supply.fitted()

    @property
    def resistance_ohm(self) -> float:
        """The resistance the controller clips with: the supply's fitted one, or the model's [ohm]."""
        return self.model.resistance_ohm if self.supply is None else self.supply.resistance_ohm

    @property
    def emf_scale(self) -> float:
        """The fitted truth-over-model scale of V_emf (1 without a power limit) [-]."""
        return 1.0 if self.supply is None else self.supply.emf_scale

    @property
    def emf_bias_v(self) -> float:
        """The fitted bias added to the scaled model V_emf (0 without a power limit) [V]."""
        return 0.0 if self.supply is None else self.supply.emf_bias_v

    def telemetry(self, step: int, t_ns: int, state: np.ndarray, current_a: float,
                  power_w: float) -> None:
        """The supply's report that came with step ``step`` (at ``t_ns``, measured ``state``): the
        current delivered and the power drawn over the period that ended there."""
        if self.supply is not None:
            self.supply.take(step, t_ns / NS_PER_S, state, current_a, power_w)

    def refusal(self, law: Law) -> str | None:
        """Why ``law`` must not be flown ('field: reason'), or None."""
        if law.form not in tuple(LawForm):
            return f"form: must be one of {', '.join(LawForm)}, got {str(law.form)!r}"
        if law.form == LawForm.COSTATE:
            costates = np.asarray(law.costates, dtype=float)
            if costates.shape != (5,):
                return f"costates: must have 5 rows, got {costates.size}"
            if not np.all(np.isfinite(costates)):
                return f"costates: must be finite, got {costates.tolist()}"
        return law_problem(law.x_a, law.current_limit_a, law.duration_s, law.gain,
                           self.vehicle_limit_a)

    def take(self, law: Law | None) -> str | None:
        """Fly ``law`` from now (None: no transfer, no answers); the refusal's reason, or None."""
        if law is not None:
            problem = self.refusal(law)
            if problem is not None:
                self.refused_laws += 1
                return problem
        self.law = law
        self.law_lost = False
        return None

    def lose_law(self) -> None:
        """No next law came in time (guidance lost): waiting steps are answered with 0 A."""
        self.law_lost = True

    def answer(self, t_ns: int, state: np.ndarray, elements: Elements, control_period_s: float,
               coast: bool = False) -> Command | None:
        """The command of the step at ``t_ns``, or None while it waits for a law (no transfer, or
        past the segment's end; with ``coast`` and the law lost: :data:`COAST`)."""
        law = self.law
        if law is None:
            return None
        if law.covers(t_ns):
            return self.command(law, t_ns, state, elements, control_period_s)
        return COAST if self.law_lost and coast else None

    def command(self, law: Law, t_ns: int, state: np.ndarray, elements: Elements,
                control_period_s: float) -> Command:
        """The command of ``law`` for the control period starting at ``t_ns`` at the measured
        inertial ``state`` [km, km/s] and osculating ``elements``."""
        t_s = t_ns / NS_PER_S
        limit = law.current_limit_a
        r_ohm, scale, bias = self.fitted_supply()
        p_max = self.power_limit_w
        model = self.model
        if law.form == LawForm.COSTATE:
            unclipped, _s, emf = costate_current_a(law.costates, law.gain, state, t_s, model.params,
                                                   model.env, r_ohm, limit, p_max, law.costate_nodal,
                                                   scale, bias, law.perigee_rad(t_s))
            current, _ = clip_current(unclipped, emf, r_ohm, limit, p_max)
            bound = band_bound(current, emf, r_ohm, limit, p_max)
            return Command(float(current), float(unclipped), float(emf),
                           float(supply_power_w(current, emf, r_ohm)), int(bound))
        if law.form == LawForm.MEAN_PERIGEE:
            command, unclipped = sampled_mean_perigee_law_a(
                law.x_a, elements, t_s, control_period_s, limit, law.argp_ref_rad,
                law.argp_rate_rad_s, law.t_start_s)
        else:
            command, unclipped = sampled_current_a(law.x_a, elements, control_period_s, limit,
                                                   law.gain)
        return Command(*circuit_command(command, unclipped, state, t_s, model.params, model.env,
                                        self.with_emf, r_ohm, limit, p_max, scale, bias))


@njit(cache=True)
def circuit_command(command_a: float, unclipped_a: float, state: np.ndarray, t_s: float,
                    params: np.ndarray, env: np.ndarray, with_emf: bool, resistance_ohm: float,
                    current_limit_a: float, power_limit_w: float, emf_scale: float,
                    emf_bias_v: float) -> tuple:
    """An Eq. 11 law's command (already within its own limit) clipped into both limits at the
    V_emf of the onboard field at ``state`` times ``emf_scale`` plus ``emf_bias_v`` (0 without
    ``with_emf``): the fields of :class:`Command` but ``law_active``, in one compiled call (every
    control step)."""
    emf = emf_scale * emf_and_field(state, t_s, params, env)[0] + emf_bias_v if with_emf else 0.0
    current, bound = clip_current(command_a, emf, resistance_ohm, current_limit_a, power_limit_w)
    if bound == BOUND_NONE and current != unclipped_a:
        bound = BOUND_CURRENT  # the law's own clip to its limit
    return current, unclipped_a, emf, supply_power_w(current, emf, resistance_ohm), bound
