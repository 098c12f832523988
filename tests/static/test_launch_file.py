"""``transfer.launch.py`` without launch_ros (no wheels for it here).

Two checks: the file read as a syntax tree (every executable, parameter file and launch argument
it names exists in the built workspace / is declared), and the file run against minimal stand-ins
of the ``launch`` and ``launch_ros`` classes it uses, so that its OpaqueFunction really produces the
nodes, parameter files, scenario overlays, ``ros2 bag record`` command and shutdown handler.
What this cannot check: launch_ros's own behaviour (parameter-file handling, process management);
that part is exercised by the same executables and files under ``edt transfer``.
"""

import ast
import importlib.util
import sys
import types
from pathlib import Path

import pytest
import yaml
from edt_tools.graph.parameters import NODE_FILES, record_topics
from workspace_layout import SRC, check_parameter_value, executable, rosbag2_qos_profile, share

LAUNCH = SRC / "edt_bringup" / "launch" / "transfer.launch.py"


def _literal(tree: ast.Module, name: str):
    for node in tree.body:
        targets = [t.id for t in getattr(node, "targets", []) if isinstance(t, ast.Name)]
        if isinstance(node, ast.Assign) and name in targets:
            return ast.literal_eval(node.value)
    raise AssertionError(f"{LAUNCH.name}: no module-level literal {name}")


@pytest.fixture(scope="module")
def tree() -> ast.Module:
    return ast.parse(LAUNCH.read_text(), filename=str(LAUNCH))


def test_launch_file_is_installed() -> None:
    installed = share("edt_bringup", "launch", LAUNCH.name)
    assert installed.is_file() and installed.read_text() == LAUNCH.read_text()


def test_every_executable_and_parameter_file_it_names_is_installed(tree: ast.Module) -> None:
    for package, exe, node, config in (*_literal(tree, "NODES"), _literal(tree, "GOAL_SENDER")):
        assert executable(package, exe).exists(), f"ros2 run {package} {exe}: not installed"
        assert share(package, "config", config).is_file(), f"{package}/config/{config} not installed"
        assert NODE_FILES[node] == (package, config), node


def test_it_starts_the_same_executables_as_edt_transfer(tree: ast.Module) -> None:
    from edt_tools.graph.processes import NODES as GRAPH_NODES

    launched = {node: (package, exe) for package, exe, node, _config in _literal(tree, "NODES")}
    assert launched == {n: GRAPH_NODES[n] for n in ("plant", "guidance", "current_controller")}


def test_every_launch_argument_it_reads_is_declared(tree: ast.Module) -> None:
    declared = {name for name, _default, _doc in _literal(tree, "ARGUMENTS")}
    read = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Subscript) and isinstance(node.value, ast.Name) and node.value.id == "arg":
            if isinstance(node.slice, ast.Constant):
                read.add(node.slice.value)
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                and node.func.id == "LaunchConfiguration" and node.args
                and isinstance(node.args[0], ast.Constant)):
            read.add(node.args[0].value)
    assert read, "no launch argument read"
    assert read <= declared, f"read but not declared: {sorted(read - declared)}"
    assert {"scenario", "record", "namespace", "control_period"} <= declared


def test_it_records_with_ros2_bag_record_mcap_and_sim_time(tree: ast.Module) -> None:
    assert _literal(tree, "RECORD_COMMAND") == ("ros2", "bag", "record", "-s", "mcap", "--use-sim-time")


# -- the launch file run against stand-ins ---------------------------------------------------------
class _Action:
    def __init__(self, *args, **kwargs) -> None:
        self.args, self.kwargs = args, kwargs


class _LaunchConfiguration:
    def __init__(self, name: str) -> None:
        self.name = name

    def perform(self, context) -> str:
        return context.launch_configurations[self.name]


def _stub_modules() -> dict[str, types.ModuleType]:
    names = {
        "launch": ["LaunchDescription"],
        "launch.actions": ["DeclareLaunchArgument", "EmitEvent", "ExecuteProcess", "LogInfo",
                           "OpaqueFunction", "RegisterEventHandler", "SetEnvironmentVariable"],
        "launch.event_handlers": ["OnProcessExit"],
        "launch.events": ["Shutdown"],
        "launch.events.process": ["SignalProcess"],
        "launch.substitutions": [],
        "launch_ros": [],
        "launch_ros.actions": ["Node"],
    }
    modules = {}
    for module, classes in names.items():
        mod = types.ModuleType(module)
        for cls in classes:
            setattr(mod, cls, type(cls, (_Action,), {}))
        modules[module] = mod
    modules["launch.substitutions"].LaunchConfiguration = _LaunchConfiguration
    modules["launch.events"].matches_action = lambda action: ("matches_action", action)
    return modules


