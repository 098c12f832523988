"""The overdrive current law, I = clip(K law, -limit, limit).

Truth for the orbit averages of the clipped current: the full plant (Cartesian DOP853, the tether
force of Eq. 5) flown for three Keplerian periods from fixed elements. A vehicle 1000 times
heavier than the paper's keeps the elements fixed to ~1e-6 over those orbits (rates scale as 1/m,
so every rate is compared after scaling back); a zero-current flight over the same time is
subtracted (its integration error); the plant is flown in 1000 calls per orbit so that its step
control also resolves the kinks (finite K) and jumps (sign law) of the clipped current. The rates
are then the change divided by the time; nothing of the averaging code is used. Agreement is
required to 1e-4 of each row's scale (the limit times the largest entry of the exact matrix row).
"""

import json
import math

import numpy as np
import pytest
from edt_core.guidance.law.current_law import max_abs_current_a, sampled_current_a
from edt_core.guidance.paper import clipped_law, dipole_average
from edt_core.guidance.paper.averaged_matrix import averaged_matrix
from edt_core.guidance.paper.planner import solve_law
from edt_core.guidance.request import GuidanceOptions, GuidanceRequestError
from edt_core.guidance.target import remaining_change
from edt_core.physics.elements import wrap_pi
from edt_core.physics.plant import TetherPlant, Vehicle
from edt_tools.cli import main as cli
from edt_tools.inputs.scenario import load_scenario
from numpy.testing import assert_allclose
from support.constants import MU

DEG = math.pi / 180.0
LIMIT_A = 5.0
HEAVY = Vehicle(mass_kg=1.0e6, tether_length_km=15.0, current_limit_a=LIMIT_A)
ORBITS = 3
CALLS_PER_ORBIT = 1000

# (a [km], e, i, Omega, omega, nu0 [deg]), law shape (scaled to the limit below)
CASES = {
    "orbit-raising": ((6878.0, 0.02, 30.0, 0.0, 30.0, 0.0), (1.65, -0.04, -0.02, -3.31, 0.0)),
    "landsat": ((6961.0, 0.001, 98.2, 90.4, 4.7, 10.0), (-0.43, 0.0, -0.03, 0.90, 4.45)),
    "retrograde-e0.05": ((7200.0, 0.05, 150.0, 40.0, 200.0, 100.0), (0.8, 1.5, -1.0, 2.0, -1.2)),
}


def _paper_order(el: np.ndarray) -> np.ndarray:
    return np.array([el[0], el[1], el[4], el[2], el[3]])


def _case(name: str) -> tuple[np.ndarray, np.ndarray]:
    (a, e, i, raan, argp, nu), shape = CASES[name]
    elements = np.array([a, e, i * DEG, raan * DEG, argp * DEG, nu * DEG])
    x = np.array(shape)
    return elements, x * LIMIT_A / max_abs_current_a(x, elements[4], 0.0, 0.25 * DEG)


def _plant_change(elements: np.ndarray, x_a: np.ndarray, overdrive: float) -> np.ndarray:
    period = 2.0 * math.pi * math.sqrt(elements[0] ** 3 / MU)
    plant = TetherPlant(elements, HEAVY, rtol=1e-13, atol=1e-13)
    for _ in range(ORBITS * CALLS_PER_ORBIT):
        plant.fly_law(period / CALLS_PER_ORBIT, x_a, overdrive)
    return _paper_order(plant.elements) - _paper_order(elements)


@pytest.fixture(scope="module")
def zero_current_changes() -> dict[str, np.ndarray]:
    return {name: _plant_change(_case(name)[0], np.zeros(5), 1.0) for name in CASES}


