"""In-process transfers on the realistic plant (J2, tilted or IGRF field, circuit, power limit).

Used by ``flight.fly`` whenever a scenario leaves the paper's ideal model (an ``environment:``
other than point gravity and the aligned dipole, a power limit, or free elements). Two guidances:

- ``precise`` (the environment-aware scheme of ``j2_targeting``): mean elements, the J2-drifting
  target, the field-aware matrix and the power-aware TOF;
- ``paper``: the paper's scheme as it is (osculating elements, the analytic matrix, a fixed target),
  told only the field's polarity (its X is negated when the field points the other way from the
  paper's dipole, as the Earth's real field does): what a user of the paper gets on this plant.

The controller's job is done here as in the node: each control period the commanded current is
clipped into the interval feasible under both the current and the peak power limit
(``tether_circuit.clip_current``) with V_emf at the period's start state; with continuous current
the plant's right-hand side applies the same clip at every evaluation, and the power figures are
sampled every ``CONTINUOUS_SAMPLE_S``. Results carry the final errors in mean elements
(``mean_elements``) against the target where it is at the end, the osculating errors beside them,
and the EMF and power figures.
"""

import math
import time
from dataclasses import dataclass, field

import numpy as np
from edt_guidance.core.costate_guidance import CostatePlan, CostateSchedule
from edt_guidance.core.costate_law import band_bound, costate_current_a
from edt_guidance.core.current_law import sampled_current_a
from edt_guidance.core.estimation import estimate_state
from edt_guidance.core.j2_targeting import (
    AwareOptions,
    AwareSchedule,
    MovingTarget,
    PlantModel,
    sampled_mean_perigee_current_a,
)
from edt_guidance.core.segments import SegmentSchedule, Target, element_errors
from edt_guidance.core.terminal import TerminalOptions, TerminalSchedule
from edt_sim.core import dop853
from edt_sim.core.constants import R_EARTH_KM
from edt_sim.core.elements import cartesian_to_elements, orbit_angles
from edt_sim.core.environment import emf_and_field, field_polarity
from edt_sim.core.mean_elements import mean_elements
from edt_sim.core.navigation import NavigationSensor
from edt_sim.core.plant import TetherPlant
from edt_sim.core.sim_time import NS_PER_S, control_period_ns
from edt_sim.core.tether_circuit import BOUND_NAMES, BOUND_POWER, clip_current, supply_power_w

from edt_tools import limits, truth_errors
from edt_tools.flight_result import FlightResult, LawRecord
from edt_tools.scenario import Scenario

CONTINUOUS_SAMPLE_S: float = 60.0
"""Sampling interval of the EMF and power figures in continuous-current flights [s]."""
MAX_FLIGHT_S: float = 3.0e7
"""A transfer still running after this much simulated time is stopped (about 350 days) [s]."""
MIN_PERIGEE_ALTITUDE_KM: float = 100.0
COSTATE_STEP_S: float = 10.0
"""Step of a costate-law flight asked for continuous current: the law is evaluated and held this
long (the plant has no continuous form of it) [s]."""
"""A flight whose osculating perigee falls below this altitude is stopped (re-entry) [km]."""


def _reentered(plant: TetherPlant) -> bool:
    el = plant.elements
    return el[0] * (1.0 - el[1]) - R_EARTH_KM < MIN_PERIGEE_ALTITUDE_KM


def is_realistic(scenario: Scenario) -> bool:
    """True if the scenario needs the realistic plant (else the paper's path, unchanged)."""
    return (not scenario.environment.is_ideal or scenario.vehicle.power_limit_w < math.inf
            or bool(scenario.free) or scenario.onboard_override is not None
            or scenario.navigation is not None)


