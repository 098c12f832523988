"""The one flight engine's parts: the guidance a request gets, the current controller, the law in hand.

Truths used here, outside the code under test:
- which scheme a request needs follows from the request and the onboard model alone (the table);
- the paper's dipole points south at the equator and the Earth's real field (IGRF's g10 < 0) the
  other way, so the paper's law is flown negated on IGRF and as planned on the aligned dipole;
- a law X = (X1, 0, 0, 0, 0) is the constant X1 at every anomaly, so the controller commands
  clip(X1, -limit, limit) whatever the state;
- the supply's power P = I (I R - V) reaches P_max at the root I = (V + sqrt(V^2 + 4 R P_max)) / (2 R);
- the flight software is built from the onboard description only: nothing reachable from it is the
  truth's plant, scenario, vehicle or environment, or the truth's model vectors.
"""

import dataclasses
import gc
import math

import numpy as np
import pytest
from edt_core.guidance.aware.schedule import AwareSchedule
from edt_core.guidance.costate.planner import CostatePlanner
from edt_core.guidance.guidance import AwareGuidance, GuidanceRequest, SegmentGuidance, select_guidance
from edt_core.guidance.law import current_law, mean_perigee_law
from edt_core.guidance.law.current_controller import COAST, CurrentController
from edt_core.guidance.law.law import Law, LawForm
from edt_core.guidance.navigation.terminal import TerminalSchedule
from edt_core.guidance.onboard_model import PlantModel
from edt_core.guidance.request import GuidanceOptions, LawKind
from edt_core.guidance.target import Target
from edt_core.onboard.flight_software import flight_software
from edt_core.physics.elements import elements_to_cartesian
from edt_core.physics.environment import Environment, emf_and_field
from edt_core.physics.plant import TetherPlant
from edt_core.physics.sim_time import NS_PER_S
from edt_core.physics.tether_circuit import (
    BOUND_CURRENT,
    BOUND_NONE,
    BOUND_POWER,
    clip_current,
    supply_power_w,
)
from edt_tools.flight.engine import scenario_request
from edt_tools.flight.truth_errors import truth_model
from edt_tools.inputs.scenario import scenario_from_dict
from numpy.testing import assert_allclose

INITIAL = np.array([6878.0, 0.02, math.radians(30.0), 0.0, math.radians(30.0), 0.0])
TARGET = Target(np.array([6888.0, 0.02, math.radians(30.0), 0.0, math.radians(30.0)]))
PAPER = Environment()
IGRF_J2 = Environment(gravity="j2", field="igrf", plasma="corotating")
LIMIT_A = 5.0


def model(environment: Environment = PAPER, power_limit_w: float = math.inf,
          resistance_ohm: float = 280.0) -> PlantModel:
    return PlantModel.build(environment, 1000.0, 15.0, LIMIT_A, resistance_ohm, power_limit_w)


def state_of(elements: np.ndarray) -> np.ndarray:
    r, v = elements_to_cartesian(elements, 398600.4418)
    return np.concatenate([r, v])


SELECTION = [
    # label, mode, environment, power limit, free, law, navigation, scheme, schedule, polarity
    ("paper on the paper's model", "paper", PAPER, math.inf, (), "eq11", False, SegmentGuidance, None, 1.0),
    ("paper on IGRF", "paper", IGRF_J2, math.inf, (), "eq11", False, SegmentGuidance, None, -1.0),
    ("paper with a power limit", "paper", PAPER, 2000.0, (), "eq11", False, SegmentGuidance, None, 1.0),
    ("precise on the paper's model", "precise", PAPER, math.inf, (), "eq11", False, SegmentGuidance, None,
     1.0),
    ("precise, free omega", "precise", PAPER, math.inf, ("argp",), "eq11", False, AwareGuidance,
     AwareSchedule, None),
    ("precise with a power limit", "precise", PAPER, 2000.0, (), "eq11", False, AwareGuidance, AwareSchedule,
     None),
    ("precise on IGRF and J2", "precise", IGRF_J2, math.inf, (), "eq11", False, AwareGuidance, AwareSchedule,
     None),
    ("precise costate", "precise", PAPER, math.inf, (), LawKind.COSTATE, False, AwareGuidance,
     AwareSchedule, None),
    ("precise with navigation", "precise", IGRF_J2, math.inf, (), "eq11", True, AwareGuidance,
     TerminalSchedule, None),
]