@pytest.mark.parametrize("overdrive", [1.0, 2.0, 5.0, math.inf])
@pytest.mark.parametrize("name", list(CASES))
def test_clipped_averages_against_the_plant(name: str, overdrive: float,
                                            zero_current_changes: dict) -> None:
    elements, x_a = _case(name)
    period = 2.0 * math.pi * math.sqrt(elements[0] ** 3 / MU)
    change = _plant_change(elements, x_a, overdrive) - zero_current_changes[name]
    change[2] = wrap_pi(change[2])
    change[4] = wrap_pi(change[4])
    truth = change / (ORBITS * period)
    rates, _ = dipole_average.averaged_rates(x_a, elements[:5], overdrive, LIMIT_A, HEAVY.mass_kg,
                                          HEAVY.tether_length_km)
    exact = averaged_matrix(elements[0], elements[1], elements[2], elements[4], HEAVY.mass_kg,
                            HEAVY.tether_length_km, "exact")
    scale = LIMIT_A * np.abs(exact).max(axis=1)
    rel = np.abs(rates - truth) / scale
    assert np.all(rel < 1e-4), f"{name} K={overdrive}: |averaged - plant| / row scale = {rel}"


@pytest.mark.parametrize("overdrive", [2.0, 3.0, math.inf])
def test_jacobian_matches_finite_differences(overdrive: float) -> None:
    elements, x_a = _case("retrograde-e0.05")
    _, jac = dipole_average.averaged_rates(x_a, elements[:5], overdrive, LIMIT_A, 1000.0, 15.0)
    fd = np.empty((5, 5))
    for j in range(5):
        step = np.zeros(5)
        step[j] = 1e-6
        up = dipole_average.averaged_rates(x_a + step, elements[:5], overdrive, LIMIT_A, 1000.0, 15.0)[0]
        down = dipole_average.averaged_rates(x_a - step, elements[:5], overdrive, LIMIT_A, 1000.0,
                                          15.0)[0]
        fd[:, j] = (up - down) / 2e-6
    scale = np.abs(fd).max(axis=1, keepdims=True)
    assert np.all(np.abs(jac - fd) <= 1e-6 * scale), f"K={overdrive}"


@pytest.mark.parametrize("name", ["orbit_raising", "inclination_change", "landsat"])
def test_overdrive_solution_gives_the_change(name: str) -> None:
    """K = 1 is the paper's law and TOF (the exact averages of the unclipped law are Eq. 14 with
    the exact matrix); K > 1: TOF times the clipped averages is the requested change, and the law
    is scaled as the paper scales it (enumerated maximum = the limit)."""
    sc = load_scenario(name)
    veh = sc.vehicle
    delta = remaining_change(sc.initial, sc.target)
    one = solve_law(sc.initial, delta, veh.current_limit_a, veh.mass_kg, veh.tether_length_km,
                    GuidanceOptions())
    exact = averaged_matrix(*sc.initial[[0, 1, 2, 4]], veh.mass_kg, veh.tether_length_km, "exact")
    scale = veh.current_limit_a * np.abs(exact).max(axis=1) * one.tof_s
    for k in (2.0, math.inf):
        sol = solve_law(sc.initial, delta, veh.current_limit_a, veh.mass_kg, veh.tether_length_km,
                        GuidanceOptions(overdrive=k))
        assert sol.overdrive == k
        rates, _ = dipole_average.averaged_rates(sol.x_a, sc.initial[:5], k, veh.current_limit_a,
                                              veh.mass_kg, veh.tether_length_km)
        assert np.all(np.abs(sol.tof_s * rates - delta) <= 1e-9 * scale), f"{name} K={k}"
        assert sol.max_abs_current_a == pytest.approx(veh.current_limit_a, rel=1e-9)


# Planned TOF (edt plan) relative to the paper's law: independent measurements 21, 18, 23 % (K = 2)
# and 30, 22, 27 % (sign law); the issue asks at least 17 % and 20 %.
@pytest.mark.parametrize("name", ["orbit_raising", "inclination_change", "landsat"])
def test_planned_flight_time_is_shorter(name: str, tmp_path, capsys) -> None:
    tofs = {}
    for k in ("1", "2", "inf"):
        out = tmp_path / f"{k}.json"
        assert cli.main(["plan", "--scenario", name, "--overdrive", k, "--json", str(out)]) == 0
        data = json.loads(out.read_text())
        assert data["overdrive"] == (k if k == "inf" else float(k))
        tofs[k] = data["tof_s"]
    capsys.readouterr()
    assert 1.0 - tofs["2"] / tofs["1"] >= 0.17, tofs
    assert 1.0 - tofs["inf"] / tofs["1"] >= 0.20, tofs


