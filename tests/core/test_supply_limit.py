"""The truth's supply holds every flight to its own limits, whatever the flight software believes.

The vehicle's supply delivers the commanded current within |I| <= I_limit and P = I (I R - V_emf)
<= P_max at the truth's own V_emf and resistance: on every sampled step, in continuous flight, and
within each step (the right-hand side clips at every stage). Checked against flight software whose
model over- and under-estimates the EMF (the tether length it believes) and the resistance, and
against two independent computations: the closed-form root of R I^2 - V I = P_max, and an
independent integration (scipy's DOP853 on a right-hand side written here from Eq. 3 and Eq. 17).
"""

import dataclasses
import math

import numpy as np
import pytest
from edt_core.physics import constants
from edt_core.physics.environment import Environment
from edt_core.physics.lockstep import FLOWN, LockstepPlant
from edt_core.physics.plant import TetherPlant, Vehicle
from edt_core.physics.tether_circuit import BOUND_POWER
from edt_tools.flight.engine import fly
from edt_tools.inputs.scenario import load_scenario
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

POWER_LIMIT_W = 2000.0
RESISTANCE_OHM = 280.0
ONBOARD = {
    "EMF 10 % high": {"tether_length_km": 16.5},
    "EMF 10 % low": {"tether_length_km": 13.5},
    "resistance 10 % high": {"tether_resistance_ohm": 308.0},
    "resistance 10 % low": {"tether_resistance_ohm": 252.0},
}
"""The onboard model's errors: V_emf is proportional to the tether length the software believes."""
FLIGHT_S = 6.0 * 3600.0


def _scenario(onboard: dict):
    sc = load_scenario("orbit_raising_realistic")
    vehicle = dataclasses.replace(sc.vehicle, power_limit_w=POWER_LIMIT_W,
                                  tether_resistance_ohm=RESISTANCE_OHM)
    sc = dataclasses.replace(sc, vehicle=vehicle, segments=3)
    ob = sc.onboard
    onboard_vehicle = dataclasses.replace(ob.vehicle, power_limit_w=POWER_LIMIT_W, **onboard)
    return dataclasses.replace(sc, onboard_override=dataclasses.replace(ob, vehicle=onboard_vehicle))


@pytest.mark.parametrize("case", list(ONBOARD))
@pytest.mark.parametrize("period_s", [30.0, None], ids=["sampled", "continuous"])
def test_the_truths_power_never_exceeds_its_limit(case: str, period_s: float | None) -> None:
    sc = _scenario(ONBOARD[case])
    assert sc.onboard.vehicle != sc.vehicle, case
    result = fly(sc, 3, period_s, max_flight_s=FLIGHT_S)
    p = result.power
    label = f"{case}, {'continuous' if period_s is None else 'sampled'}"
    assert p.samples > 100, label
    assert p.max_power_w <= POWER_LIMIT_W, label
    assert p.above_limit_steps == 0, label
    assert result.max_abs_current_a <= sc.vehicle.current_limit_a, label
    assert p.at_limit_steps > 0, label  # the limit binds: the case tests something
    if case.endswith("low"):
        # believing less EMF against the thrust, or less resistance, the flight software asks for
        # more current than the supply can give: the supply cuts it
        assert p.power_bound_steps > 0, label


@pytest.mark.parametrize("case", list(ONBOARD))
def test_the_controller_learns_the_supply(case: str) -> None:
    """From the supply's telemetry the controller fits the truth's resistance and the scale of its
    EMF over the model's (the believed tether length over the true one, EMF being proportional to
    it); believing only the resistance wrong (the same force), it then flies at the truth's limit
    as often as the flight software that knows the truth does."""
    sc = _scenario(ONBOARD[case])
    result = fly(sc, 3, 30.0, max_flight_s=FLIGHT_S)
    fit = result.supply_estimate
    scale = sc.onboard.vehicle.tether_length_km / sc.vehicle.tether_length_km
    assert_allclose(fit["resistance_ohm"], RESISTANCE_OHM, rtol=1e-3, err_msg=case)
    assert_allclose(fit["emf_scale"], 1.0 / scale, rtol=1e-3, err_msg=case)
    assert abs(fit["emf_bias_V"]) < 1.0, case
    if not case.startswith("resistance"):
        return
    knows = fly(dataclasses.replace(sc, onboard_override=None), 3, 30.0, max_flight_s=FLIGHT_S)
    assert knows.supply_estimate["resistance_ohm"] == pytest.approx(RESISTANCE_OHM, rel=1e-6)
    share, known_share = (r.power.at_limit_steps / r.power.samples for r in (result, knows))
    assert abs(share - known_share) < 0.05, (case, share, known_share)


