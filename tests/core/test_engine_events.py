"""The in-process loop asks the guidance only at its events (``Guidance.next_event_ns``) and hands
it every fix in between (``Guidance.remember``); the flight is bit-identical to the loop that
calls ``Guidance.update`` at every step, as the graph's guidance node does: the same steps, the
same commanded currents step for step, the same laws and the same final state.

The reference is the same engine with a guidance whose ``next_event_ns`` is always 0 (every step
an update, so every step a pass in Python; between the events the flight is the compiled
stretch), on shipped scenarios: the paper's ideal plant, the realistic one, a campaign run with
navigation noise and the terminal phase, and that run on the costate law."""

import numpy as np
import pytest
from edt_core.physics.lockstep import LockstepPlant
from edt_tools.campaign.run import run_scenario
from edt_tools.flight import engine
from edt_tools.flight.stretch import recording
from edt_tools.inputs.scenario import load_scenario_data, scenario_from_dict


class EveryStep:
    """A guidance asked at every step: the wrapped one, with no event ahead."""

    def __init__(self, guidance) -> None:
        self._guidance = guidance

    next_event_ns = 0

    def __getattr__(self, name: str):
        return getattr(self._guidance, name)


class RecordingLockstep(LockstepPlant):
    """The lockstep plant, keeping every command it is given."""

    commands: list[float]

    def command(self, step: int, current_a: float) -> str:
        self.commands.append(current_a)
        return super().command(step, current_a)


def _fly(monkeypatch: pytest.MonkeyPatch, scenario, control_period_s: float | None, every_step: bool):
    commands: list[float] = []
    made = engine.flight_software

    def flight_software(*args, **kwargs):
        guidance, controller = made(*args, **kwargs)
        return (EveryStep(guidance) if every_step else guidance), controller

    def lockstep(plant, dt_ns):
        plant_step = RecordingLockstep(plant, dt_ns)
        plant_step.commands = commands
        return plant_step

    with monkeypatch.context() as patch:
        patch.setattr(engine, "flight_software", flight_software)
        patch.setattr(engine, "LockstepPlant", lockstep)
        result = engine.fly(scenario, control_period_s=control_period_s, steps=recording(commands))
    return result, commands


def _shipped(name: str, **changes) -> object:
    data, _ = load_scenario_data(name=name)
    data.update(changes)
    return scenario_from_dict(data, name)


def _campaign_run(name: str, run: int, **guidance) -> object:
    data, _ = load_scenario_data(name=name)
    data["guidance"] = dict(data["guidance"], **guidance)
    scenario, _ = run_scenario(data, name, 3, run)
    return scenario


CASES = [  # (case id, scenario factory, control period [s])
    ("paper sampled", lambda: _shipped("orbit_raising"), 60.0),
    ("paper continuous", lambda: _shipped("orbit_raising"), None),
    ("realistic", lambda: _shipped("orbit_raising_realistic"), 10.0),
    ("navigation, terminal phase", lambda: _campaign_run("orbit_raising_realistic_campaign", 2), 10.0),
    ("navigation, costate law", lambda: _campaign_run("orbit_raising_realistic_campaign", 1, law="costate",
                                                      overdrive="inf"), 10.0),
]


@pytest.mark.parametrize("make, control_period_s", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_asking_the_guidance_only_at_its_events_flies_the_same_bits(monkeypatch: pytest.MonkeyPatch, make,
                                                                    control_period_s) -> None:
    scenario = make()
    events, commands = _fly(monkeypatch, scenario, control_period_s, every_step=False)
    every, every_commands = _fly(monkeypatch, scenario, control_period_s, every_step=True)
    assert events.steps == every.steps
    assert commands == every_commands  # float equality: the same bits
    assert [vars(law) for law in events.laws] == [vars(law) for law in every.laws]
    assert np.array_equal(events.final, every.final)
    assert np.array_equal(np.asarray(events.errors), np.asarray(every.errors))
    assert events.flight_time_s == every.flight_time_s and events.missed == every.missed
    if control_period_s is not None:
        assert len(commands) == events.steps > 0