def test_overdrive_one_is_the_paper_bit_for_bit() -> None:
    sc = load_scenario("orbit_raising")
    law = np.array([1.65, -0.04, -0.02, -3.31, 0.0])
    default, explicit = TetherPlant(sc.initial), TetherPlant(sc.initial)
    default.fly_law(20000.0, law)
    explicit.fly_law(20000.0, law, 1.0)
    assert np.array_equal(default.state, explicit.state)
    elements = np.array([6878.0, 0.02, 0.5, 0.3, 0.5, 1.0])
    assert sampled_current_a(law, elements, 10.0, 5.0) == sampled_current_a(law, elements, 10.0,
                                                                              5.0, 1.0)


def test_plant_flies_the_clipped_and_the_sign_law() -> None:
    """The continuous law in the plant: K law clipped, and limit * sign(law) for K = inf; the
    current recorded at the right-hand-side evaluations never exceeds the limit and the sign law
    reaches it."""
    sc = load_scenario("orbit_raising")
    law = np.array([0.5, 0.0, 0.0, -1.0, 0.0])  # |law| <= 1.5 A
    for k, expected_peak in ((1.0, 1.5), (2.0, 3.0), (10.0, LIMIT_A), (math.inf, LIMIT_A)):
        stats = TetherPlant(sc.initial).fly_law(6000.0, law, k)
        assert stats.max_abs_current_a == pytest.approx(expected_peak, rel=1e-3), k
        assert stats.max_abs_current_a <= LIMIT_A
    with pytest.raises(ValueError, match="overdrive"):
        TetherPlant(sc.initial).fly_law(10.0, law, 0.5)


def test_sampled_current_gain_then_clip() -> None:
    elements = np.array([6878.0, 0.02, 0.5, 0.3, 0.5, 1.0])
    law = np.array([0.5, 0.1, -0.2, -1.0, 0.3])
    _, value = sampled_current_a(law, elements, 10.0, 100.0)
    for k in (1.5, 3.0, 20.0):
        held, commanded = sampled_current_a(law, elements, 10.0, 2.0, k)
        assert commanded == pytest.approx(k * value, rel=1e-15)
        assert held == min(max(k * value, -2.0), 2.0)
    held, commanded = sampled_current_a(law, elements, 10.0, 2.0, math.inf)
    assert held == math.copysign(2.0, value) and commanded == value


def test_sampled_sign_law_holds_its_period_average() -> None:
    """K = inf: the held value is the time average of limit * sign(law) over the period (e = 0,
    nu advancing at n: the average by 200000-point midpoint sampling), at periods that contain
    each of the law's four sign changes at several offsets, and at some that contain none."""
    a, dt = 6878.0, 60.0
    n = math.sqrt(MU / a**3)
    law = np.array([0.3, 0.0, 0.0, -1.0, 0.2])
    fine = np.linspace(0.0, 2.0 * math.pi, 36001)
    values = law[0] + law[3] * np.cos(2 * fine) + law[4] * np.sin(2 * fine)
    crossings = fine[:-1][np.sign(values[:-1]) != np.sign(values[1:])]
    assert crossings.size == 4
    starts = [c - f * n * dt for c in crossings for f in (0.1, 0.5, 0.93)] + [0.0, 1.0, 3.0]
    fractional = 0
    for nu0 in starts:
        held, _ = sampled_current_a(law, np.array([a, 0.0, 0.5, 0.3, 0.0, nu0 % (2 * math.pi)]),
                                    dt, 2.0, math.inf)
        t = (np.arange(200_000) + 0.5) * dt / 200_000
        nu = nu0 + n * t
        truth = 2.0 * np.mean(np.sign(law[0] + law[3] * np.cos(2 * nu) + law[4] * np.sin(2 * nu)))
        assert held == pytest.approx(truth, abs=1e-4), nu0
        fractional += abs(held) < 1.99
    assert fractional == 12