@pytest.fixture(scope="module")
def launch_module(tmp_path_factory):
    stubs = _stub_modules()
    saved = {name: sys.modules.get(name) for name in stubs}
    sys.modules.update(stubs)
    try:
        spec = importlib.util.spec_from_file_location("edt_transfer_launch", LAUNCH)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        yield module
    finally:
        for name, mod in saved.items():
            if mod is None:
                sys.modules.pop(name, None)
            else:
                sys.modules[name] = mod


def _run(module, **arguments) -> tuple[list, dict]:
    ld = module.generate_launch_description()
    (entities,) = ld.args
    declared = {a.args[0]: a.kwargs["default_value"] for a in entities
                if type(a).__name__ == "DeclareLaunchArgument"}
    (opaque,) = [a for a in entities if type(a).__name__ == "OpaqueFunction"]
    unknown = set(arguments) - set(declared)
    assert not unknown, unknown
    context = types.SimpleNamespace(launch_configurations={**declared, **arguments})
    return opaque.kwargs["function"](context), declared


def _nodes(actions: list) -> dict:
    return {a.kwargs["name"]: a for a in actions if type(a).__name__ == "Node"}


@pytest.mark.parametrize("record", ["false", "true"])
def test_nodes_get_the_shipped_file_and_a_valid_scenario_overlay(launch_module, record: str, tmp_path: Path,
                                                                 monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    actions, _declared = _run(launch_module, record=record)
    nodes = _nodes(actions)
    assert set(nodes) == {"plant", "guidance", "current_controller", "send_goal", "lifecycle_manager"}
    manager = nodes.pop("lifecycle_manager")
    assert executable(manager.kwargs["package"], manager.kwargs["executable"]).exists()
    from edt_tools.graph.lifecycle_manager import BRING_UP_ORDER

    assert manager.kwargs["parameters"] == [{"node_names": list(BRING_UP_ORDER),
                                             "record_wait_s": 10.0 if record == "true" else 0.0}]
    assert manager.kwargs["namespace"] == "/edt"
    for name, action in nodes.items():
        package, config = NODE_FILES[name]
        assert action.kwargs["package"] == package
        assert executable(package, action.kwargs["executable"]).exists()
        assert action.kwargs["namespace"] == "/edt"
        shipped, extra = action.kwargs["parameters"]
        assert Path(shipped).resolve() == share(package, "config", config).resolve()
        for key, value in extra.items():
            check_parameter_value(name, key, value)
        assert action.kwargs["ros_arguments"] == ["--log-level", "info"]
    assert nodes["plant"].kwargs["parameters"][1]["expected_subscribers"] == (3 if record == "true" else 2)
    records = [a for a in actions if type(a).__name__ == "ExecuteProcess"]
    assert len(records) == (record == "true")
    for proc in records:
        cmd = proc.kwargs["cmd"]
        Path(cmd[cmd.index("--qos-profile-overrides-path") + 1]).unlink()
    handlers = {a.args[0].kwargs["target_action"].kwargs["name"]: a.args[0].kwargs["on_exit"]
                for a in actions if type(a).__name__ == "RegisterEventHandler"}
    assert set(handlers) == {"send_goal", "lifecycle_manager"}
    # the goal's exit: SIGINT to the manager alone (it shuts the nodes down in reverse); the
    # manager's exit: the launch's shutdown
    _log, signal_event = handlers["send_goal"](types.SimpleNamespace(returncode=0), None)
    signal_process = signal_event.kwargs["event"]
    assert type(signal_process).__name__ == "SignalProcess"
    assert signal_process.kwargs["process_matcher"] == ("matches_action", manager)
    _log, shutdown = handlers["lifecycle_manager"](types.SimpleNamespace(returncode=0), None)
    assert type(shutdown.kwargs["event"]).__name__ == "Shutdown"


def test_record_command_topics_and_qos(launch_module, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    actions, _ = _run(launch_module, record="true", namespace="flight7", bag=str(tmp_path / "b"))
    (proc,) = [a for a in actions if type(a).__name__ == "ExecuteProcess"]
    cmd = proc.kwargs["cmd"]
    assert tuple(cmd[:6]) == launch_module.RECORD_COMMAND
    assert cmd[cmd.index("-o") + 1] == str(tmp_path / "b")
    topics = cmd[cmd.index("--topics") + 1:]
    assert topics == record_topics("/flight7") == [
        "/flight7/elements", "/flight7/tether_current", "/flight7/current_law", "/flight7/elements_truth",
        "/flight7/libration",
        "/diagnostics", "/flight7/plant/transition_event", "/flight7/guidance/transition_event",
        "/flight7/current_controller/transition_event"]
    qos_file = Path(cmd[cmd.index("--qos-profile-overrides-path") + 1])
    qos = yaml.safe_load(qos_file.read_text())
    qos_file.unlink()
    assert set(qos) == set(topics)
    for profile in qos.values():
        rosbag2_qos_profile(profile)


def test_scenario_and_control_period_arguments_reach_the_nodes(launch_module) -> None:
    actions, _ = _run(launch_module, scenario="landsat", control_period="60", segments="3", log_level="warn")
    nodes = _nodes(actions)
    plant = nodes["plant"].kwargs["parameters"][1]
    assert plant["initial_a_km"] == 6961.0 and plant["control_period_s"] == 60.0
    goal = nodes["send_goal"].kwargs["parameters"][1]
    assert goal == {"scenario": "landsat", "scenario_file": "", "segments": 3, "control_period_s": 60.0}
    assert nodes["guidance"].kwargs["ros_arguments"] == ["--log-level", "warn"]


def test_send_goal_false_starts_the_nodes_and_their_manager_only(launch_module) -> None:
    actions, _ = _run(launch_module, send_goal="false")
    assert set(_nodes(actions)) == {"plant", "guidance", "current_controller", "lifecycle_manager"}
    handlers = [a for a in actions if type(a).__name__ == "RegisterEventHandler"]
    assert [h.args[0].kwargs["target_action"].kwargs["name"] for h in handlers] == ["lifecycle_manager"]


@pytest.mark.parametrize("record", ["false", "true"])
def test_every_process_gets_the_fast_dds_profile_of_edt_transfer(launch_module, record: str, tmp_path: Path,
                                                                  monkeypatch) -> None:
    """The lease profile edt transfer's nodes run with (edt_tools.graph.processes), set before any process
    starts: the installed file of edt_tools, whose source is src/edt_tools/config."""
    from edt_tools.graph.processes import FAST_DDS_PROFILE_ENV, Graph, fast_dds_profile

    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv(FAST_DDS_PROFILE_ENV, raising=False)
    actions, _ = _run(launch_module, record=record)
    kinds = [type(a).__name__ for a in actions]
    (set_env,) = [a for a in actions if type(a).__name__ == "SetEnvironmentVariable"]
    assert kinds.index("SetEnvironmentVariable") < min(
        i for i, kind in enumerate(kinds) if kind in ("Node", "ExecuteProcess")), kinds
    name, path = set_env.args
    assert name == FAST_DDS_PROFILE_ENV == "FASTDDS_DEFAULT_PROFILES_FILE"
    assert Path(path) == fast_dds_profile() == share("edt_tools", "config", "fastdds_profile.xml")
    assert Path(path).resolve() == (SRC / "edt_tools" / "config" / "fastdds_profile.xml").resolve()
    graph = Graph(log_dir=tmp_path / "run", namespace="/edt", env={})
    assert graph.env[FAST_DDS_PROFILE_ENV] == path, "edt transfer's nodes get the same file"
    for proc in [a for a in actions if type(a).__name__ == "ExecuteProcess"]:
        cmd = proc.kwargs["cmd"]
        Path(cmd[cmd.index("--qos-profile-overrides-path") + 1]).unlink()


def test_a_fast_dds_profile_the_user_names_wins(launch_module, tmp_path: Path, monkeypatch) -> None:
    from edt_tools.graph.processes import FAST_DDS_PROFILE_ENV, Graph

    mine = "/home/me/my_profile.xml"
    monkeypatch.setenv(FAST_DDS_PROFILE_ENV, mine)
    actions, _ = _run(launch_module)
    assert not [a for a in actions if type(a).__name__ == "SetEnvironmentVariable"]
    graph = Graph(log_dir=tmp_path, namespace="/edt", env={FAST_DDS_PROFILE_ENV: mine})
    assert graph.env[FAST_DDS_PROFILE_ENV] == mine
