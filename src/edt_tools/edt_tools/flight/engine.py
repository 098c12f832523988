"""The one in-process flight loop: the truth's plant, the sensor and the flight software.

Every in-process transfer (``edt simulate``, the campaigns, the tests) is this loop over the same
ROS-free objects the nodes run:

- the truth: ``TetherPlant`` with the scenario's ``vehicle:`` and ``environment:``, and with
  ``navigation:`` the ``NavigationSensor`` between it and the flight software;
- the flight software, built only from the onboard description (``Scenario.onboard``) by
  ``edt_core.onboard.flight_software`` as the nodes build theirs: a
  :class:`~edt_core.guidance.guidance.Guidance` and a
  :class:`~edt_core.guidance.law.current_controller.CurrentController`.

The graph is the same loop cut at its topics: the plant node steps the plant, the guidance node
calls ``Guidance.update`` with every elements message, the controller node calls
``CurrentController.answer``.

Sampled current (a control period given): the state is advanced one control period at a time in
integer-nanosecond time, flying the controller's command as the plant node does
(``physics.lockstep.LockstepPlant``: as the truth's own supply delivers it, within the truth's
current and power limits); a segment changes at
the first step at or after its planned end. The steps before the guidance's next event are
handed to a stepper (``flight.stretch``): compiled where it covers the flight, the same bits as
this loop's own passes. Continuous current (no control period): each law is flown for its
planned duration with the law evaluated at every right-hand-side evaluation (the paper); the
plant's right-hand side applies the clip into both limits, and on a realistic plant the power
figures are sampled every ``CONTINUOUS_SAMPLE_S``.
"""

import time

import numpy as np
from edt_core.guidance.aware.options import AwareOptions
from edt_core.guidance.guidance import AwareGuidance, Guidance, GuidanceRequest
from edt_core.guidance.law.current_law import continuous_current_a
from edt_core.guidance.law.law import Law, LawForm
from edt_core.guidance.navigation.terminal import TerminalOptions
from edt_core.guidance.request import GuidanceRequestError, LawKind
from edt_core.guidance.target import Target, element_errors
from edt_core.onboard.flight_software import flight_software
from edt_core.physics.lockstep import LockstepPlant, observe
from edt_core.physics.navigation import NavigationSensor
from edt_core.physics.orbit_checks import MIN_PERIGEE_ALTITUDE_KM, perigee_altitude_km
from edt_core.physics.plant import TetherPlant
from edt_core.physics.sim_time import NS_PER_S, control_period_ns
from edt_core.physics.tether_circuit import BOUND_PLASMA, clip_current

from edt_tools.flight import truth_errors
from edt_tools.flight.libration_flight import libration_loop
from edt_tools.flight.realistic_result import PowerStats, RealisticResult
from edt_tools.flight.result import FlightResult, LawRecord
from edt_tools.flight.stretch import StepsFactory, compiled_or_python
from edt_tools.inputs.scenario import Scenario

__all__ = ["FlightResult", "LawRecord", "fly"]

CONTINUOUS_SAMPLE_S: float = 60.0
"""Sampling interval of the EMF and power figures in continuous-current flights [s]."""
MAX_FLIGHT_S: float = 3.0e7
"""A transfer still running after this much simulated time is stopped (about 350 days) [s]."""
COSTATE_STEP_S: float = 10.0
"""Step of a costate-law flight asked for continuous current: the law is evaluated and held this
long (the plant has no continuous form of it) [s]."""


def scenario_request(scenario: Scenario, segments: int, aware_options: AwareOptions | None = None,
                     terminal: TerminalOptions | None = None) -> GuidanceRequest:
    """The request the scenario makes of the flight software."""
    return GuidanceRequest(scenario.target, segments, scenario.options, scenario.free,
                           navigation=scenario.navigation is not None, aware_options=aware_options,
                           terminal=terminal)