def test_ohmic_energy_against_quadrature() -> None:
    """The plant's integral of I^2 dt (accumulated with the integrator's own stage weights) against
    Simpson's rule over the current recomputed from the recorded states (K = 2: kinks)."""
    sc = load_scenario("orbit_raising")
    law = np.array([1.65, -0.04, -0.02, -3.31, 0.0])
    plant = TetherPlant(sc.initial)
    period = 2.0 * math.pi * math.sqrt(sc.initial[0] ** 3 / MU)
    n = 4000
    currents = []
    for j in range(n + 1):
        el = plant.elements
        u = el[4] + el[5]
        value = (law[0] + law[1] * math.cos(el[5]) + law[2] * math.sin(el[5])
                 + law[3] * math.cos(2 * u) + law[4] * math.sin(2 * u))
        currents.append(min(max(2.0 * value, -LIMIT_A), LIMIT_A))
        if j < n:
            plant.fly_law(period / n, law, 2.0)
    c2 = np.array(currents) ** 2
    simpson = period / n / 3.0 * (c2[0] + c2[-1] + 4 * c2[1:-1:2].sum() + 2 * c2[2:-1:2].sum())
    assert plant.ohmic_energy_a2s == pytest.approx(simpson, rel=1e-5)
    sampled = TetherPlant(sc.initial)
    sampled.step_sampled(100.0, 3.0)
    assert sampled.ohmic_energy_a2s == pytest.approx(900.0, rel=1e-15)


def test_overdrive_options_are_validated() -> None:
    for bad in (0.5, 0.0, -1.0, math.nan, "two", True):
        with pytest.raises(GuidanceRequestError, match=r"^overdrive: "):
            GuidanceOptions(overdrive=bad)
    with pytest.raises(GuidanceRequestError, match=r"^mode: "):
        GuidanceOptions(mode="fast")
    assert GuidanceOptions(overdrive="inf").overdrive == math.inf
    assert_allclose(clipped_law.overdrive_path(2.0)[-1], 2.0)
    assert clipped_law.overdrive_path(math.inf)[-1] == math.inf


@pytest.mark.parametrize("overdrive", [2.0, 4.0])
def test_fixed_time_clipped_law(overdrive: float) -> None:
    """With the time fixed longer than the shortest, the clipped law is solved for it (smaller,
    less clipped) and its averages still give the change."""
    sc = load_scenario("landsat")
    veh = sc.vehicle
    delta = remaining_change(sc.initial, sc.target)
    fast = solve_law(sc.initial, delta, veh.current_limit_a, veh.mass_kg, veh.tether_length_km,
                     GuidanceOptions(overdrive=overdrive))
    keep = list(range(5))
    x, tof = clipped_law.solve_clipped(delta, sc.initial[:5], keep, overdrive, veh.current_limit_a,
                                       veh.mass_kg, veh.tether_length_km, fast.x_a, fast.tof_s,
                                       sc.initial[4], delta[2], DEG, fixed_tof_s=1.2 * fast.tof_s,
                                       start_overdrive=overdrive)
    assert tof == 1.2 * fast.tof_s
    rates, _ = dipole_average.averaged_rates(x, sc.initial[:5], overdrive, veh.current_limit_a,
                                          veh.mass_kg, veh.tether_length_km)
    exact = averaged_matrix(*sc.initial[[0, 1, 2, 4]], veh.mass_kg, veh.tether_length_km, "exact")
    scale = veh.current_limit_a * np.abs(exact).max(axis=1) * tof
    assert np.all(np.abs(tof * rates - delta) <= 1e-9 * scale)
    assert max_abs_current_a(x, sc.initial[4], delta[2], DEG) < veh.current_limit_a