@pytest.mark.parametrize("case", SELECTION, ids=[c[0] for c in SELECTION])
def test_one_place_picks_the_scheme_from_the_request_and_the_onboard_model(case) -> None:
    label, mode, env, power_w, free, law, navigation, scheme, schedule, polarity = case
    request = GuidanceRequest(TARGET, 2, GuidanceOptions(mode=mode, law=law), free, navigation=navigation)
    guidance = select_guidance(request, model(env, power_w), env, 10.0, INITIAL[0])
    assert type(guidance) is scheme, label
    if schedule is not None:
        assert type(guidance.schedule) is schedule, label
        planner = getattr(guidance.schedule, "schedule", guidance.schedule).planner
        assert isinstance(planner, CostatePlanner) == (law == LawKind.COSTATE), label
        assert guidance.estimate == navigation, label
    else:
        assert guidance.polarity == polarity, label


def eq11_law(x_a: list[float], start_ns: int = 0, duration_s: float = 600.0, limit_a: float = LIMIT_A) -> Law:
    return Law(0, 1, start_ns, duration_s, duration_s, np.array(x_a, dtype=float), limit_a)


@pytest.mark.parametrize("x1_a", [0.0, 2.5, -4.999, 5.0, 7.5, -12.0])
@pytest.mark.parametrize("nu_deg", [0.0, 97.0, 250.0])
def test_a_constant_law_is_commanded_clipped_to_its_limit(x1_a: float, nu_deg: float) -> None:
    case = f"X1 {x1_a} A at nu {nu_deg} deg"
    elements = INITIAL.copy()
    elements[5] = math.radians(nu_deg)
    controller = CurrentController(model(), LIMIT_A)
    command = controller.command(eq11_law([x1_a, 0.0, 0.0, 0.0, 0.0]), 0, state_of(elements), elements, 10.0)
    assert_allclose(command.current_a, min(max(x1_a, -LIMIT_A), LIMIT_A), rtol=0, atol=1e-12, err_msg=case)
    assert_allclose(command.unclipped_current_a, x1_a, rtol=0, atol=1e-12, err_msg=case)
    assert command.bound == (BOUND_CURRENT if abs(x1_a) > LIMIT_A else BOUND_NONE), case


@pytest.mark.parametrize("power_limit_w", [500.0, 2000.0])
@pytest.mark.parametrize("x1_a", [7.5, -7.5])
def test_the_power_limit_clips_at_the_root_of_the_supply_power(power_limit_w: float, x1_a: float) -> None:
    case = f"P_max {power_limit_w} W, X1 {x1_a} A"
    r_ohm = 280.0
    controller = CurrentController(model(IGRF_J2, power_limit_w, r_ohm), LIMIT_A)
    command = controller.command(eq11_law([x1_a, 0, 0, 0, 0]), 0, state_of(INITIAL), INITIAL, 10.0)
    v = command.emf_v
    roots = ((v - math.sqrt(v * v + 4 * r_ohm * power_limit_w)) / (2 * r_ohm),
             (v + math.sqrt(v * v + 4 * r_ohm * power_limit_w)) / (2 * r_ohm))
    root = roots[1] if x1_a > 0 else roots[0]
    if abs(root) < LIMIT_A:
        assert command.bound == BOUND_POWER, case
        assert_allclose(command.current_a, root, rtol=1e-9, err_msg=case)
        assert_allclose(command.power_w, power_limit_w, rtol=1e-9, err_msg=case)
    else:
        assert command.bound == BOUND_CURRENT and abs(command.current_a) == LIMIT_A, case
    assert command.power_w <= power_limit_w, case
    assert_allclose(command.power_w, command.current_a * (command.current_a * r_ohm - v), rtol=1e-12,
                    err_msg=case)


