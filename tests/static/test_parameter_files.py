"""The shipped ROS 2 parameter files: layout, completeness, types and ranges, installation, and that
``edt transfer`` starts from them (scenario overlay) and docs/parameters.md is generated from them."""

import math

import pytest
import yaml
from edt_tools.graph.parameters import (
    NODE_FILES,
    SCENARIO_MAPPING,
    SHARED_KEYS,
    load_parameter_file,
    node_key,
    overlay,
    run_parameters,
    scenario_overlay,
    shipped_parameters,
)
from edt_tools.graph.transfer import node_parameters, write_parameter_files
from edt_tools.inputs.scenario import load_scenario, shipped_scenarios
from edt_tools.report.interface_docs import DOC, generate
from workspace_layout import SRC, check_parameter_value, parameter_specs, share


@pytest.mark.parametrize("node", NODE_FILES)
def test_shipped_file_is_a_ros2_parameter_file_for_any_namespace(node: str) -> None:
    package, name = NODE_FILES[node]
    data = yaml.safe_load((SRC / package / "config" / name).read_text())
    assert list(data) == [node_key(node)], f"{name}: one section keyed '/**/{node}'"
    assert list(data[node_key(node)]) == ["ros__parameters"]


@pytest.mark.parametrize("node", NODE_FILES)
def test_shipped_file_is_installed_by_setup_py(node: str) -> None:
    package, name = NODE_FILES[node]
    installed = share(package, "config", name)
    assert installed.is_file(), f"{installed} missing: setup.py data_files, or rebuild (ros2_ws/setup.sh)"
    assert installed.read_text() == (SRC / package / "config" / name).read_text()


@pytest.mark.parametrize("node", NODE_FILES)
def test_shipped_file_sets_every_declared_parameter_with_its_type_and_range(node: str) -> None:
    values = shipped_parameters(node)
    declared = parameter_specs(node)
    missing = sorted(set(declared) - set(values))
    assert not missing, (f"{NODE_FILES[node][0]}/config/{NODE_FILES[node][1]} lacks {missing}: add them "
                         "(and run `python -m edt_tools.report.interface_docs --write`)")
    for name, value in values.items():
        check_parameter_value(node, name, value)


def test_shipped_files_fly_orbit_raising_at_10_s() -> None:
    wanted = scenario_overlay(load_scenario("orbit_raising"), 10.0)
    for node, values in wanted.items():
        shipped = shipped_parameters(node)
        for name, value in values.items():
            if isinstance(value, float):
                assert math.isclose(shipped[name], value, rel_tol=1e-12, abs_tol=1e-12), (node, name)
            else:
                assert shipped[name] == value, (node, name)
    assert shipped_parameters("send_goal")["scenario"] == "orbit_raising"


@pytest.mark.parametrize("name", shipped_scenarios())
def test_every_scenario_overlay_names_declared_parameters_with_valid_values(name: str) -> None:
    for node, values in run_parameters(scenario_overlay(load_scenario(name), 60.0)).items():
        for key, value in values.items():
            check_parameter_value(node, key, value)


def test_scenario_mapping_names_declared_parameters() -> None:
    for key, node, parameters, _unit in SCENARIO_MAPPING:
        for parameter in parameters.split(", "):
            if node == "*":  # every node that declares it
                assert parameter in SHARED_KEYS, (key, parameter)
                assert any(parameter in parameter_specs(n) for n in NODE_FILES), (key, parameter)
            else:
                assert parameter in parameter_specs(node), (key, node, parameter)


def test_shared_scenario_values_reach_every_node_that_declares_them() -> None:
    scenario = load_scenario("landsat")
    overlays = scenario_overlay(scenario, 10.0)
    for node, values in overlays.items():
        for key in SHARED_KEYS:
            if key in parameter_specs(node):
                assert key in values, (node, key)


def test_overlay_keeps_the_type_of_the_shipped_value() -> None:
    out = overlay({"mass_kg": 1000.0, "segments": 0, "matrix": "corrected"},
                  {"mass_kg": 500, "segments": 3, "matrix": "paper"})
    assert out == {"mass_kg": 500.0, "segments": 3, "matrix": "paper"}
    assert type(out["mass_kg"]) is float and type(out["segments"]) is int


def test_edt_transfer_run_files_are_shipped_files_plus_the_scenario(tmp_path) -> None:
    scenario = load_scenario("inclination_change")
    params = node_parameters(scenario, 30.0, tmp_path / "bag", expected_subscribers=3)
    assert set(params) == {"plant", "guidance", "current_controller", "recorder"}
    files = write_parameter_files(params, tmp_path)
    for node, path in files.items():
        values = load_parameter_file(path, node)
        assert set(values) >= set(shipped_parameters(node)), node
        assert yaml.safe_load(path.read_text()).keys() == {node_key(node)}
        for key, value in values.items():
            check_parameter_value(node, key, value)
    plant = load_parameter_file(files["plant"], "plant")
    assert plant["control_period_s"] == 30.0 and plant["expected_subscribers"] == 3
    assert plant["initial_inclination_deg"] == 30.0 and plant["rtol"] == shipped_parameters("plant")["rtol"]
    assert load_parameter_file(files["recorder"], "recorder")["bag_path"] == str(tmp_path / "bag")


def test_docs_parameters_md_is_generated_from_the_sources() -> None:
    assert DOC.read_text() == generate(), (
        "docs/parameters.md is stale: run `python -m edt_tools.report.interface_docs --write`")