@dataclass
class PowerStats:
    """EMF and supply power over the recorded steps (P > 0 delivered, < 0 harvested)."""

    samples: int = 0
    max_power_w: float = -math.inf
    min_power_w: float = math.inf
    sum_power_w: float = 0.0
    max_abs_emf_v: float = 0.0
    sum_abs_emf_v: float = 0.0
    power_bound_steps: int = 0
    current_bound_steps: int = 0

    def add(self, power_w: float, emf_v: float, bound: int) -> None:
        self.samples += 1
        self.max_power_w = max(self.max_power_w, power_w)
        self.min_power_w = min(self.min_power_w, power_w)
        self.sum_power_w += power_w
        self.max_abs_emf_v = max(self.max_abs_emf_v, abs(emf_v))
        self.sum_abs_emf_v += abs(emf_v)
        if bound == BOUND_POWER:
            self.power_bound_steps += 1
        elif BOUND_NAMES[bound] == "current":
            self.current_bound_steps += 1

    def json(self) -> dict[str, float | int]:
        n = max(self.samples, 1)
        return {"samples": self.samples, "max_power_W": self.max_power_w,
                "min_power_W": self.min_power_w, "mean_power_W": self.sum_power_w / n,
                "max_abs_emf_V": self.max_abs_emf_v, "mean_abs_emf_V": self.sum_abs_emf_v / n,
                "power_bound_steps": self.power_bound_steps,
                "current_bound_steps": self.current_bound_steps}


@dataclass
class RealisticResult(FlightResult):
    """A :class:`FlightResult` with the realistic figures."""

    guidance: str = "precise"
    mean_final: np.ndarray = field(default_factory=lambda: np.zeros(6))
    target_final: np.ndarray = field(default_factory=lambda: np.zeros(5))
    mean_errors: np.ndarray = field(default_factory=lambda: np.zeros(5))
    """Mean final minus the target at the end, [a, e, i, Omega, omega] (free ones: not targeted)."""
    osculating_errors: np.ndarray = field(default_factory=lambda: np.zeros(5))
    power: PowerStats = field(default_factory=PowerStats)
    resistance_ohm: float = 0.0
    power_limit_w: float = math.inf
    stopped: str = ""
    """Why the flight stopped early ('' if the guidance finished)."""
    power_overdrive: list[float] = field(default_factory=list)
    """K of each precise law (``power_overdrive``; 1: within both limits everywhere)."""
    estimated_errors: np.ndarray | None = None
    """With ``navigation:``: what the flight software believed at the end, its estimated mean
    elements minus the target (on its model), [a, e, i, Omega, omega]."""
    navigation: dict = field(default_factory=dict)
    """With ``navigation:``: fixes and dropouts, the terminal phase's trims and convergence."""

    def extra_json(self) -> dict:
        names = ("a_km", "e", "i_deg", "raan_deg", "argp_deg")

        def errs(v: np.ndarray) -> dict[str, float]:
            return {n: (math.degrees(x) if n.endswith("_deg") else float(x))
                    for n, x in zip(names, v, strict=True)}

        env = self.scenario.environment
        return {
            "environment": environment_json(env),
            "onboard": None if self.scenario.onboard_override is None
            else onboard_json(self.scenario.onboard),
            "guidance_realistic": self.guidance,
            "free": list(self.scenario.free),
            "tether_resistance_ohm": self.resistance_ohm,
            "power_limit_W": None if math.isinf(self.power_limit_w) else self.power_limit_w,
            "mean_error": errs(self.mean_errors),
            "osculating_error": errs(self.osculating_errors),
            "target_at_end": errs(np.concatenate([self.target_final[:1], self.target_final[1:2],
                                                  self.target_final[2:5]])),
            "power": self.power.json(),
            "power_overdrive": self.power_overdrive,
            "stopped": self.stopped,
        } | ({} if self.estimated_errors is None else
             {"estimated_error": errs(self.estimated_errors),
              "navigation": self.navigation | {"estimated_error_history": [
                  errs(e) for e in self.navigation.get("estimated_error_history", [])]}})


def environment_json(env) -> dict:
    """An :class:`Environment` as the JSON result gives it."""
    return {"gravity": env.gravity, "field": env.field, "plasma": env.plasma,
            "igrf_degree": env.igrf_degree, "epoch_utc": env.epoch_utc,
            "tilt_deg": env.tilt_deg, "longitude_deg": env.longitude_deg}


def onboard_json(onboard) -> dict:
    """The flight software's model (``onboard:``) as the JSON result gives it."""
    ob = onboard.vehicle
    return {"environment": environment_json(onboard.environment), "mass_kg": ob.mass_kg,
            "tether_length_km": ob.tether_length_km, "current_limit_A": ob.current_limit_a,
            "tether_resistance_ohm": ob.resistance_ohm,
            "power_limit_W": None if math.isinf(ob.power_limit_w) else ob.power_limit_w}


