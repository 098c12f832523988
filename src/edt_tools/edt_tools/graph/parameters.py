"""Node parameter files: the shipped defaults and the overlay a scenario puts on top of them.

Every node has one ROS 2 parameter file in its package's ``config/`` folder, installed to
``share/<package>/config/<node>.yaml`` and keyed ``/**/<node>`` so that it applies under any
namespace. The shipped values fly the ``orbit_raising`` scenario at a 10 s control period. A
scenario is a small overlay on those files (:func:`scenario_overlay`, mapping
:data:`SCENARIO_MAPPING`); ``edt transfer`` writes shipped + overlay as one file per node next to
the node logs, the launch file passes ``[shipped file, overlay]`` to each node, and the compose
file uses the shipped files as they are (orbit raising).
"""

import math
import os
from pathlib import Path
from typing import Any

import yaml
from edt_core.physics.environment import Environment
from edt_core.physics.plant import Vehicle
from edt_ros.environment_parameters import tether_values
from edt_ros.libration_parameters import envelope_values, libration_values
from edt_ros.navigation_parameters import navigation_parameters

from edt_tools.graph.graph_truth import check_graph_scenario
from edt_tools.inputs import bounded_yaml
from edt_tools.inputs.scenario import Scenario

NODE_FILES: dict[str, tuple[str, str]] = {
    "plant": ("edt_sim", "plant.yaml"),
    "guidance": ("edt_guidance", "guidance.yaml"),
    "current_controller": ("edt_guidance", "current_controller.yaml"),
    "recorder": ("edt_tools", "recorder.yaml"),
    "send_goal": ("edt_tools", "send_goal.yaml"),
}
"""Node name -> (package, file name under ``share/<package>/config``)."""

RECORD_QOS_FILE = ("edt_tools", "record_qos.yaml")
"""QoS overrides for ``ros2 bag record`` of the ``/edt`` topics (keep-all, like the nodes)."""

SCENARIO_MAPPING: list[tuple[str, str, str, str]] = [
    ("initial.a_km", "plant", "initial_a_km", "km"),
    ("initial.e", "plant", "initial_e", "-"),
    ("initial.i_deg", "plant", "initial_inclination_deg", "deg"),
    ("initial.raan_deg", "plant", "initial_raan_deg", "deg"),
    ("initial.argp_deg", "plant", "initial_argp_deg", "deg"),
    ("initial.nu_deg", "plant", "initial_nu_deg", "deg"),
    ("vehicle.mass_kg", "plant", "mass_kg", "kg"),
    ("vehicle.mass_kg", "guidance", "mass_kg", "kg"),
    ("vehicle.tether_length_km", "plant", "tether_length_km", "km"),
    ("vehicle.tether_length_km", "guidance", "tether_length_km", "km"),
    ("vehicle.current_limit_A", "plant", "current_limit_a", "A"),
    ("vehicle.current_limit_A", "current_controller", "current_limit_a", "A"),
    ("vehicle.current_limit_A", "guidance", "current_limit_a", "A"),
    ("guidance.matrix", "guidance", "matrix", "-"),
    ("guidance.grid_step_deg", "guidance", "grid_step_deg", "deg"),
    ("guidance.free (comma-separated)", "guidance", "free_elements", "-"),
    ("(--control-period, default 10 s)", "plant", "control_period_s", "s"),
    ("environment.gravity", "*", "env_gravity", "-"),
    ("environment.field", "*", "env_field", "-"),
    ("environment.tilt_deg", "*", "env_tilt_deg", "deg"),
    ("environment.longitude_deg", "*", "env_longitude_deg", "deg"),
    ("environment.igrf_degree", "*", "env_igrf_degree", "-"),
    ("environment.epoch_utc", "*", "env_epoch_utc", "-"),
    ("environment.plasma", "*", "env_plasma", "-"),
    ("vehicle.tether_resistance_ohm (absent: -1, from the length)", "*", "tether_resistance_ohm", "ohm"),
    ("vehicle.power_limit_W (absent: 0, none)", "*", "power_limit_w", "W"),
    ("environment.ionosphere", "*", "env_ionosphere", "-"),
    ("environment.atmosphere", "*", "env_atmosphere", "-"),
    ("environment.space_weather.f107_sfu", "*", "env_f107_sfu", "sfu"),
    ("environment.space_weather.f107a_sfu", "*", "env_f107a_sfu", "sfu"),
    ("environment.space_weather.ap", "*", "env_ap", "-"),
    ("vehicle.tether.width_mm (absent: 0, the default tape)", "*", "tether_width_mm", "mm"),
    ("vehicle.tether.thickness_mm", "*", "tether_thickness_mm", "mm"),
    ("vehicle.tether.conductivity_S_m", "*", "tether_conductivity_s_m", "S/m"),
    ("vehicle.tether.emitter_drop_V", "*", "emitter_drop_v", "V"),
    ("vehicle.drag_area_m2", "*", "drag_area_m2", "m^2"),
    ("vehicle.drag_coefficient", "*", "drag_coefficient", "-"),
    ("vehicle.mass_kg, vehicle.tether_length_km", "*", "mass_kg, tether_length_km", "kg, km"),
    ("environment.libration (absent: false)", "plant", "libration_enabled", "-"),
    ("vehicle.tip_mass_kg", "plant", "tip_mass_kg", "kg"),
    ("vehicle.tether_mass_kg", "plant", "tether_mass_kg", "kg"),
    ("environment.libration.pitch_deg", "plant", "libration_pitch_rad", "rad"),
    ("environment.libration.roll_deg", "plant", "libration_roll_rad", "rad"),
    ("environment.libration.pitch_rate_deg_s", "plant", "libration_pitch_rate_rad_s", "rad/s"),
    ("environment.libration.roll_rate_deg_s", "plant", "libration_roll_rate_rad_s", "rad/s"),
    ("navigation.libration_angle_sigma_deg", "plant", "libration_angle_sigma_rad", "rad"),
    ("navigation.libration_rate_sigma_deg_s", "plant", "libration_rate_sigma_rad_s", "rad/s"),
    ("navigation.libration_period_s", "plant", "libration_period_s", "s"),
    ("libration.pitch_limit_deg (absent: 0, no shaping)", "current_controller", "envelope_pitch_limit_rad",
     "rad"),
    ("libration.roll_limit_deg", "current_controller", "envelope_roll_limit_rad", "rad"),
    ("vehicle.tip_mass_kg, vehicle.tether_mass_kg (the first moment's sign)", "current_controller",
     "libration_moment_sign", "-"),
    ("target / change, guidance.segments, vehicle.current_limit_A", "send_goal", "scenario", "-"),
]
"""(scenario key, node, parameter, unit): where each scenario value goes; node ``*``: every node
whose shipped parameter file declares the parameter (:data:`SHARED_KEYS`). The goal fields
(target or change, segments, current limit, guidance mode, overdrive) are not node parameters: the
goal sender reads them from the scenario named by its ``scenario`` parameter and sends them in
the ``Transfer`` goal."""