LAW_FORMS = [("Eq. 11", {}), ("overdrive 3", {"gain": 3.0}), ("sign law", {"gain": math.inf}),
             ("mean perigee", {"form": LawForm.MEAN_PERIGEE, "argp_ref_rad": 0.4, "argp_rate_rad_s": 1e-6})]


@pytest.mark.parametrize("label, form", LAW_FORMS, ids=[f[0] for f in LAW_FORMS])
@pytest.mark.parametrize("power_limit_w", [math.inf, 800.0])
def test_the_compiled_command_is_the_interpreted_one(label: str, form: dict, power_limit_w: float) -> None:
    """The controller's compiled law and clip (``sampled_current_a``, ``circuit_command``) give, for
    the elements as an array (the engine) and as the tuple the node reads from CDR (each compiles
    once), the command of the same functions run by the interpreter (numba's ``py_func``)."""
    controller = CurrentController(model(IGRF_J2, power_limit_w), LIMIT_A)
    law = dataclasses.replace(eq11_law([0.8, 2.0, -1.5, 0.7, 0.3]), **form)
    assert controller.take(law) is None, label
    for nu_deg in (0.0, 47.0, 181.0, 300.0):
        case = f"{label}, P_max {power_limit_w} W, nu {nu_deg} deg"
        elements = INITIAL.copy()
        elements[5] = math.radians(nu_deg)
        state, t_s = state_of(elements), 120.0
        as_array = controller.command(law, int(t_s * NS_PER_S), state, elements, 10.0)
        as_tuple = controller.command(law, int(t_s * NS_PER_S), state, tuple(elements.tolist()), 10.0)
        assert as_array == as_tuple, case
        if law.form == LawForm.MEAN_PERIGEE:
            command, unclipped = mean_perigee_law.sampled_mean_perigee_law_a.py_func(
                law.x_a, elements, t_s, 10.0, LIMIT_A, law.argp_ref_rad, law.argp_rate_rad_s, law.t_start_s)
        else:
            command, unclipped = current_law.sampled_current_a.py_func(law.x_a, elements, 10.0, LIMIT_A,
                                                                       law.gain)
        emf = float(emf_and_field(state, t_s, controller.model.params, controller.model.env)[0])
        r_ohm = controller.resistance_ohm
        current, _ = clip_current(command, emf, r_ohm, LIMIT_A, power_limit_w)
        assert_allclose([as_array.current_a, as_array.unclipped_current_a, as_array.emf_v, as_array.power_w],
                        [current, unclipped, emf, supply_power_w(current, emf, r_ohm)], rtol=1e-13,
                        atol=1e-12, err_msg=case)
        assert as_array.law_active, case


def test_the_warm_up_changes_no_command() -> None:
    """``CurrentController.warm_up`` (the node's, before the flight) keeps the law in hand and the
    commands it gives, and refuses nothing."""
    controller = CurrentController(model(IGRF_J2, 800.0), LIMIT_A)
    law = eq11_law([0.8, 2.0, -1.5, 0.7, 0.3])
    state = state_of(INITIAL)
    assert controller.take(law) is None
    before = controller.answer(0, state, INITIAL, 10.0)
    controller.warm_up()
    assert controller.law is law and controller.refused_laws == 0 and not controller.law_lost
    assert controller.answer(0, state, INITIAL, 10.0) == before


def test_a_step_past_the_law_waits_then_coasts_once_the_law_is_lost() -> None:
    controller = CurrentController(model(), LIMIT_A)
    state, elements = state_of(INITIAL), INITIAL
    assert controller.answer(0, state, elements, 10.0) is None, "no law: no answer"
    assert controller.take(eq11_law([1.0, 0, 0, 0, 0], start_ns=0, duration_s=60.0)) is None
    assert controller.answer(50 * NS_PER_S, state, elements, 10.0).current_a == 1.0
    after = 60 * NS_PER_S
    assert controller.answer(after, state, elements, 10.0, coast=True) is None, "waits for the next law"
    controller.lose_law()
    assert controller.answer(after, state, elements, 10.0) is None, "only the watchdog's tick coasts"
    assert controller.answer(after, state, elements, 10.0, coast=True) is COAST
    assert not COAST.law_active and COAST.current_a == 0.0
    assert controller.take(eq11_law([2.0, 0, 0, 0, 0], start_ns=after)) is None
    assert not controller.law_lost, "a new law ends the coast"
    assert controller.answer(after, state, elements, 10.0).current_a == 2.0