def _law_now_a(plant: TetherPlant, x_a: np.ndarray, overdrive: float, aware_plan=None) -> float:
    y = plant.state
    cos_nu, sin_nu, cos_u, sin_u = orbit_angles(*y, plant.params[0])
    if aware_plan is not None:
        argp_m = aware_plan.argp_ref_rad + aware_plan.argp_rate_rad_s * (plant.t_s - aware_plan.t_ref_s)
        cw, sw = math.cos(argp_m), math.sin(argp_m)
        cos_nu, sin_nu = cos_u * cw + sin_u * sw, sin_u * cw - cos_u * sw
    law = dop853.law_current_a(np.asarray(x_a, dtype=float), cos_nu, sin_nu, cos_u, sin_u)
    return law if overdrive == 1.0 else overdrive * law


def _sensor(scenario: Scenario, terminal: TerminalOptions) -> NavigationSensor | None:
    """The scenario's navigation sensor, keeping the fixes of the longest estimation window."""
    if scenario.navigation is None:
        return None
    period_s = limits.orbit_period_s(max(scenario.initial[0], scenario.target.elements[0]))
    revolutions = max(terminal.coast_revolutions, 1)
    return NavigationSensor(scenario.navigation, history_s=1.2 * period_s * revolutions)


def fly_realistic(scenario: Scenario, segments: int, control_period_s: float | None,
                  aware_options: AwareOptions | None = None,
                  max_flight_s: float = MAX_FLIGHT_S,
                  terminal: TerminalOptions | None = None) -> RealisticResult:
    """Fly the scenario on the realistic plant with the scenario's guidance mode; a flight still
    going after ``max_flight_s`` is stopped (``stopped`` says so).

    With ``navigation:`` (sampled current only) the flight software sees only the sensor's
    measured state: the controller its propagated fix, the precise guidance the state carrying the
    mean elements estimated over the last revolution (``estimation``), ended by the closed-loop
    terminal phase (``terminal``, default :class:`TerminalOptions`)."""
    veh = scenario.vehicle  # the truth the plant flies
    onboard = scenario.onboard  # what the guidance and the controller believe
    ob = onboard.vehicle
    plant = TetherPlant(scenario.initial, veh, environment=scenario.environment)
    mode = getattr(scenario.options, "mode", "paper")
    result = RealisticResult(scenario=scenario, segments=segments, control_period_s=control_period_s,
                             guidance=mode, resistance_ohm=veh.resistance_ohm,
                             power_limit_w=veh.power_limit_w)
    model = PlantModel.build(onboard.environment, ob.mass_kg, ob.tether_length_km, ob.current_limit_a,
                             ob.resistance_ohm, ob.power_limit_w)
    truth = PlantModel.of(plant)  # only for the errors at the end, never for the flight software
    target = MovingTarget(np.asarray(scenario.target.elements, dtype=float),
                          drift=onboard.environment.gravity == "j2")
    options = aware_options or AwareOptions(free=scenario.free)
    costate = getattr(scenario.options, "law", "eq11") == "costate"
    if costate and control_period_s is None:
        control_period_s = COSTATE_STEP_S
    dt_s = None if control_period_s is None else control_period_ns(control_period_s) / NS_PER_S
    polarity = field_polarity(model.params, model.env)
    terminal = terminal or TerminalOptions()
    sensor = _sensor(scenario, terminal)
    if sensor is not None and dt_s is None:
        raise ValueError("navigation: needs the sampled controller (give a control period)")
    if costate:
        schedule = CostateSchedule(target, segments, model, scenario.options.overdrive, options, dt_s)
    elif mode == "precise" and sensor is not None:
        schedule = TerminalSchedule(target, segments, model, options, dt_s, terminal)
    elif mode == "precise":
        schedule = AwareSchedule(target, segments, model, options, dt_s)
    else:
        schedule = SegmentSchedule(scenario.target, segments, ob.current_limit_a, ob.mass_kg,
                                   ob.tether_length_km, scenario.options, control_period_s=dt_s)
    wall0 = time.perf_counter()
    r_ohm, i_lim, p_max = ob.resistance_ohm, ob.current_limit_a, ob.power_limit_w  # the controller's
    matched = scenario.onboard_override is None and sensor is None
    t_ns = 0
    while True:
        if sensor is None:  # the flight software sees the truth
            seen_state, seen_elements = plant.state, plant.elements
        else:
            seen_state = sensor.measure(plant.t_s, plant.state)
            seen_elements = cartesian_to_elements(seen_state[:3], seen_state[3:], model.params[0])
        if mode == "precise":
            guidance_state = seen_state
            if sensor is not None and (schedule.plan is None or t_ns >= schedule.end_ns):
                guidance_state = estimate_state(sensor.history, plant.t_s, seen_state, model, schedule.plan)
            plan = schedule.update(t_ns, guidance_state)
        else:
            plan = schedule.update(t_ns, seen_elements)
        if schedule.finished:
            break
        if t_ns / NS_PER_S > max_flight_s or plant.t_s > max_flight_s:
            result.stopped = f"flight time above {max_flight_s:g} s"
            break
        if _reentered(plant):
            result.stopped = f"perigee below {MIN_PERIGEE_ALTITUDE_KM:g} km altitude (re-entry)"
            break
        current_plan = schedule.plan
        if mode == "precise":
            x_a, overdrive, kind = current_plan.x_a, 1.0, current_plan.kind
            tof = current_plan.tof_s
        else:
            x_a = polarity * current_plan.solution.x_a
            overdrive, kind, tof = current_plan.overdrive, current_plan.kind, current_plan.solution.tof_s
        if plan is not None:
            result.laws.append(LawRecord(t_ns / NS_PER_S, current_plan.duration_s, tof,
                                         list(map(float, x_a)), overdrive, kind))
            if mode == "precise":
                result.power_overdrive.append(float(current_plan.power_overdrive))
        if dt_s is None:
            end_s = schedule.end_ns / NS_PER_S
            fresh = True
            while plant.t_s < end_s - 1e-9:
                if plant.t_s > max_flight_s or _reentered(plant):
                    break
                chunk = min(CONTINUOUS_SAMPLE_S, end_s - plant.t_s)
                emf = plant.emf_v()
                aware = current_plan if mode == "precise" else None
                law_now = _law_now_a(plant, x_a, overdrive, aware)
                current, bound = clip_current(max(-i_lim, min(i_lim, law_now)), emf, r_ohm, i_lim, p_max)
                result.power.add(supply_power_w(current, emf, r_ohm), emf, bound)
                if aware is not None:
                    stats = plant.fly_law_mean_perigee(chunk, x_a, aware.argp_ref_rad,
                                                       aware.argp_rate_rad_s, aware.t_ref_s, fresh)
                elif fresh:
                    stats = plant.fly_law(chunk, x_a, overdrive)
                else:  # the same law continued: keep the integrator's step size
                    stats = plant._advance(chunk, np.asarray(x_a, dtype=float), dop853.MODE_CONTINUOUS,
                                           0.0, overdrive)
                fresh = False
                result.max_abs_current_a = max(result.max_abs_current_a, stats.max_abs_current_a)
            t_ns = schedule.end_ns if plant.t_s >= end_s - 1e-9 else int(round(plant.t_s * NS_PER_S))
        else:
            if isinstance(current_plan, CostatePlan):
                command = costate_current_a(current_plan.costates, current_plan.gain, seen_state,
                                            plant.t_s, model.params, model.env, r_ohm, i_lim, p_max,
                                            current_plan.nodal)[0]
            elif mode == "precise":
                command, _ = sampled_mean_perigee_current_a(current_plan, seen_elements, plant.t_s,
                                                            dt_s, i_lim)
            else:
                command, _ = sampled_current_a(x_a, seen_elements, dt_s, i_lim, overdrive)
            emf = plant.emf_v()
            # the controller clips with V_emf of its own field model at its own state, as the node does
            believed_emf = emf if matched else float(emf_and_field(seen_state, plant.t_s, model.params,
                                                                   model.env)[0])
            current, bound = clip_current(command, believed_emf, r_ohm, i_lim, p_max)
            if isinstance(current_plan, CostatePlan):
                bound = band_bound(current, believed_emf, r_ohm, i_lim, p_max)
            result.power.add(supply_power_w(current, emf, veh.resistance_ohm), emf, bound)
            plant.step_sampled(dt_s, current)
            result.max_abs_current_a = max(result.max_abs_current_a, abs(current))
            t_ns += control_period_ns(dt_s)
            result.steps += 1
    result.wall_s = time.perf_counter() - wall0
    result.flight_time_s = plant.t_s
    result.final = plant.elements
    result.target_final = truth_errors.target_at_end(scenario, plant.t_s, truth)
    result.mean_final = truth_errors.mean_final(scenario, plant.state, plant.t_s, truth)
    result.mean_errors = element_errors(result.mean_final, Target(result.target_final))
    result.osculating_errors = element_errors(result.final, Target(result.target_final))
    result.error_kind, result.errors = truth_errors.final_errors(scenario, result.final, plant.state,
                                                                 plant.t_s)
    if sensor is not None:
        _estimated_final(result, sensor, schedule, seen_state, plant.t_s, model, target)
    result.rhs_evaluations = plant.rhs_evaluations
    result.ohmic_energy_a2s = plant.ohmic_energy_a2s
    return result