SHARED_KEYS = ("mass_kg", "tether_length_km", "env_gravity", "env_field", "env_tilt_deg",
               "env_longitude_deg", "env_igrf_degree", "env_epoch_utc", "env_plasma",
               "tether_resistance_ohm", "power_limit_w", "env_ionosphere", "env_atmosphere",
               "env_f107_sfu", "env_f107a_sfu", "env_ap", "tether_width_mm", "tether_thickness_mm",
               "tether_conductivity_s_m", "emitter_drop_v", "drag_area_m2", "drag_coefficient")
"""Scenario values that go to every node declaring them (the plant's model and what the
controller and guidance assume of it)."""


class ParameterFileError(ValueError):
    """A parameter file that is not in the expected ROS 2 layout."""


def node_key(node: str) -> str:
    """The top-level key of a node's parameter file: the node under any namespace."""
    return f"/**/{node}"


def shipped_file(node: str) -> Path:
    """The installed parameter file of ``node`` (falls back to the source tree)."""
    package, name = NODE_FILES[node]
    return package_config(package, name)


def package_config(package: str, name: str) -> Path:
    """``share/<package>/config/<name>`` of the installed package, else the source tree's."""
    for prefix in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        if prefix:
            candidate = Path(prefix) / "share" / package / "config" / name
            if candidate.is_file():
                return candidate
    source = Path(__file__).resolve().parents[3] / package / "config" / name
    if source.is_file():
        return source
    raise FileNotFoundError(f"parameter file config/{name} of package {package} not found "
                            "(is the workspace built? run `bash ros2_ws/setup.sh`)")


def load_parameter_file(path: str | Path, node: str | None = None) -> dict[str, Any]:
    """The ``ros__parameters`` of a parameter file (of ``node``'s section when several)."""
    data = bounded_yaml.load_file(path, str(path), prefix_fields=True)
    if not isinstance(data, dict) or not data:
        raise ParameterFileError(f"{path}: not a ROS 2 parameter file (a mapping of node names)")
    sections = {key: value for key, value in data.items()
                if isinstance(value, dict) and isinstance(value.get("ros__parameters"), dict)}
    if not sections:
        raise ParameterFileError(f"{path}: no '<node>: ros__parameters:' section")
    if node is not None:
        for key in (node_key(node), node, f"/{node}", "/**"):
            if key in sections:
                return dict(sections[key]["ros__parameters"])
        raise ParameterFileError(f"{path}: no section for node {node!r} (have {', '.join(sections)})")
    if len(sections) != 1:
        raise ParameterFileError(f"{path}: several sections ({', '.join(sections)}); name the node")
    return dict(next(iter(sections.values()))["ros__parameters"])


