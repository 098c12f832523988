"""The final errors of a transfer, measured on the truth: one rule for ``simulate`` and ``transfer``.

On a plant with J2 the osculating elements oscillate and the target drifts, so the errors are the
truth's mean elements (``mean_elements``, current off) minus the target where its own J2 secular
rates have moved it at the end (``error_kind`` ``mean``). Otherwise they are the final osculating
elements minus the fixed target (``osculating``). The truth is the scenario's ``vehicle:`` and
``environment:``, never the flight software's ``onboard:`` model.
"""

import numpy as np
from edt_core.guidance.onboard_model import MovingTarget, PlantModel
from edt_core.guidance.target import Target, element_errors
from edt_core.physics.mean_elements import mean_elements

from edt_tools.inputs.scenario import Scenario

MEAN, OSCULATING = "mean", "osculating"


def truth_model(scenario: Scenario) -> PlantModel:
    """The truth's parameter and environment vectors (those of the scenario's plant)."""
    veh = scenario.vehicle
    return PlantModel.build(scenario.environment, veh.mass_kg, veh.tether_length_km, veh.current_limit_a,
                            veh.resistance_ohm, veh.power_limit_w)


def j2_truth(scenario: Scenario) -> bool:
    """Whether the truth's gravity has J2 (then the errors are mean ones, the target moves)."""
    return scenario.environment.gravity == "j2"


def target_at_end(scenario: Scenario, t_s: float, model: PlantModel | None = None) -> np.ndarray:
    """The target [a, e, i, Omega, omega] at ``t_s`` (moved with its J2 drift on a J2 truth)."""
    target = MovingTarget(np.asarray(scenario.target.elements, dtype=float), drift=j2_truth(scenario))
    return target.at(t_s, model or truth_model(scenario))


def mean_final(scenario: Scenario, state: np.ndarray, t_s: float,
               model: PlantModel | None = None) -> np.ndarray:
    """The truth's mean elements at the end, from its inertial state [km, km/s]."""
    model = model or truth_model(scenario)
    return mean_elements(np.asarray(state, dtype=float), t_s, model.params, model.env)


def final_errors(scenario: Scenario, elements: np.ndarray, state: np.ndarray,
                 t_s: float) -> tuple[str, np.ndarray]:
    """(``error_kind``, final - target [a, e, i, Omega, omega], angles in (-pi, pi]) of the truth's
    final osculating ``elements`` and inertial ``state`` at ``t_s``."""
    return errors_on(truth_model(scenario), j2_truth(scenario),
                     np.asarray(scenario.target.elements, dtype=float), 0.0, elements, state, t_s)


def errors_on(model: PlantModel, j2: bool, target: np.ndarray, epoch_s: float, elements: np.ndarray,
              state: np.ndarray, t_s: float) -> tuple[str, np.ndarray]:
    """The rule of :func:`final_errors` on a truth given by its ``model`` (``j2``: its gravity has
    J2) and the ``target`` [a, e, i, Omega, omega] given at ``epoch_s`` (what ``edt report`` knows
    of a bag and its run's parameters)."""
    if j2:
        mean = mean_elements(np.asarray(state, dtype=float), t_s, model.params, model.env)
        goal = MovingTarget(np.asarray(target, dtype=float), drift=True, epoch_s=epoch_s).at(t_s, model)
        return MEAN, element_errors(mean, Target(goal))
    fixed = Target(np.asarray(target, dtype=float))
    return OSCULATING, element_errors(np.asarray(elements, dtype=float), fixed)
