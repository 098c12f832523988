"""``edt bound``: the LP lower bound on the flight time within the current and power limits.

Truths: closed forms on the paper's aligned dipole and a circular equatorial orbit, where the along-
track force per ampere has one sign all around the orbit, so the optimum of a pure change of a is
the band's end with that sign at every point: TOF = Delta a / (mean da/dt at that end). The rate
is written here from Gauss's equation and the dipole (Eq. 3), the band from the roots of
I (I R - V_emf) = P_max; both are taken at the mid-transfer elements, as the bound is. Also: the
grid's convergence on the Landsat rendezvous at 5 kW, an unreachable change (the target's J2 drift
outruns the tether's authority) named, and bad input refused with exit 2 and one line.
"""

import dataclasses
import json
import math
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from edt_core.guidance.aware.options import AwareOptions
from edt_core.guidance.aware.solve import solve_aware
from edt_core.guidance.costate.least_tof import BoundGrid, time_bound
from edt_core.guidance.onboard_model import MovingTarget, PlantModel
from edt_core.guidance.request import GuidanceRequestError
from edt_core.physics.elements import elements_to_cartesian
from edt_core.physics.environment import Environment
from edt_tools.cli.bound_command import scenario_bound
from edt_tools.cli.main import main as edt_main
from edt_tools.flight.engine import fly
from edt_tools.inputs.scenario import load_scenario
from support.constants import MU

ROOT = Path(__file__).resolve().parents[2]

MU_M = 8.0e6  # T km^3, the paper's dipole moment
L_KM, MASS_KG, I_MAX, R_OHM = 15.0, 1000.0, 5.0, 280.0
IDEAL = Environment(gravity="point", field="aligned_dipole", plasma="inertial")
GRID = BoundGrid(n_u=48, n_theta=4)


def _model(power_limit_w: float) -> PlantModel:
    return PlantModel.build(IDEAL, MASS_KG, L_KM, I_MAX, R_OHM, power_limit_w)


def _state(a_km: float) -> np.ndarray:
    r, v = elements_to_cartesian(np.array([a_km, 0.0, 0.0, 0.0, 0.0, 0.0]), MU)
    return np.concatenate([r, v])


def _dipole_b_t(r: np.ndarray) -> np.ndarray:
    """Eq. 3, the dipole along -z: B = (mu_m / r^3) (e_m - 3 (e_m . e_r) e_r) [T]."""
    e_m = np.array([0.0, 0.0, -1.0])
    rn = np.linalg.norm(r)
    e_r = r / rn
    return MU_M / rn**3 * (e_m - 3.0 * (e_m @ e_r) * e_r)


def _circular_equatorial(a_km: float, nodes: int = 360) -> tuple[float, float]:
    """(mean da/dt per ampere of the sign of S [km/s/A], V_emf [V]) on the circular equatorial
    orbit of radius a: da/dt = 2 a^2 / h S (Gauss, p = r), by quadrature over u."""
    v = math.sqrt(MU / a_km)
    h = a_km * v
    rates, emfs = [], []
    for u in np.linspace(0.0, 2.0 * math.pi, nodes, endpoint=False):
        e_r = np.array([math.cos(u), math.sin(u), 0.0])
        e_s = np.array([-math.sin(u), math.cos(u), 0.0])
        b = _dipole_b_t(a_km * e_r)
        s_per_a = L_KM / MASS_KG * np.cross(e_r, b) @ e_s  # km/s^2 per A
        rates.append(abs(2.0 * a_km**2 / h * s_per_a))
        emfs.append(1e6 * L_KM * np.cross(v * e_s, b) @ e_r)
    return float(np.mean(rates)), float(np.mean(emfs))


def _bound_of(a0_km: float, delta_a_km: float, power_limit_w: float, grid: BoundGrid = GRID, **kwargs):
    target = MovingTarget(np.array([a0_km + delta_a_km, 0.0, 0.0, 0.0, 0.0]), drift=False)
    return time_bound(_state(a0_km), 0.0, target, _model(power_limit_w), grid=grid, **kwargs)


@pytest.mark.parametrize("a0_km,delta_a_km", [(6878.0, 200.0), (6878.0, -150.0), (7500.0, 50.0)],
                         ids=["raise", "lower", "raise-high"])
def test_pure_a_change_without_power_limit_is_the_current_limit_closed_form(a0_km, delta_a_km) -> None:
    bound = _bound_of(a0_km, delta_a_km, math.inf)
    rate, _ = _circular_equatorial(a0_km + 0.5 * delta_a_km)
    expected_s = abs(delta_a_km) / (I_MAX * rate)
    for name, variant in bound.variants.items():
        np.testing.assert_allclose(variant.tof_s, expected_s, rtol=1e-9, err_msg=name)