def shipped_parameters(node: str) -> dict[str, Any]:
    return load_parameter_file(shipped_file(node), node)


def _like(reference: Any, value: Any) -> Any:
    """``value`` with the type of the shipped value (a double parameter refuses an int)."""
    if isinstance(reference, float) and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value


def overlay(base: dict[str, Any], extra: dict[str, Any]) -> dict[str, Any]:
    """``base`` updated with ``extra``, each value keeping the type of the value it replaces."""
    out = dict(base)
    for key, value in extra.items():
        out[key] = _like(base.get(key), value)
    return out


def shared_values(vehicle: Vehicle, environment: Environment) -> dict[str, Any]:
    """The :data:`SHARED_KEYS` values of a vehicle and an environment (the truth, for the plant, or
    the onboard model, for the guidance and the controller)."""
    out: dict[str, Any] = {"mass_kg": float(vehicle.mass_kg),
                           "tether_length_km": float(vehicle.tether_length_km),
                           "env_gravity": environment.gravity, "env_field": environment.field,
                           "env_tilt_deg": float(environment.tilt_deg),
                           "env_longitude_deg": float(environment.longitude_deg),
                           "env_igrf_degree": int(environment.igrf_degree),
                           "env_epoch_utc": str(environment.epoch_utc), "env_plasma": environment.plasma}
    resistance = vehicle.tether_resistance_ohm
    out["tether_resistance_ohm"] = -1.0 if resistance is None else float(resistance)
    power = vehicle.power_limit_w
    out["power_limit_w"] = 0.0 if not math.isfinite(power) else float(power)
    weather = environment.space_weather
    out |= {"env_ionosphere": environment.ionosphere, "env_atmosphere": environment.atmosphere,
            "env_f107_sfu": float(weather.f107_sfu), "env_f107a_sfu": float(weather.f107a_sfu),
            "env_ap": float(weather.ap), "drag_area_m2": float(vehicle.drag_area_m2),
            "drag_coefficient": float(vehicle.drag_coefficient), **tether_values(vehicle.tether)}
    return out


def _declares(node: str) -> set[str]:
    try:
        return set(shipped_parameters(node))
    except FileNotFoundError:
        return set()


def scenario_overlay(scenario: Scenario, control_period_s: float) -> dict[str, dict[str, Any]]:
    """The parameters a scenario sets, per node (see :data:`SCENARIO_MAPPING`)."""
    written = getattr(scenario, "initial_deg", None)
    if written is not None and any(written):
        # the values as the scenario wrote them: the plant converts them with the same function
        # as the scenario loader, so both start from bit-identical radians
        a, e, i_deg, raan_deg, argp_deg, nu_deg = (float(v) for v in written)
    else:
        a, e, i, raan, argp, nu = (float(v) for v in scenario.initial)
        i_deg, raan_deg, argp_deg, nu_deg = (math.degrees(v) for v in (i, raan, argp, nu))
    veh = scenario.vehicle
    out = {
        "plant": {"initial_a_km": a, "initial_e": e, "initial_inclination_deg": i_deg,
                  "initial_raan_deg": raan_deg, "initial_argp_deg": argp_deg, "initial_nu_deg": nu_deg,
                  "current_limit_a": float(veh.current_limit_a),
                  "control_period_s": float(control_period_s)},
        "guidance": {"current_limit_a": float(scenario.onboard.vehicle.current_limit_a),
                     "matrix": scenario.options.matrix,
                     "grid_step_deg": math.degrees(scenario.options.grid_step_rad),
                     "free_elements": ",".join(getattr(scenario, "free", ()))},
        "current_controller": {"current_limit_a": float(scenario.onboard.vehicle.current_limit_a)},
    }
    # the plant flies the truth; the flight software gets its onboard model (scenario ``onboard:``)
    onboard = scenario.onboard
    models = {"plant": shared_values(veh, scenario.environment),
              "guidance": shared_values(onboard.vehicle, onboard.environment),
              "current_controller": shared_values(onboard.vehicle, onboard.environment)}
    for node, values in out.items():
        declared = _declares(node)
        shared = models[node]
        values.update({key: shared[key] for key in SHARED_KEYS if key in shared and key in declared})
    out["plant"].update(libration_values(scenario.libration, scenario.attitude_sensor))
    out["current_controller"].update(envelope_values(scenario.envelope, scenario.libration))
    nav = scenario.navigation
    if nav is not None:  # the plant measures (the truth side); the guidance knows it is measured
        out["plant"].update(navigation_parameters(nav))
        out["guidance"]["navigation"] = True
    return out