def fly(scenario: Scenario, segments: int | None = None, control_period_s: float | None = None,
        aware_options: AwareOptions | None = None, max_flight_s: float = MAX_FLIGHT_S,
        terminal: TerminalOptions | None = None, steps: StepsFactory = compiled_or_python) -> FlightResult:
    """Fly the scenario's transfer; ``control_period_s`` None means continuous current.

    A realistic scenario (``Scenario.is_realistic``) gives a :class:`RealisticResult`; a flight
    still going after ``max_flight_s`` or whose perigee falls below 100 km altitude is stopped
    (``stopped`` says so). With ``navigation:`` (sampled current only) the flight software sees
    only the sensor's measured state. ``steps`` makes the stepper that flies the control steps
    between the guidance's events (``flight.stretch``: compiled where it covers the flight)."""
    n_seg = scenario.segments if segments is None else segments
    if n_seg < 1:
        raise ValueError(f"segments: must be >= 1, got {n_seg}")
    if scenario.options.law == LawKind.COSTATE and control_period_s is None:
        control_period_s = COSTATE_STEP_S
    dt_ns = None if control_period_s is None else control_period_ns(control_period_s)
    dt_s = None if dt_ns is None else dt_ns / NS_PER_S
    sensor = None if scenario.navigation is None else NavigationSensor(scenario.navigation)
    if sensor is not None and dt_s is None:
        raise ValueError("navigation: needs the sampled controller (give a control period)")
    realistic = scenario.is_realistic
    veh = scenario.vehicle
    plant = TetherPlant(scenario.initial, veh, environment=scenario.environment, libration=scenario.libration)
    request = scenario_request(scenario, n_seg, aware_options, terminal)
    guidance, controller = flight_software(scenario.onboard, request, dt_s, float(scenario.initial[0]),
                                           with_emf=realistic)
    libration = libration_loop(scenario, controller.model.params, controller.model.env)
    if libration is not None and libration.shaper is not None and dt_s is None:
        raise ValueError("libration: the envelope needs the sampled controller (give a control period)")
    if realistic:
        result: FlightResult = RealisticResult(
            scenario=scenario, segments=n_seg, control_period_s=control_period_s,
            guidance=scenario.options.mode, resistance_ohm=veh.resistance_ohm,
            power_limit_w=veh.power_limit_w,
            power=PowerStats(limit_w=veh.power_limit_w, plasma=scenario.environment.ionosphere != "none"))
    else:
        result = FlightResult(scenario=scenario, segments=n_seg, control_period_s=control_period_s)
    lockstep = None if dt_ns is None else LockstepPlant(plant, dt_ns)
    stepper = steps(plant, lockstep, sensor, controller, libration, result)
    wall0 = time.perf_counter()
    t_ns = 0
    while True:
        t_ns = stepper.fly(t_ns, guidance, max_flight_s)  # the steps before the guidance's next event
        seen = observe(plant, sensor)  # the truth, or with a sensor its measurement
        state, elements, fix = seen.state, seen.elements, seen.fix
        truth_elements = elements if sensor is None else plant.elements
        if lockstep is not None:  # the supply's report of the period that ended here
            controller.telemetry(lockstep.step, t_ns, state, lockstep.flown_current_a,
                                 lockstep.flown_power_w)
            guidance.use_supply(*controller.fitted_supply())
        try:
            if t_ns < guidance.next_event_ns:  # between its events it only keeps its fix
                law = None
                if fix is not None:
                    guidance.remember(fix)
            else:
                law = guidance.update(t_ns, state, elements, fix)
        except GuidanceRequestError as err:
            if t_ns == 0:  # the first plan: the request itself cannot be flown
                raise
            result.missed = f"re-plan failed at {t_ns / NS_PER_S / 3600.0:.2f} h: {err}"
            break
        if guidance.finished:
            result.missed = guidance.miss()
            break
        stopped = _stop_reason(t_ns, plant.t_s, truth_elements, max_flight_s)
        if stopped:
            result.stopped = stopped
            result.missed = f"stopped: {stopped}"
            break
        if law is not None:
            _record(result, law, guidance)
            problem = controller.take(law)
            if problem is not None:
                raise RuntimeError(f"the guidance planned a law the controller refuses: {problem}")
        if dt_s is None:
            t_ns = _fly_continuous(plant, controller.law, result, realistic, max_flight_s)
            continue
        command = controller.command(controller.law, t_ns, state, elements, dt_s)
        current = (command.current_a if libration is None else
                   libration.command_a(command.current_a, t_ns / NS_PER_S, state, plant, dt_s))
        lockstep.command(lockstep.step, current)  # the plant node's step: the truth's supply
        flown = lockstep.flown_current_a
        if realistic:  # the supply's figures on the truth, at the period's start
            result.power.add(lockstep.flown_power_w, lockstep.flown_emf_v, lockstep.flown_bound,
                             abs(current) - abs(flown))
            result.power.add_currents(current, flown)
        result.max_abs_current_a = max(result.max_abs_current_a, abs(flown))
        t_ns = lockstep.t_ns
        result.steps += 1
    result.wall_s = time.perf_counter() - wall0
    result.flight_time_s = plant.t_s if dt_s is None else t_ns / NS_PER_S
    result.final = plant.elements
    result.error_kind, result.errors = truth_errors.final_errors(scenario, result.final, plant.state,
                                                                 plant.t_s)
    if realistic:
        _realistic_figures(result, plant, guidance, sensor, t_ns, state, elements)
        if controller.supply is not None:
            fit = controller.supply
            result.supply_estimate = {"resistance_ohm": fit.resistance_ohm, "emf_scale": fit.emf_scale,
                                      "emf_bias_V": fit.emf_bias_v, "observations": fit.observations}
    if libration is not None:
        result.libration = libration.figures()
    result.rhs_evaluations = plant.rhs_evaluations
    result.ohmic_energy_a2s = plant.ohmic_energy_a2s
    return result