@pytest.mark.parametrize("delta_a_km,power_w", [(200.0, 5000.0), (200.0, 1000.0), (-150.0, 5000.0)],
                         ids=["raise-5kW", "raise-1kW", "lower-5kW"])
def test_pure_a_change_at_the_power_limit_is_the_band_end_closed_form(delta_a_km, power_w) -> None:
    """V_emf < 0 all around (prograde, dipole along -z): raising (I > 0) runs against the EMF and
    sits on the power root (V + sqrt(V^2 + 4 R P)) / 2R; lowering harvests and sits on -I_max."""
    a0 = 6878.0
    bound = _bound_of(a0, delta_a_km, power_w)
    rate, emf = _circular_equatorial(a0 + 0.5 * delta_a_km)
    assert emf < -I_MAX * R_OHM, "the lowering side's power root is beyond -I_max"
    band_end = ((emf + math.sqrt(emf * emf + 4.0 * R_OHM * power_w)) / (2.0 * R_OHM)
                if delta_a_km > 0.0 else I_MAX)
    assert band_end < I_MAX or delta_a_km < 0.0
    expected_s = abs(delta_a_km) / (min(band_end, I_MAX) * rate)
    for name in ("bound", "bound_u_only"):
        np.testing.assert_allclose(bound.variants[name].tof_s, expected_s, rtol=1e-9, err_msg=name)
    main = bound.variants["bound"]
    if delta_a_km > 0.0:  # on the power root all the time: P = P_max
        np.testing.assert_allclose(main.mean_power_w, power_w, rtol=1e-9)
        np.testing.assert_allclose(main.energy_j, power_w * expected_s, rtol=1e-9)
    else:  # with the EMF at -I_max: harvesting I (I R - V) < 0
        np.testing.assert_allclose(main.mean_power_w, -I_MAX * (-I_MAX * R_OHM - emf), rtol=1e-9)
        assert main.mean_power_w < 0.0
    for name in ("bound_no_power_limit", "bound_u_only_no_power_limit"):
        np.testing.assert_allclose(bound.variants[name].tof_s, abs(delta_a_km) / (I_MAX * rate),
                                   rtol=1e-9, err_msg=name)


def test_a_cycling_iteration_settles_on_its_best_iterate_or_names_the_change() -> None:
    """A ``tol`` that no iterate meets (negative), as when the LP's optimum moves in steps and the
    iteration cycles around one: the best iterate is taken when it is within ``settle_tol`` (the
    closed form to 1e-9), and without that margin the change is named."""
    a0, delta = 6878.0, 200.0
    rate, _ = _circular_equatorial(a0 + 0.5 * delta)
    cycling = dataclasses.replace(GRID, tol=-1.0, iterations=12)
    settled = _bound_of(a0, delta, math.inf, variants=(("bound", True, True),), grid=cycling)
    assert settled.variants["bound"].iterations == cycling.iterations
    np.testing.assert_allclose(settled.variants["bound"].tof_s, delta / (I_MAX * rate), rtol=1e-9)
    with pytest.raises(GuidanceRequestError, match="change: the bound's iteration on T did not converge"):
        _bound_of(a0, delta, math.inf, variants=(("bound", True, True),),
                  grid=dataclasses.replace(cycling, settle_tol=0.0))


CONVERGENCE_RTOL = 0.005
"""Halving the grid step (48 x 8 -> 96 x 16) moves the Landsat 5 kW bound by less than this."""


def test_grid_convergence_on_landsat_5kw() -> None:
    scenario = load_scenario(name="landsat_realistic_5kw")
    coarse = scenario_bound(scenario, BoundGrid(n_u=48, n_theta=8))
    fine = scenario_bound(scenario, BoundGrid(n_u=96, n_theta=16))
    for name, variant in fine.variants.items():
        change = abs(coarse.variants[name].tof_s / variant.tof_s - 1.0)
        assert change < CONVERGENCE_RTOL, f"{name}: {change:.2e}"
    # the power limit and a current that cannot follow the Earth's rotation only cost time
    tof = {name: v.tof_s for name, v in fine.variants.items()}
    assert tof["bound_no_power_limit"] <= tof["bound"] <= tof["bound_u_only"]
    assert tof["bound_u_only_no_power_limit"] <= tof["bound_u_only"]
    assert 900.0 * 3600.0 < tof["bound"] < 1050.0 * 3600.0  # docs/realistic.md: 968 h


