"""Scenario files: the shipped ones load as the paper states them; bad input is named by field."""

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from edt_tools.inputs.scenario import ScenarioError, load_scenario, scenario_from_dict
from numpy.testing import assert_allclose

DEG = math.pi / 180.0
R_EARTH_KM = 6378.137

# Paper: Eq. 18 and 22 (a 6878, e 0.02, i 30, omega 30; Omega free -> 0), Eqs. 26-27 (Landsat)
SHIPPED = {
    "orbit_raising": ([6878.0, 0.02, 30.0, 0.0, 30.0, 0.0], [200.0, 0.0, 0.0, 0.0, 0.0]),
    "inclination_change": ([6878.0, 0.02, 30.0, 0.0, 30.0, 0.0], [0.0, 0.0, -5.0, 0.0, 0.0]),
    "landsat": ([6961.0, 0.001, 98.2, 90.4, 4.7, 0.0], [120.0, -0.0001, -0.06, -8.9, 29.3]),
}


@pytest.mark.parametrize("name", list(SHIPPED))
def test_shipped_scenarios_load(name: str) -> None:
    initial, change = SHIPPED[name]
    sc = load_scenario(name=name)
    assert sc.name == name
    assert sc.segments == 5
    assert (sc.vehicle.mass_kg, sc.vehicle.tether_length_km, sc.vehicle.current_limit_a) == \
        (1000.0, 15.0, 5.0)
    expected_initial = np.array(initial) * np.array([1, 1, DEG, DEG, DEG, DEG])
    assert_allclose(sc.initial, expected_initial, rtol=1e-15, err_msg=name)
    target = (np.array(initial[:5]) + np.array(change)) * np.array([1, 1, DEG, DEG, DEG])
    target[3:] %= 2 * math.pi
    assert_allclose(sc.target.elements, target, rtol=1e-14, atol=1e-15, err_msg=name)


def test_unknown_shipped_name() -> None:
    with pytest.raises(ScenarioError, match=r"^scenario: "):
        load_scenario(name="no_such_scenario")


def _base() -> dict[str, Any]:
    return {
        "name": "t",
        "vehicle": {"mass_kg": 1000, "tether_length_km": 15, "current_limit_A": 5},
        "initial": {"a_km": 6878, "e": 0.02, "i_deg": 30, "raan_deg": 0, "argp_deg": 30,
                    "nu_deg": 0},
        "change": {"a_km": 200},
        "guidance": {"segments": 5, "matrix": "corrected", "grid_step_deg": 1},
    }


def test_base_is_valid_and_defaults_apply(tmp_path: Path) -> None:
    sc = scenario_from_dict(_base())
    assert sc.segments == 5
    minimal = {"initial": {"a_km": 7000, "e": 0, "i_deg": 45, "raan_deg": 10, "argp_deg": 0},
               "target": {"a_km": 7100}}
    path = tmp_path / "minimal.yaml"
    path.write_text(yaml.safe_dump(minimal))
    sc = load_scenario(path=path)
    assert sc.name == "minimal" and sc.segments == 1
    assert_allclose(sc.target.elements, [7100.0, 0.0, 45 * DEG, 10 * DEG, 0.0], atol=1e-15)
    assert sc.initial[5] == 0.0  # nu_deg defaults to 0


def _set(data: dict, dotted: str, value: Any) -> dict:
    keys = dotted.split(".")
    node = data
    for key in keys[:-1]:
        node = node[key]
    node[keys[-1]] = value
    return data


def _drop(data: dict, dotted: str) -> dict:
    keys = dotted.split(".")
    node = data
    for key in keys[:-1]:
        node = node[key]
    del node[keys[-1]]
    return data


