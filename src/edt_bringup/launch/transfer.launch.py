"""Fly a scenario through the edt node graph in a ROS 2 installation.

    ros2 launch edt_bringup transfer.launch.py scenario:=orbit_raising record:=true

Starts the same executables as ``edt transfer`` (plant, guidance, current_controller) with the
same parameter files: each node gets its shipped file ``share/<package>/config/<node>.yaml`` and,
on top, the scenario's overlay (generated at launch time by ``edt_tools.graph.parameters``, the code
``edt transfer`` uses). With ``record:=true`` it records the edt topics with
``ros2 bag record -s mcap --use-sim-time``; the goal sender (``edt_tools send_goal``) sends the
scenario's Transfer goal, and when it exits (with the result code) the launch shuts down, which
closes the bag. Every process gets the Fast DDS profile of ``edt transfer`` (participant lease
5 s: ``FASTDDS_DEFAULT_PROFILES_FILE`` set to edt_tools' installed ``config/fastdds_profile.xml``,
unless the environment names a profile already). ``ros2 launch edt_bringup transfer.launch.py
--show-args`` lists the arguments.

The plant, the guidance and the controller are managed nodes: ``edt_tools lifecycle_manager``
configures and then activates them in its order (guidance, current_controller, plant:
``lifecycle_manager.BRING_UP_ORDER``) through their lifecycle services, and brings up again one
that restarted; a node that refuses its configuration ends the manager with one line naming it and
the reason, and the launch with it. When the goal sender exits, the manager alone is sent SIGINT:
it deactivates and shuts the nodes down in the reverse order, and its exit shuts the launch down.
"""

import os
import signal
import tempfile
import time

import yaml
from launch import LaunchDescription
from launch.actions import (
    DeclareLaunchArgument,
    EmitEvent,
    ExecuteProcess,
    LogInfo,
    OpaqueFunction,
    RegisterEventHandler,
    SetEnvironmentVariable,
)
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown, matches_action
from launch.events.process import SignalProcess
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

ARGUMENTS = (
    # (name, default, description)
    ("scenario", "orbit_raising", "shipped scenario: orbit_raising, inclination_change or landsat"),
    ("scenario_file", "", "a scenario YAML file instead of a shipped scenario"),
    ("record", "false", "true: record the edt topics with ros2 bag record -s mcap --use-sim-time"),
    ("bag", "", "bag directory for record:=true (default: ./edt_<scenario>_<date>-<time>)"),
    ("namespace", "edt", "ROS namespace of the graph"),
    ("control_period", "10.0", "control period of the plant [s]"),
    ("segments", "0", "guidance segments N; 0: the scenario's"),
    ("log_level", "info", "ROS log level of the nodes: debug, info, warn, error or fatal"),
    ("send_goal", "true", "false: start the nodes only (send a Transfer goal yourself)"),
)

NODES = (
    # (package, executable, node name, parameter file in share/<package>/config)
    ("edt_sim", "plant", "plant", "plant.yaml"),
    ("edt_guidance", "guidance", "guidance", "guidance.yaml"),
    ("edt_guidance", "current_controller", "current_controller", "current_controller.yaml"),
)
GOAL_SENDER = ("edt_tools", "send_goal", "send_goal", "send_goal.yaml")
MANAGER = ("edt_tools", "lifecycle_manager", "lifecycle_manager")

RECORD_COMMAND = ("ros2", "bag", "record", "-s", "mcap", "--use-sim-time")


def _true(text: str) -> bool:
    value = text.strip().lower()
    if value not in ("true", "false", "1", "0", "yes", "no"):
        raise ValueError(f"expected true or false, got {text!r}")
    return value in ("true", "1", "yes")


def _config(package: str, name: str) -> str:
    from ament_index_python.packages import get_package_share_directory

    return os.path.join(get_package_share_directory(package), "config", name)


def _setup(context, *args, **kwargs) -> list:
    from edt_tools.graph.lifecycle_manager import BRING_UP_ORDER
    from edt_tools.graph.parameters import launch_overlays, record_qos_overrides, record_topics
    from edt_tools.graph.processes import FAST_DDS_PROFILE_ENV, fast_dds_profile

    arg = {name: LaunchConfiguration(name).perform(context) for name, _default, _doc in ARGUMENTS}
    namespace = "/" + arg["namespace"].strip("/")
    record = _true(arg["record"])
    overlays = launch_overlays(arg["scenario"], arg["scenario_file"], float(arg["control_period"]),
                               int(arg["segments"]), record)
    ros_args = ["--log-level", arg["log_level"]]
    actions: list = []
    if not os.environ.get(FAST_DDS_PROFILE_ENV):  # a profile the user names wins
        actions.append(SetEnvironmentVariable(FAST_DDS_PROFILE_ENV, str(fast_dds_profile())))
    for package, executable, name, config in NODES:
        actions.append(Node(package=package, executable=executable, name=name, namespace=namespace,
                            parameters=[_config(package, config), overlays[name]],
                            ros_arguments=ros_args, output="screen", emulate_tty=True))
    package, executable, name = MANAGER
    manager = Node(package=package, executable=executable, name=name, namespace=namespace,
                   parameters=[{"node_names": list(BRING_UP_ORDER),
                                "record_wait_s": 10.0 if record else 0.0}],
                   ros_arguments=ros_args,
                   output="screen", emulate_tty=True)
    actions.append(manager)

    def on_manager_exit(event, _context) -> list:
        reason = f"lifecycle_manager exited with code {event.returncode} (the nodes are down)"
        return [LogInfo(msg=reason), EmitEvent(event=Shutdown(reason=reason))]

    actions.append(RegisterEventHandler(OnProcessExit(target_action=manager, on_exit=on_manager_exit)))
    if record:
        scenario = os.path.splitext(os.path.basename(arg["scenario_file"]))[0] or arg["scenario"]
        bag = arg["bag"] or f"edt_{scenario}_{time.strftime('%Y%m%d-%H%M%S')}"
        fd, qos_file = tempfile.mkstemp(prefix="edt_record_qos_", suffix=".yaml")
        with os.fdopen(fd, "w") as stream:
            yaml.safe_dump(record_qos_overrides(namespace), stream, sort_keys=False)
        actions.append(LogInfo(msg=f"recording {', '.join(record_topics(namespace))} to {bag}"))
        actions.append(ExecuteProcess(
            cmd=[*RECORD_COMMAND, "-o", bag, "--qos-profile-overrides-path", qos_file,
                 "--topics", *record_topics(namespace)],
            output="screen", name="ros2_bag_record", sigterm_timeout="20"))
    if _true(arg["send_goal"]):
        package, executable, name, config = GOAL_SENDER
        goal = Node(package=package, executable=executable, name=name, namespace=namespace,
                    parameters=[_config(package, config), overlays[name]], ros_arguments=ros_args,
                    output="screen", emulate_tty=True)
        actions.append(goal)

        def on_goal_exit(event, _context) -> list:
            reason = (f"send_goal exited with code {event.returncode} (0: transfer complete); "
                      "shutting the nodes down in reverse order")
            return [LogInfo(msg=reason), EmitEvent(event=SignalProcess(
                signal_number=signal.SIGINT, process_matcher=matches_action(manager)))]

        actions.append(RegisterEventHandler(OnProcessExit(target_action=goal, on_exit=on_goal_exit)))
    return actions


def generate_launch_description() -> LaunchDescription:
    declared = [DeclareLaunchArgument(name, default_value=default, description=doc)
                for name, default, doc in ARGUMENTS]
    return LaunchDescription([*declared, OpaqueFunction(function=_setup)])