UNREACHABLE = {"name": "unreachable_raan",
               "vehicle": {"mass_kg": 1000, "tether_length_km": 15, "current_limit_A": 0.001,
                           "tether_resistance_ohm": 280},
               "initial": {"a_km": 6878, "e": 0.01, "i_deg": 50, "raan_deg": 0, "argp_deg": 30,
                           "nu_deg": 0},
               "change": {"a_km": 100, "e": 0, "i_deg": 0, "raan_deg": 5, "argp_deg": 0},
               "environment": {"gravity": "j2", "field": "aligned_dipole", "plasma": "inertial"},
               "guidance": {"mode": "precise", "free": ["argp"]}}


def test_unreachable_change_names_the_element(tmp_path) -> None:
    """The higher target drifts in Omega more slowly than the vehicle, away from it (Delta Omega > 0
    and growing with T): at 1 mA no current closes it."""
    config = tmp_path / "scenario.yaml"
    config.write_text(yaml.safe_dump(UNREACHABLE))
    with pytest.raises(GuidanceRequestError) as err:
        scenario_bound(load_scenario(path=str(config)), GRID)
    assert err.value.field == "raan_deg", str(err.value)
    assert "unreachable" in err.value.reason


def _bad(tmp_path, mutate) -> list[str]:
    data = json.loads(json.dumps(UNREACHABLE))
    mutate(data)
    config = tmp_path / "scenario.yaml"
    config.write_text(yaml.safe_dump(data))
    return ["--config", str(config)]


BAD_INPUT = [
    ("unknown-scenario", lambda tmp: ["--scenario", "nope"], "edt bound: error: scenario"),
    ("unreachable", lambda tmp: _bad(tmp, lambda d: None), "edt bound: error: raan_deg: unreachable"),
    ("nan-eccentricity", lambda tmp: _bad(tmp, lambda d: d["initial"].update(e=float("nan"))),
     "edt bound: error: initial.e"),
    ("zero-change", lambda tmp: _bad(tmp, lambda d: d.update(
        change={"a_km": 0}, environment={"gravity": "point"}, vehicle={"mass_kg": 1000,
                                                                       "tether_length_km": 15,
                                                                       "current_limit_A": 5})),
     "edt bound: error: change"),
    ("zero-change-with-j2", lambda tmp: _bad(tmp, lambda d: d.update(
        change={"a_km": 0}, environment={"gravity": "j2"})), "edt bound: error: change: empty request"),
    ("n-u-too-coarse", lambda tmp: ["--scenario", "orbit_raising", "--n-u", "3"],
     "edt bound: error: --n-u: "),
    ("n-theta-too-coarse", lambda tmp: ["--scenario", "orbit_raising", "--n-theta", "1"],
     "edt bound: error: --n-theta: "),
    ("grid-too-large", lambda tmp: ["--scenario", "orbit_raising", "--n-u", "900", "--n-theta", "900"],
     "edt bound: error: --n-u x --n-theta: 900 x 900 = 810000 grid nodes"),
]


def test_a_huge_grid_is_refused_at_once_through_edt() -> None:
    t0 = time.monotonic()
    proc = subprocess.run([str(ROOT / "edt"), "bound", "--scenario", "orbit_raising", "--n-u", "999",
                           "--n-theta", "999"], capture_output=True, text=True, timeout=120)
    lines = [line for line in proc.stderr.splitlines() if not line.startswith("[setup.sh]")]
    assert proc.returncode == 2 and len(lines) == 1, proc.stderr
    assert "998001 grid nodes, more than 131072" in lines[0]
    assert time.monotonic() - t0 < 60.0


@pytest.mark.parametrize("case,argv,start", BAD_INPUT, ids=[c[0] for c in BAD_INPUT])
def test_bad_input_exits_2_with_one_line_and_no_file(case, argv, start, tmp_path, capsys) -> None:
    out = tmp_path / "bound.json"
    code = edt_main(["bound", *argv(tmp_path), "--json", str(out)])
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert code == 2, f"{case}: exit {code}, {err}"
    assert len(err) == 1, f"{case}: {err}"
    assert err[0].startswith(start), f"{case}: {err[0]}"
    assert not out.exists(), case