def graph_overlay(scenario: Scenario, control_period_s: float) -> dict[str, dict[str, Any]]:
    """:func:`scenario_overlay`, refused (ScenarioError naming the key) when the nodes would build
    from it a truth or an onboard model other than the scenario's (``graph_truth``)."""
    out = scenario_overlay(scenario, control_period_s)
    check_graph_scenario(scenario, run_parameters(out))
    return out


def run_parameters(overlays: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Shipped parameters of each node in ``overlays`` with its overlay applied."""
    return {node: overlay(shipped_parameters(node), values) for node, values in overlays.items()}


def parameter_file_text(node: str, values: dict[str, Any], comment: str = "") -> str:
    head = "".join(f"# {line}\n" for line in comment.splitlines())
    body = yaml.safe_dump({node_key(node): {"ros__parameters": values}}, sort_keys=False)
    return head + body


def write_parameter_file(path: Path, node: str, values: dict[str, Any], comment: str = "") -> Path:
    path.write_text(parameter_file_text(node, values, comment))
    return path


MANAGED_NODES = ("plant", "guidance", "current_controller")
"""The graph's managed nodes, whose lifecycle transition events are recorded."""


def record_topics(namespace: str) -> list[str]:
    """The fully qualified edt topics ``ros2 bag record`` records under ``namespace``: the flight's,
    then the nodes' health (``/diagnostics`` and each managed node's ``transition_event``)."""
    from edt_ros.ros_common import (
        CURRENT_TOPIC,
        ELEMENTS_TOPIC,
        ELEMENTS_TRUTH_TOPIC,
        LAW_TOPIC,
        LIBRATION_TOPIC,
    )

    ns = "/" + namespace.strip("/") if namespace.strip("/") else ""
    # elements_truth carries messages only when the plant has a navigation sensor, libration only
    # when its tether librates
    return [f"{ns}/{topic}" for topic in (ELEMENTS_TOPIC, CURRENT_TOPIC, LAW_TOPIC, ELEMENTS_TRUTH_TOPIC,
                                          LIBRATION_TOPIC)] + [
        "/diagnostics", *(f"{ns}/{name}/transition_event" for name in MANAGED_NODES)]


def record_qos_overrides(namespace: str) -> dict[str, dict[str, Any]]:
    """``ros2 bag record --qos-profile-overrides-path`` content: the nodes' own QoS per topic, but
    keep-all for the latched law too (a keep-last-1 reader can lose a law that the next one
    replaces before the recorder took it; recorder_node.RECORD_LAW_QOS), and keep-all for the
    nodes' health."""
    elements, current, law, truth, libration, *health = record_topics(namespace)
    step = {"history": "keep_all", "reliability": "reliable", "durability": "volatile"}
    return {elements: dict(step), current: dict(step), libration: dict(step),
            law: {"history": "keep_all", "reliability": "reliable", "durability": "transient_local"},
            truth: dict(step), **{topic: dict(step) for topic in health}}


def launch_overlays(scenario_name: str, scenario_file: str, control_period_s: float, segments: int,
                    record: bool) -> dict[str, dict[str, Any]]:
    """What ``transfer.launch.py`` passes on top of the shipped files, per node.

    ``scenario_file`` (a path) wins over ``scenario_name``; ``segments`` 0 keeps the scenario's.
    """
    from edt_tools.inputs.scenario import load_scenario

    if scenario_file:
        scenario = load_scenario(path=scenario_file)
    else:
        scenario = load_scenario(name=scenario_name)
    out = graph_overlay(scenario, control_period_s)  # ScenarioError: the launch fails naming the key
    # guidance and controller subscribe to the elements; with record, ros2 bag record does too
    out["plant"]["expected_subscribers"] = 3 if record else 2
    if record and scenario.navigation is not None:  # ros2 bag record reads the truth too
        out["plant"]["expected_truth_subscribers"] = 1
    out["current_controller"]["expected_subscribers"] = 3 if record else 2
    if scenario.libration is not None:  # the controller reads it, and ros2 bag record with record
        out["plant"]["expected_libration_subscribers"] = 2 if record else 1
    if record:  # ros2 bag record --use-sim-time stamps what it receives with /clock
        out["plant"]["clock_period_s"] = 0.0
    out["send_goal"] = {"scenario": "" if scenario_file else scenario_name,
                        "scenario_file": scenario_file, "segments": int(segments),
                        "control_period_s": float(control_period_s)}
    return out