BAD_VALUES: list[tuple[str, Any, str]] = [
    # (dotted key, value, field the message must start with)
    ("colour", "red", "colour"),
    ("vehicle.colour", "red", "vehicle.colour"),
    ("initial.M_deg", 3, "initial.M_deg"),
    ("change.nu_deg", 3, "change.nu_deg"),
    ("guidance.tolerance", 1e-9, "guidance.tolerance"),
    ("initial.a_km", "abc", "initial.a_km"),
    ("initial.e", True, "initial.e"),
    ("vehicle.mass_kg", True, "vehicle.mass_kg"),
    ("change.i_deg", "abc", "change.i_deg"),
    ("initial.i_deg", [30], "initial.i_deg"),
    ("initial.a_km", None, "initial.a_km"),
    ("initial.e", -0.01, "initial.e"),
    ("initial.e", 1.0, "initial.e"),
    ("initial.e", 1.5, "initial.e"),
    ("change.e", -0.03, "change.e"),
    ("change.e", 0.98, "change.e"),
    ("initial.a_km", 6400.0, "initial.a_km"),  # perigee altitude 22 km
    ("initial.a_km", R_EARTH_KM + 100.0 - 1e-6, "initial.a_km"),  # just below 100 km (e = 0.02)
    ("initial.a_km", -7000.0, "initial.a_km"),
    ("change.a_km", -500.0, "change.a_km"),  # target perigee 6236 km
    ("initial.i_deg", 181.0, "initial.i_deg"),
    ("initial.i_deg", -1.0, "initial.i_deg"),
    ("vehicle.mass_kg", 0, "vehicle.mass_kg"),
    ("vehicle.mass_kg", -1000, "vehicle.mass_kg"),
    ("vehicle.tether_length_km", 0.0, "vehicle.tether_length_km"),
    ("vehicle.tether_length_km", -15, "vehicle.tether_length_km"),
    ("vehicle.current_limit_A", 0, "vehicle.current_limit_A"),
    ("vehicle.current_limit_A", -5.0, "vehicle.current_limit_A"),
    ("guidance.segments", 0, "guidance.segments"),
    ("guidance.segments", -2, "guidance.segments"),
    ("guidance.segments", 2.5, "guidance.segments"),
    ("guidance.segments", 5.0, "guidance.segments"),
    ("guidance.segments", "5", "guidance.segments"),
    ("guidance.segments", True, "guidance.segments"),
    ("guidance.matrix", "inverse", "guidance.matrix"),
    ("guidance.grid_step_deg", 0, "guidance.grid_step_deg"),
    ("name", "", "name"),
    ("name", 42, "name"),
    ("vehicle", [1000, 15, 5], "vehicle"),
    ("initial", "6878", "initial"),
]


@pytest.mark.parametrize("dotted,value,field", BAD_VALUES,
                         ids=[f"{d}={v!r}" for d, v, _ in BAD_VALUES])
def test_bad_value_names_field(dotted: str, value: Any, field: str) -> None:
    data = _set(_base(), dotted, value)
    if dotted == "initial.a_km" and isinstance(value, float) and value > 6400.0:
        data["initial"]["e"] = 0.0
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(data)
    assert str(info.value).startswith(f"{field}: "), f"{dotted}={value!r}: {info.value}"


def test_perigee_at_exactly_100_km_is_accepted() -> None:
    data = _set(_set(_base(), "initial.a_km", R_EARTH_KM + 100.0), "initial.e", 0.0)
    assert scenario_from_dict(data).initial[0] == R_EARTH_KM + 100.0


@pytest.mark.parametrize("dotted,field", [
    ("initial.a_km", "initial.a_km"), ("initial.e", "initial.e"),
    ("initial.i_deg", "initial.i_deg"),
    ("initial.raan_deg", "initial.raan_deg"), ("initial.argp_deg", "initial.argp_deg"),
    ("initial", "initial"),
])
def test_missing_initial_key(dotted: str, field: str) -> None:
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(_drop(_base(), dotted))
    assert str(info.value).startswith(f"{field}: "), str(info.value)


def test_both_or_neither_change_and_target() -> None:
    both = _base()
    both["target"] = {"a_km": 7078}
    for data in (both, _drop(_base(), "change")):
        with pytest.raises(ScenarioError) as info:
            scenario_from_dict(data)
        assert str(info.value).startswith("change: "), str(info.value)


@pytest.mark.parametrize("dotted,yaml_value", [
    ("initial.a_km", ".nan"), ("initial.e", ".nan"), ("initial.i_deg", ".inf"),
    ("change.a_km", "-.inf"), ("change.raan_deg", ".NaN"), ("vehicle.mass_kg", ".inf"),
    ("vehicle.current_limit_A", ".nan"), ("target.a_km", ".inf"),
    ("guidance.grid_step_deg", ".nan"),
])
def test_non_finite_yaml_values(tmp_path: Path, dotted: str, yaml_value: str) -> None:
    section, key = dotted.split(".")
    data = _base()
    if section == "target":
        del data["change"]
        data["target"] = {}
    data[section][key] = "__PLACEHOLDER__"
    text = yaml.safe_dump(data).replace("__PLACEHOLDER__", yaml_value)
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    assert not math.isfinite(yaml.safe_load(text)[section][key])  # YAML really parsed nan/inf
    with pytest.raises(ScenarioError) as info:
        load_scenario(path=path)
    assert str(info.value).startswith(f"{dotted}: "), str(info.value)


@pytest.mark.parametrize("text,prefix", [
    ("initial: [1, 2", "config: "),
    ("- 1\n- 2\n", "scenario: "),
    ("", "scenario: "),
    ("just a string", "scenario: "),
])
def test_malformed_files(tmp_path: Path, text: str, prefix: str) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path=path)
    assert str(info.value).startswith(prefix), str(info.value)


def test_missing_file_and_ambiguous_call(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match=r"^config: "):
        load_scenario(path=tmp_path / "absent.yaml")
    with pytest.raises(ScenarioError, match=r"^scenario: "):
        load_scenario()
    with pytest.raises(ScenarioError, match=r"^scenario: "):
        load_scenario(name="landsat", path=tmp_path / "x.yaml")


def test_scenario_error_is_value_error() -> None:
    assert issubclass(ScenarioError, ValueError)
