"""The compiled stretch between the flight software's events (``flight.stretch.CompiledSteps``)
flies the same bits as the engine's loop in Python (``PythonSteps``): the same steps, every
commanded current step for step, the same laws, the same final state, supply fit, navigation and
power figures.

The reference is the same engine flying every step in Python, on shipped scenarios cut short
(``max_flight_s``) after at least one of the guidance's events: Eq. 11 sampled on the paper's plant,
its mean-perigee form on the realistic one, a campaign run with navigation noise (the terminal
phase, and the costate law), a supply power limit (the fit of R, k, b), a sensor slower than the
control period (its Kepler propagation between fixes flown in Python) and one that holds lost fixes,
the truth's ionosphere and atmosphere (the plasma's cap on the delivered current, the drag: the
Landsat plasma scenario and a run of its campaign), a librating truth (landsat_libration with its
envelope binding, so that the shaper withholds current; without the envelope; a run of its campaign
with the navigation and the attitude sensor; with the plasma's ionosphere and atmosphere), with
buffers shorter than the segments (a stretch resumes where its buffers filled). Every figure of the
result but the wall time is compared (the libration block with its series included)."""

import numpy as np
import pytest
from edt_core.physics.lockstep import LockstepPlant
from edt_tools.campaign.run import run_scenario
from edt_tools.flight import engine, stretch
from edt_tools.flight.stretch import CompiledSteps, python_steps, recording
from edt_tools.inputs.scenario import load_scenario_data, scenario_from_dict


class RecordingLockstep(LockstepPlant):
    """The lockstep plant, keeping every command it is given (the engine's Python passes)."""

    commands: list[float]

    def command(self, step: int, current_a: float) -> str:
        self.commands.append(current_a)
        return super().command(step, current_a)


def _fly(monkeypatch: pytest.MonkeyPatch, scenario, control_period_s: float, compiled: bool,
         max_flight_s: float):
    commands: list[float] = []
    stretches: list[CompiledSteps] = []
    locksteps: list[RecordingLockstep] = []

    def lockstep(plant, dt_ns):
        plant_step = RecordingLockstep(plant, dt_ns)
        plant_step.commands = commands
        locksteps.append(plant_step)
        return plant_step

    def steps(*objects):
        made = recording(commands)(*objects) if compiled else python_steps(*objects)
        stretches.append(made)
        return made

    with monkeypatch.context() as patch:
        patch.setattr(engine, "LockstepPlant", lockstep)
        patch.setattr(stretch, "BUFFER_STEPS", 1000)  # stretches longer than the buffers resume
        result = engine.fly(scenario, control_period_s=control_period_s, max_flight_s=max_flight_s,
                            steps=steps)
    return result, commands, stretches[0], locksteps[0]


def _shipped(name: str, **changes) -> object:
    data, _ = load_scenario_data(name=name)
    data.update(changes)
    return scenario_from_dict(data, name)


def _campaign_run(name: str, run: int, navigation: dict | None = None, vehicle: dict | None = None,
                  **guidance) -> object:
    data, _ = load_scenario_data(name=name)
    data["guidance"] = dict(data["guidance"], **guidance)
    if navigation is not None:
        data["navigation"] = dict(data["navigation"], **navigation)
    if vehicle is not None:
        data["vehicle"] = dict(data["vehicle"], **vehicle)
    scenario, _ = run_scenario(data, name, 3, run)
    return scenario


def _plasma_scenario(segments: int) -> object:
    data, _ = load_scenario_data(name=PLASMA)
    data["guidance"] = dict(data["guidance"], segments=segments)
    data["vehicle"] = dict(data["vehicle"], power_limit_W=PLASMA_POWER_LIMIT_W)
    return scenario_from_dict(data, PLASMA)


def _libration_scenario(segments: int, envelope: bool = True, plasma: bool = False) -> object:
    """landsat_libration (its envelope binds within hours: the shaper withholds current), without the
    envelope, or with landsat_plasma's ionosphere, atmosphere and conductor."""
    data, _ = load_scenario_data(name=LIBRATION)
    data["guidance"] = dict(data["guidance"], segments=segments)
    if not envelope:
        del data["libration"]
    if plasma:
        plasma_data, _ = load_scenario_data(name=PLASMA)
        data["environment"] = dict(plasma_data["environment"], libration=data["environment"]["libration"])
        data["vehicle"] = dict(plasma_data["vehicle"], power_limit_W=PLASMA_POWER_LIMIT_W,
                               **{key: data["vehicle"][key] for key in ("tip_mass_kg", "tether_mass_kg")})
    return scenario_from_dict(data, LIBRATION)