@pytest.mark.parametrize("law, field", [
    (eq11_law([1.0, 0, 0, 0, 0], limit_a=LIMIT_A * 2), "current_limit_a"),
    (eq11_law([math.nan, 0, 0, 0, 0]), "x_a"),
    (eq11_law([40.0, 40.0, 0, 0, 0]), "x_a"),
    (Law(0, 1, 0, 60.0, 60.0, np.zeros(5), LIMIT_A, math.inf, form=LawForm.COSTATE, costates=np.zeros(3)),
     "costates"),
    (Law(0, 1, 0, 60.0, 60.0, np.zeros(5), LIMIT_A, form="pd"), "form"),
], ids=["limit above the vehicle's", "NaN", "not physical", "costates rows", "unknown kind"])
def test_a_law_the_vehicle_cannot_fly_is_refused_and_the_law_in_hand_kept(law: Law, field: str) -> None:
    controller = CurrentController(model(), LIMIT_A)
    good = eq11_law([1.0, 0, 0, 0, 0])
    controller.take(good)
    problem = controller.take(law)
    assert problem is not None and problem.startswith(f"{field}:"), problem
    assert controller.law is good and controller.refused_laws == 1


def reachable(*roots: object) -> list[object]:
    """Every object reachable from ``roots`` through references (gc referents)."""
    seen: dict[int, object] = {}
    stack = list(roots)
    while stack:
        obj = stack.pop()
        if id(obj) in seen or isinstance(obj, type) or type(obj).__name__ == "module":
            continue
        seen[id(obj)] = obj
        stack.extend(gc.get_referents(obj))
    return list(seen.values())


def test_the_flight_software_never_holds_the_truth() -> None:
    scenario = scenario_from_dict({
        "name": "believes_a_tilted_dipole",
        "vehicle": {"mass_kg": 1000, "tether_length_km": 15, "current_limit_A": 5,
                    "tether_resistance_ohm": 280},
        "initial": {"a_km": 6878.0, "e": 0.02, "i_deg": 30, "raan_deg": 0, "argp_deg": 30, "nu_deg": 0},
        "change": {"a_km": 10.0},
        "environment": {"gravity": "j2", "field": "igrf", "igrf_degree": 13, "plasma": "corotating"},
        "onboard": {"field": "tilted_dipole", "tilt_deg": 170.3, "longitude_deg": 107.3,
                    "tether_resistance_ohm": 250.0},
        "guidance": {"segments": 1, "mode": "precise", "free": ["argp", "raan"]},
    })
    guidance, controller = flight_software(scenario.onboard, scenario_request(scenario, 1), 10.0,
                                           float(scenario.initial[0]), with_emf=scenario.is_realistic)
    plant = TetherPlant(scenario.initial, scenario.vehicle, environment=scenario.environment)
    truth = truth_model(scenario)
    law = guidance.update(0, plant.state, plant.elements)  # one plan from the measured (here: true) state
    assert law is not None and controller.take(law) is None
    found = reachable(guidance, controller)
    truth_objects = (plant, scenario, scenario.vehicle, scenario.environment)
    assert not [o for o in found if any(o is t for t in truth_objects)], "a truth object is reachable"
    assert not [o for o in found if isinstance(o, TetherPlant)]
    # the environment vector holds the field model and the circuit: the truth's differs from the
    # onboard one, and no copy of it is reachable (the params vector, mass and length, is shared)
    assert not np.array_equal(controller.model.env, truth.env), "the onboard model is the truth's"
    assert not [a for a in found if isinstance(a, np.ndarray) and a.shape == truth.env.shape
                and np.array_equal(a, truth.env)], "the truth's environment vector is reachable"
    assert controller.resistance_ohm == 250.0 and scenario.vehicle.resistance_ohm == 280.0