def _stop_reason(t_ns: int, t_s: float, truth_elements: np.ndarray, max_flight_s: float) -> str:
    if t_ns / NS_PER_S > max_flight_s or t_s > max_flight_s:
        return f"flight time above {max_flight_s:g} s"
    if _reentered(truth_elements):
        return f"perigee below {MIN_PERIGEE_ALTITUDE_KM:g} km altitude (re-entry)"
    return ""


def _reentered(elements: np.ndarray) -> bool:
    """The truth's osculating perigee is below ``MIN_PERIGEE_ALTITUDE_KM`` (the flight stops)."""
    return perigee_altitude_km(elements[0], elements[1]) < MIN_PERIGEE_ALTITUDE_KM


def _record(result: FlightResult, law: Law, guidance: Guidance) -> None:
    result.laws.append(LawRecord(law.t_start_s, law.duration_s, law.tof_s, list(map(float, law.x_a)),
                                 law.gain, law.kind, law.planned_max_abs_current_a, law.law_kind))
    if isinstance(result, RealisticResult) and isinstance(guidance, AwareGuidance):
        result.power_overdrive.append(law.power_overdrive)


def _fly_continuous(plant: TetherPlant, law: Law, result: FlightResult, realistic: bool,
                    max_flight_s: float) -> int:
    """Fly ``law`` to its end with the current evaluated continuously; the sim time reached [ns].

    On the ideal plant the segment is one integration; on a realistic one it is split into
    ``CONTINUOUS_SAMPLE_S`` intervals (the integrator's step carried over) at whose starts the
    EMF and power figures are sampled, and the flight stops early on re-entry or time out."""
    x_a = np.asarray(law.x_a, dtype=float)
    if not realistic and law.form != LawForm.MEAN_PERIGEE:
        stats = plant.fly_law(law.duration_s, x_a, law.gain)
        result.max_abs_current_a = max(result.max_abs_current_a, stats.max_abs_current_a)
        return law.end_ns
    end_s = law.end_ns / NS_PER_S
    veh = plant.vehicle  # the truth's circuit: the plant's right-hand side clips with it
    fresh = True
    while plant.t_s < end_s - 1e-9:
        if plant.t_s > max_flight_s or _reentered(plant.elements):
            break
        chunk = min(CONTINUOUS_SAMPLE_S, end_s - plant.t_s)
        if isinstance(result, RealisticResult):
            emf = plant.emf_v()
            law_now = continuous_current_a(law, plant.state, plant.t_s, plant.params[0])
            current, bound = clip_current(law_now, emf, veh.resistance_ohm, law.current_limit_a,
                                          veh.power_limit_w)
            capped, _, plasma_bound = plant.supply(current)  # the ionosphere's cap (none without it)
            if plasma_bound == BOUND_PLASMA:
                current, bound = capped, plasma_bound
            result.power.add(plant.supply_power_w(current, emf), emf, bound)
        if law.form == LawForm.MEAN_PERIGEE:
            stats = plant.fly_law_mean_perigee(chunk, x_a, law.argp_ref_rad, law.argp_rate_rad_s,
                                               law.t_start_s, fresh)
        else:  # after the first chunk the same law continued: the integrator's step kept
            stats = plant.fly_law(chunk, x_a, law.gain, fresh)
        fresh = False
        result.max_abs_current_a = max(result.max_abs_current_a, stats.max_abs_current_a)
    return law.end_ns if plant.t_s >= end_s - 1e-9 else int(round(plant.t_s * NS_PER_S))


def _realistic_figures(result: RealisticResult, plant: TetherPlant, guidance: Guidance,
                       sensor: NavigationSensor | None, t_ns: int, state: np.ndarray,
                       elements: np.ndarray) -> None:
    """The mean and osculating errors on the truth, and what the flight software believed."""
    scenario = result.scenario
    truth = truth_errors.truth_model(scenario)
    result.target_final = truth_errors.target_at_end(scenario, plant.t_s, truth)
    result.mean_final = truth_errors.mean_final(scenario, plant.state, plant.t_s, truth)
    result.mean_errors = element_errors(result.mean_final, Target(result.target_final))
    result.osculating_errors = element_errors(result.final, Target(result.target_final))
    authority = getattr(getattr(guidance, "schedule", None), "authority", None)
    if authority is not None:
        result.authority_gains = list(authority.gains)
    if sensor is None:
        return
    belief = guidance.believed(t_ns, state, elements)
    result.estimated_errors = belief.errors
    result.navigation = {"fixes": sensor.fixes, "dropouts": sensor.dropouts} | belief.figures