CAMPAIGN = "orbit_raising_realistic_campaign"
PLASMA = "landsat_plasma"
PLASMA_POWER_LIMIT_W = 5000.0
"""The supply's power limit of the plasma cases: the aided cap binds along the EMF [W]."""
LIBRATION = "landsat_libration"
CASES = [  # (case id, scenario factory, control period [s], flight cut after [s])
    ("Eq. 11 sampled, paper's plant", lambda: _shipped("orbit_raising"), 60.0, 3.0e7),
    ("mean perigee, realistic, no navigation", lambda: _shipped("orbit_raising_realistic"), 10.0, 3.0e5),
    ("navigation, terminal phase", lambda: _campaign_run(CAMPAIGN, 2, segments=8), 10.0, 2.0e5),
    ("navigation, costate law",
     lambda: _campaign_run(CAMPAIGN, 1, law="costate", overdrive="inf", segments=8), 10.0, 2.0e5),
    ("power limit, supply fit",
     lambda: _campaign_run(CAMPAIGN, 0, vehicle={"power_limit_W": 1500}, segments=40), 10.0, 2.0e5),
    ("navigation every 30 s, Kepler between fixes", lambda: _campaign_run(CAMPAIGN, 0, {"period_s": 30},
                                                                          segments=8), 10.0, 1.0e5),
    ("navigation, dropouts held", lambda: _campaign_run(CAMPAIGN, 0, {"dropout_probability": 0.2,
                                                                      "propagation": "hold"}, segments=8),
     10.0, 1.0e5),
    ("ionosphere and atmosphere, mean perigee", lambda: _plasma_scenario(300), 10.0, 5.0e4),
    ("ionosphere and atmosphere, navigation, costate law",
     lambda: _campaign_run(f"{PLASMA}_campaign", 0, vehicle={"power_limit_W": PLASMA_POWER_LIMIT_W},
                           segments=200), 10.0, 3.0e4),
    ("libration, envelope, no navigation", lambda: _libration_scenario(200), 10.0, 3.0e4),
    ("libration, no envelope", lambda: _libration_scenario(200, envelope=False), 10.0, 3.0e4),
    ("libration, navigation and attitude sensor, costate law",
     lambda: _campaign_run(f"{LIBRATION}_campaign", 0, segments=200), 10.0, 2.0e4),
    ("libration, ionosphere and atmosphere", lambda: _libration_scenario(200, plasma=True), 10.0, 1.0e5),
]
LOCKSTEP_STATE = ("step", "t_ns", "flown_current_a", "flown_emf_v", "flown_bound", "flown_power_w",
                  "flown_density_m3")


@pytest.mark.parametrize("make, control_period_s, max_flight_s", [c[1:] for c in CASES],
                         ids=[c[0] for c in CASES])
def test_the_compiled_stretch_flies_the_bits_of_the_python_loop(monkeypatch: pytest.MonkeyPatch, make,
                                                                control_period_s, max_flight_s) -> None:
    scenario = make()
    compiled, commands, stepper, lockstep = _fly(monkeypatch, scenario, control_period_s, True, max_flight_s)
    python, python_commands, _, python_lockstep = _fly(monkeypatch, scenario, control_period_s, False,
                                                       max_flight_s)
    assert isinstance(stepper, CompiledSteps)  # the case is one the stretch covers
    if scenario.environment.ionosphere != "none":  # the plasma's cap acts in the case
        assert python.power.plasma_bound_steps > 0 and python_lockstep.flown_density_m3 > 0.0
    if scenario.envelope is not None:  # the envelope binds: the shaper withholds current
        assert python.libration["withheld_share"] > 0.0
    assert [getattr(lockstep, name) for name in LOCKSTEP_STATE] == [
        getattr(python_lockstep, name) for name in LOCKSTEP_STATE]
    assert len(compiled.laws) >= 2  # at least one event after the first plan
    assert compiled.steps == python.steps == len(commands) > 0
    assert commands == python_commands  # float equality: the same bits, step for step
    assert [vars(law) for law in compiled.laws] == [vars(law) for law in python.laws]
    assert np.array_equal(compiled.final, python.final)
    assert compiled.flight_time_s == python.flight_time_s and compiled.missed == python.missed
    assert compiled.rhs_evaluations == python.rhs_evaluations
    assert compiled.ohmic_energy_a2s == python.ohmic_energy_a2s
    assert compiled.max_abs_current_a == python.max_abs_current_a
    for name in ("power", "navigation", "supply_estimate", "estimated_errors", "mean_final", "libration"):
        assert _same(getattr(compiled, name, None), getattr(python, name, None)), name
    assert _same(_without_wall(compiled), _without_wall(python))  # every figure of the result


def _without_wall(result) -> dict:
    return {name: value for name, value in vars(result).items() if name != "wall_s"}


def _same(mine, theirs) -> bool:
    """Equal to the bit, through dicts, sequences, arrays and dataclasses."""
    if isinstance(mine, dict):
        return isinstance(theirs, dict) and mine.keys() == theirs.keys() and all(
            _same(mine[key], theirs[key]) for key in mine)
    if isinstance(mine, list | tuple | np.ndarray):
        mine_list, theirs_list = list(mine), list(theirs)
        return len(mine_list) == len(theirs_list) and all(map(_same, mine_list, theirs_list))
    if hasattr(mine, "__dataclass_fields__"):
        return type(mine) is type(theirs) and _same(vars(mine), vars(theirs))
    return mine == theirs
