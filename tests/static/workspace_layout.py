"""Where the built workspace puts things, for the static checks (ros2_ws/install, colcon layout)."""

import importlib
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "src"
INSTALL = ROOT / "ros2_ws" / "install"
PACKAGES = ("edt_core", "edt_msgs", "edt_ros", "edt_sim", "edt_guidance", "edt_tools", "edt_bringup")
DEP_TAGS = ("depend", "build_depend", "buildtool_depend", "build_export_depend", "exec_depend",
            "test_depend", "buildtool_export_depend", "doc_depend")
CONTAINER_INSTALL = "/ws/install/"
"""The image's install base (docker/Dockerfile builds the workspace in /ws); same colcon layout."""

NODE_MODULES = {
    "plant": "edt_sim.plant_node",
    "guidance": "edt_guidance.guidance_node",
    "current_controller": "edt_guidance.controller_node",
    "recorder": "edt_tools.graph.recorder_node",
    "send_goal": "edt_tools.graph.send_goal",
}


def package_deps(package: str) -> dict[str, str]:
    """The dependency keys of src/<package>/package.xml (format 3): key -> tag (exec_depend, ...)."""
    root = ET.parse(SRC / package / "package.xml").getroot()
    assert root.get("format") == "3", package
    return {el.text.strip(): el.tag for tag in DEP_TAGS for el in root.iter(tag)}


def executable(package: str, name: str) -> Path:
    """What `ros2 run package name` starts: install/<package>/lib/<package>/<name>."""
    return INSTALL / package / "lib" / package / name


def share(package: str, *parts: str) -> Path:
    return INSTALL / package / "share" / package / Path(*parts)


def from_container(path: str) -> Path:
    """A /ws/install/... path of the image as the same file of the local build."""
    assert path.startswith(CONTAINER_INSTALL), path
    return INSTALL / path[len(CONTAINER_INSTALL):]


def parameter_specs(node: str) -> dict:
    """The node's declared parameters: name -> ParameterSpec."""
    return {spec.name: spec for spec in importlib.import_module(NODE_MODULES[node]).PARAMETERS}


def check_parameter_value(node: str, name: str, value) -> None:
    """The value is of the declared type and passes the node's own range check."""
    if name == "use_sim_time":
        assert isinstance(value, bool), (node, name, value)
        return
    specs = parameter_specs(node)
    assert name in specs, f"{node}: parameter {name!r} is not declared (declared: {', '.join(specs)})"
    spec = specs[name]
    assert type(value) is type(spec.default), (
        f"{node}.{name}: {value!r} is a {type(value).__name__}, the node declares a "
        f"{type(spec.default).__name__} (rclpy refuses the wrong type)")
    spec.check(value)


def rosbag2_qos_profile(profile: dict):
    """A QoS override entry read the way ``ros2 bag record --qos-profile-overrides-path`` reads it
    (ros2bag.api.interpret_dict_as_qos_profile: short policy names, depth, durations)."""
    from rclpy.duration import Duration
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile, ReliabilityPolicy

    policies = {"history": HistoryPolicy.get_from_short_key,
                "reliability": ReliabilityPolicy.get_from_short_key,
                "durability": DurabilityPolicy.get_from_short_key,
                "liveliness": LivelinessPolicy.get_from_short_key}
    values = {}
    for key, value in profile.items():
        if key in policies:
            values[key] = policies[key](value)
        elif key in ("depth", "avoid_ros_namespace_conventions"):
            assert value >= 0, (key, value)
            values[key] = value
        elif key in ("deadline", "lifespan", "liveliness_lease_duration"):
            values[key] = Duration(seconds=value["sec"], nanoseconds=value["nsec"])
        else:
            raise AssertionError(f"unexpected key {key!r} for a QoS profile")
    return QoSProfile(**values)
