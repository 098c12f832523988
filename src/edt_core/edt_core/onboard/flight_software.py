"""The flight software of a transfer, assembled one way for the in-process engine and both nodes.

From the onboard description only (:class:`Onboard`: what the flight software is told of the
vehicle and the Earth, never the truth): the model (``onboard_model.PlantModel``), the guidance the
request gets (``guidance.select_guidance``) and the current controller
(``law.current_controller.CurrentController``), both on the same model. Units: km, s, kg, A, ohm, W.
"""

from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple

from edt_core.guidance.guidance import Guidance, GuidanceRequest, select_guidance
from edt_core.guidance.law.current_controller import CurrentController
from edt_core.guidance.onboard_model import PlantModel
from edt_core.physics.environment import Environment
from edt_core.physics.plant import Vehicle


@dataclass(frozen=True)
class Onboard:
    """What the flight software (guidance and controller) believes of the vehicle and the Earth."""

    vehicle: Vehicle
    environment: Environment

    @cached_property
    def model(self) -> PlantModel:
        """The flight software's model of the vehicle in its environment (built once)."""
        ob = self.vehicle
        return PlantModel.build(self.environment, ob.mass_kg, ob.tether_length_km, ob.current_limit_a,
                                ob.resistance_ohm, ob.power_limit_w, vehicle=ob)


class FlightSoftware(NamedTuple):
    """The guidance (None without a request) and the controller, on one onboard model."""

    guidance: Guidance | None
    controller: CurrentController


def flight_software(onboard: Onboard, request: GuidanceRequest | None = None,
                    control_period_s: float | None = None, initial_a_km: float = 0.0,
                    with_emf: bool = True) -> FlightSoftware:
    """The flight software of ``request`` on ``onboard`` (``control_period_s`` None: continuous
    current; ``initial_a_km`` sizes the estimator's memory; ``with_emf``: the controller accounts
    for the EMF, as on a realistic plant)."""
    model = onboard.model
    guidance = None if request is None else select_guidance(request, model, onboard.environment,
                                                             control_period_s, initial_a_km)
    return FlightSoftware(guidance, CurrentController(model, onboard.vehicle.current_limit_a,
                                                      with_emf=with_emf))