def plant_elements() -> np.ndarray:
    return np.array([6878.0, 0.02, math.radians(30.0), 0.0, math.radians(30.0), 0.0])


def _power_limited_plant() -> TetherPlant:
    vehicle = Vehicle(1000.0, 15.0, 5.0, RESISTANCE_OHM, POWER_LIMIT_W)
    return TetherPlant(plant_elements(), vehicle, environment=Environment())


def _emf_v(y: np.ndarray, length_km: float) -> tuple[float, np.ndarray]:
    """V_emf = L (v x B) . e_r of the aligned dipole of Eq. 3 (axis -Z), inertial plasma [V]; B [T]."""
    r, v = y[:3], y[3:]
    rn = np.linalg.norm(r)
    axis = np.array(constants.DEFAULT_DIPOLE_AXIS)
    b = constants.MU_MAGNETIC_T_KM3 / rn**3 * (axis - 3.0 * np.dot(axis, r) * r / rn**2)
    return 1e6 * length_km * np.dot(np.cross(v, b), r / rn), b


def _root_a(command_a: float, emf_v: float) -> float:
    """The current of the supply at its power limit: the root of R I^2 - V I = P_max on the
    command's side, or the command if it is within the limit."""
    disc = math.sqrt(emf_v**2 + 4.0 * RESISTANCE_OHM * POWER_LIMIT_W)
    hi, lo = (emf_v + disc) / (2.0 * RESISTANCE_OHM), (emf_v - disc) / (2.0 * RESISTANCE_OHM)
    return min(command_a, hi) if command_a > 0 else max(command_a, lo)


@pytest.mark.parametrize("command_a", [5.0, 3.0, 1.0, -5.0])
def test_the_delivered_current_is_the_root_of_the_supply_power(command_a: float) -> None:
    """Step after step, the delivered current is the closed-form root where the limit binds."""
    lockstep = LockstepPlant(_power_limited_plant(), 10 * 10**9)
    bound = 0
    for step in range(60):
        emf, _ = _emf_v(lockstep.plant.state, 15.0)
        assert lockstep.command(step, command_a) == FLOWN
        expected = _root_a(command_a, emf)
        case = f"{command_a} A, step {step}"
        assert_allclose(lockstep.flown_current_a, expected, rtol=1e-9, atol=0, err_msg=case)
        assert_allclose(lockstep.flown_emf_v, emf, rtol=1e-12, err_msg=case)
        assert lockstep.flown_power_w <= POWER_LIMIT_W, case
        bound += lockstep.flown_bound == BOUND_POWER
    if command_a > 0:  # against the EMF (thrust): the limit binds
        assert bound > 0, command_a
    else:  # with it (drag): the supply harvests and delivers the command
        assert bound == 0, command_a


def test_the_supply_limit_holds_within_a_step() -> None:
    """One long sampled step asking for 5 A (thrust against the EMF: power-limited throughout)
    against scipy's DOP853 on the two-body + tether right-hand side with the supply's current
    I(t) = the root at the instantaneous V_emf (Eq. 3, 17, written here)."""
    plant = _power_limited_plant()
    y0 = plant.state.copy()
    duration_s = 1800.0

    def rhs(_t: float, y: np.ndarray) -> np.ndarray:
        emf, b = _emf_v(y, 15.0)
        current = _root_a(5.0, emf)
        r = y[:3]
        rn = np.linalg.norm(r)
        accel = -constants.MU_EARTH_KM3_S2 / rn**3 * r + 15.0 * current / (1000.0 * rn) * np.cross(r, b)
        return np.concatenate([y[3:], accel])

    ref = solve_ivp(rhs, (0.0, duration_s), y0, method="DOP853", rtol=1e-12, atol=1e-12)
    plant.step_sampled(duration_s, 5.0)
    assert_allclose(plant.state[:3], ref.y[:3, -1], rtol=0, atol=1e-5)
    emf0, _ = _emf_v(y0, 15.0)
    assert abs(_root_a(5.0, emf0)) < 4.5  # the limit binds at the start
    unlimited = TetherPlant(plant_elements(), dataclasses.replace(plant.vehicle, power_limit_w=math.inf),
                            environment=Environment())
    unlimited.step_sampled(duration_s, 5.0)  # 5 A held whatever the power: far from the truth
    assert np.linalg.norm(unlimited.state[:3] - ref.y[:3, -1]) > 100 * 1e-5
