"""In-process transfers: the plant and the segment scheme flown in one process (``edt simulate``).

Continuous mode flies each segment's law evaluated at every right-hand-side evaluation for exactly
the planned duration (the paper). Sampled mode is the node graph's algorithm step for step: the
state is advanced one control period at a time in integer-nanosecond time, each period holding the
current of Eq. 11 at the predicted mid-period, and segments change at the first step at or after
their planned end. In the precise guidance mode (``edt_guidance.core.precise``) both modes run the
same ``SegmentSchedule``: continuous mode flies each segment for exactly its planned duration,
sampled mode for that duration in whole control periods.
"""

import time

from edt_guidance.core.current_law import sampled_current_a
from edt_guidance.core.segments import (
    SegmentPlan,
    SegmentSchedule,
    element_errors,
    plan_segment,
)
from edt_sim.core.plant import TetherPlant
from edt_sim.core.sim_time import NS_PER_S, control_period_ns

from edt_tools import realistic_flight  # the realistic plant (environment, circuit, power)
from edt_tools.flight_result import FlightResult, LawRecord
from edt_tools.scenario import Scenario

__all__ = ["FlightResult", "LawRecord", "fly"]


def fly(scenario: Scenario, segments: int | None = None,
        control_period_s: float | None = None) -> FlightResult:
    """Fly the scenario's transfer; ``control_period_s`` None means continuous current."""
    n_seg = scenario.segments if segments is None else segments
    if n_seg < 1:
        raise ValueError(f"segments: must be >= 1, got {n_seg}")
    if realistic_flight.is_realistic(scenario) or scenario.options.law == "costate":
        return realistic_flight.fly_realistic(scenario, n_seg, control_period_s)
    veh = scenario.vehicle
    plant = TetherPlant(scenario.initial, veh)
    result = FlightResult(scenario=scenario, segments=n_seg, control_period_s=control_period_s)
    wall0 = time.perf_counter()
    if control_period_s is None and scenario.options.mode == "paper":
        for k in range(n_seg):
            plan = plan_segment(k, n_seg, plant.elements, scenario.target, veh.current_limit_a,
                                veh.mass_kg, veh.tether_length_km, scenario.options)
            result.laws.append(_record(plant.t_s, plan))
            stats = plant.fly_law(plan.duration_s, plan.solution.x_a, plan.overdrive)
            result.max_abs_current_a = max(result.max_abs_current_a, stats.max_abs_current_a)
        result.flight_time_s = plant.t_s
    elif control_period_s is None:
        # precise mode, continuous current: each segment flown for exactly its planned duration
        schedule = SegmentSchedule(scenario.target, n_seg, veh.current_limit_a, veh.mass_kg,
                                   veh.tether_length_km, scenario.options)
        t_ns = 0
        while True:
            plan = schedule.update(t_ns, plant.elements)
            if schedule.finished:
                break
            result.laws.append(_record(t_ns / NS_PER_S, plan))
            stats = plant.fly_law((schedule.end_ns - t_ns) / NS_PER_S, plan.solution.x_a,
                                  plan.overdrive)
            result.max_abs_current_a = max(result.max_abs_current_a, stats.max_abs_current_a)
            t_ns = schedule.end_ns
        result.flight_time_s = plant.t_s
    else:
        dt_ns = control_period_ns(control_period_s)
        dt_s = dt_ns / NS_PER_S
        schedule = SegmentSchedule(scenario.target, n_seg, veh.current_limit_a, veh.mass_kg,
                                   veh.tether_length_km, scenario.options, control_period_s=dt_s)
        t_ns = 0
        while True:
            elements = plant.elements
            plan = schedule.update(t_ns, elements)
            if schedule.finished:
                break
            if plan is not None:
                result.laws.append(_record(t_ns / NS_PER_S, plan))
            current, _ = sampled_current_a(schedule.plan.solution.x_a, elements, dt_s,
                                           veh.current_limit_a, schedule.plan.overdrive)
            plant.step_sampled(dt_s, current)
            result.max_abs_current_a = max(result.max_abs_current_a, abs(current))
            t_ns += dt_ns
            result.steps += 1
        result.flight_time_s = t_ns / NS_PER_S
    result.wall_s = time.perf_counter() - wall0
    result.final = plant.elements
    result.errors = element_errors(result.final, scenario.target)
    result.rhs_evaluations = plant.rhs_evaluations
    result.ohmic_energy_a2s = plant.ohmic_energy_a2s
    return result


def _record(t_start_s: float, plan: SegmentPlan) -> LawRecord:
    return LawRecord(t_start_s, plan.duration_s, plan.solution.tof_s, plan.solution.x_a.tolist(),
                     plan.overdrive, plan.kind, plan.solution.max_abs_current_a)