def _estimated_final(result: RealisticResult, sensor: NavigationSensor, schedule, seen_state: np.ndarray,
                     t_s: float, model: PlantModel, target: MovingTarget) -> None:
    """What the flight software believed at the end (its estimate against its target) and the
    navigation figures."""
    previous = schedule.plan if isinstance(schedule, AwareSchedule) else None
    believed = estimate_state(sensor.history, t_s, seen_state, model, previous)
    mean = mean_elements(believed, t_s, model.params, model.env)
    result.estimated_errors = element_errors(mean, Target(target.at(t_s, model)))
    result.navigation = {"fixes": sensor.fixes, "dropouts": sensor.dropouts}
    if isinstance(schedule, TerminalSchedule):
        result.navigation |= {"terminal_trims": schedule.terminal_trims, "converged": schedule.converged,
                              "estimated_error_history": list(schedule.history)}


def summary_lines(result: RealisticResult) -> list[str]:
    """The realistic figures as text lines (after the common result table)."""
    data = result.extra_json()
    env = data["environment"]
    p = data["power"]
    lines = [f"realistic plant: gravity {env['gravity']}, field {env['field']}"
             + (f" (degree {env['igrf_degree']})" if env["field"] == "igrf" else "")
             + f", plasma {env['plasma']}, epoch {env['epoch_utc']}; guidance {data['guidance_realistic']}"
             + (f", free {', '.join(data['free'])}" if data["free"] else ""),
             f"  circuit: R {data['tether_resistance_ohm']:.1f} ohm, power limit "
             + ("none" if data["power_limit_W"] is None else f"{data['power_limit_W']:.0f} W"),
             f"  |V_emf| max {p['max_abs_emf_V']:.0f} V, mean {p['mean_abs_emf_V']:.0f} V; "
             f"P max {p['max_power_W']:.0f} W, mean {p['mean_power_W']:.0f} W, min {p['min_power_W']:.0f} W; "
             f"power-bound samples {p['power_bound_steps']} of {p['samples']}",
             f"{'error vs target at end':<24}{'mean':>14}{'osculating':>14}"]
    for key in ("a_km", "e", "i_deg", "raan_deg", "argp_deg"):
        free = key[:-4] in data["free"] if key.endswith("_deg") else False
        lines.append(f"  {key:<22}{data['mean_error'][key]:>14.3e}{data['osculating_error'][key]:>14.3e}"
                     + ("  (free)" if free else ""))
    if "estimated_error" in data:
        nav = data["navigation"]
        lines.append(f"  navigation: {nav['fixes']} fixes, {nav['dropouts']} dropouts"
                     + (f"; terminal trims {nav['terminal_trims']}, estimate within the goals: "
                        f"{'yes' if nav['converged'] else 'no'}" if "converged" in nav else ""))
        lines.append("  estimated error (believed by the flight software): "
                     + ", ".join(f"{k} {v:.3e}" for k, v in data["estimated_error"].items()))
    if any(k > 1.0 for k in data["power_overdrive"]):
        lines.append("  power overdrive K of the laws: "
                     + ", ".join(f"{k:.2f}" for k in data["power_overdrive"])
                     + " (clipped into both limits by the controller)")
    if data["stopped"]:
        lines.append(f"  stopped: {data['stopped']}")
    return lines