def test_json_keys(tmp_path, capsys) -> None:
    out = tmp_path / "bound.json"
    assert edt_main(["bound", "--scenario", "orbit_raising", "--n-u", "48", "--n-theta", "4",
                     "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    for key in ("bound_h", "bound_u_only_h", "bound_no_power_limit_h", "grid", "change",
                "elements_mid", "targeted"):
        assert key in data, key
    assert data["grid"] == {"n_u": 48, "n_theta": 4}
    assert "least flight time" in capsys.readouterr().out


def test_the_change_is_the_one_the_precise_guidance_poses() -> None:
    """At the bound's TOF the LP's change (with the Landsat target's J2 drift and the e-vector's
    apsidal rotation) is the one ``solve_aware`` asks of the tether for that TOF."""
    scenario = load_scenario(name="landsat_realistic")
    bound = scenario_bound(scenario, GRID)
    main = bound.variants["bound"]
    target = MovingTarget(np.asarray(scenario.target.elements, dtype=float), drift=True)
    solution = solve_aware(bound.mean_start, 0.0, target, bound.model, AwareOptions(free=scenario.free),
                           1.0, False, fixed_tof_s=main.tof_s)
    keep = list(bound.keep)
    np.testing.assert_allclose(main.posed.delta[keep], solution.delta[keep], rtol=1e-12, atol=1e-15)
    assert abs(main.posed.delta[4]) > math.radians(5.0), "the target's drift is in the change"


@pytest.mark.parametrize("name", ["orbit_raising", "inclination_change", "landsat"])
def test_a_flight_within_the_limits_takes_longer_than_the_bound(name: str) -> None:
    """The paper's law flown on the paper's plant (|I| <= I_max) cannot beat the bound."""
    scenario = load_scenario(name=name)
    flown_s = fly(scenario).flight_time_s
    bound = scenario_bound(scenario, GRID)
    for variant, value in bound.variants.items():
        assert value.tof_s < flown_s, f"{name} {variant}: {value.tof_s / 3600:.1f} h"


@pytest.mark.parametrize("name", ["landsat_realistic_5kw", "orbit_raising_realistic_2kw"])
def test_the_optimum_is_bang_bang_on_the_costates_and_within_both_limits(name: str) -> None:
    """The bound's optimum sits at the end of the band that the sign of lambda . b picks, except
    on at most one grid point per targeted row (an LP vertex); P = I (I R - V_emf) <= P_max and
    |I| <= I_max on every point."""
    scenario = load_scenario(name=name)
    bound = scenario_bound(scenario, GRID)
    veh = scenario.vehicle
    for variant, v in bound.variants.items():
        lo, hi = v.band_a
        picked = np.where(v.switching > 0.0, hi, lo)
        columns = v.current_a if variant in ("bound", "bound_no_power_limit") else v.current_a[:1]
        off = np.abs(columns - (picked if columns.shape == picked.shape else picked[:1])) > 1e-7
        assert np.count_nonzero(off) <= len(bound.keep), f"{variant}: {np.count_nonzero(off)}"
        assert np.all(np.abs(v.current_a) <= veh.current_limit_a * (1.0 + 1e-12)), variant
        power = v.current_a * (v.current_a * veh.resistance_ohm - v.rates.emf_v)
        limit = veh.power_limit_w if "no_power" not in variant else math.inf
        assert np.all(power <= limit * (1.0 + 1e-9)), f"{variant}: {power.max()}"
        np.testing.assert_allclose(v.peak_power_w, power.max(), err_msg=variant)
        assert v.at_band_end_share > 0.9, variant


def test_the_u_only_bound_of_a_power_limited_plasma_truth_is_the_least_feasible_tof() -> None:
    """landsat_plasma at 5 kW: F(T), the LP's least TOF posed at T, jumps across T = F(T) (a
    cell's modelled EMF changes sign and its band, capped on the drag side only, flips), so the
    u-only iteration has no fixed point. The bound is then taken at the jump: no T a little below
    it reaches the change within T, and a T a little above does."""
    from edt_core.guidance.aware.drift import measured_offsets
    from edt_core.guidance.costate.least_tof import _lp_of_tof, targeted_indices, use_nodal
    from edt_core.physics.mean_elements import mean_elements
    from edt_core.physics.plant import TetherPlant

    base = load_scenario("landsat_plasma")
    scenario = dataclasses.replace(base, vehicle=dataclasses.replace(base.vehicle, power_limit_w=5000.0))
    bound = scenario_bound(scenario, BoundGrid())
    tof = bound.variants["bound_u_only"].tof_s
    plant = TetherPlant(scenario.initial, scenario.vehicle, environment=scenario.environment)
    target = MovingTarget(np.asarray(scenario.target.elements, dtype=float), drift=True)
    model = PlantModel.of(plant)
    mean = mean_elements(plant.state, 0.0, model.params, model.env)
    model = measured_offsets(plant.state, 0.0, model, mean)
    nodal = use_nodal(mean, target, AwareOptions())
    keep = targeted_indices(mean, 0.0, target, model, (), nodal)

    def least(t_s: float) -> float:
        return _lp_of_tof(mean, 0.0, target, model, keep, nodal, BoundGrid(), False, True, t_s)[0]

    below, above = tof * (1.0 - 1e-3), tof * 1.01
    assert least(below) > below
    assert least(above) <= above
