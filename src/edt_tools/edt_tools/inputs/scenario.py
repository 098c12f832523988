"""Scenario files: the documented YAML format users write, loaded and validated into a Scenario.

Format (every key documented in the README; unknown keys are rejected)::

    name: orbit_raising                       # optional, defaults to the file stem
    vehicle: {mass_kg: 1000, tether_length_km: 15, current_limit_A: 5}   # all optional
    initial: {a_km: 6878, e: 0.02, i_deg: 30, raan_deg: 0, argp_deg: 30, nu_deg: 0}
    change: {a_km: 200, e: 0, i_deg: 0, raan_deg: 0, argp_deg: 0}  # or target: {...}, not both
    # target: {a_km: ..., ..., epoch_utc: "2002-12-01T00:00:00Z"}: another satellite's mean
    # elements at its own epoch, moved to the scenario's epoch with the J2 secular rates
    guidance: {segments: 5, matrix: corrected, grid_step_deg: 1,     # all optional
               mode: paper, overdrive: 1,   # mode paper | precise; overdrive K >= 1 or inf
               law: eq11}                   # eq11 | costate (precise only; K its gain)
    description: free text                    # optional
    environment: {gravity: j2, field: igrf, plasma: corotating, ...}  # optional, see environment_config
    onboard: {field: tilted_dipole, tether_resistance_ohm: 250}   # optional: what the flight
                                              # software believes; any vehicle or environment key
    navigation: {position_sigma_m: 10, period_s: 10}   # optional: the sensor, see navigation_config
    libration: {pitch_limit_deg: 20, roll_limit_deg: 15}  # optional: the envelope, see libration_config

``vehicle`` and ``environment`` are the truth the plant flies. ``onboard`` describes the model the
guidance and the controller use instead; a key it leaves out takes the truth's value (a new
``field`` drops the truth's field-specific keys), and without it the onboard model is the truth.

Missing keys of ``change`` are 0; missing keys of ``target`` are the initial value. Files are read
with the bounds of ``bounded_yaml`` (size, nesting, aliases, duplicate keys); values are checked
against the documented bounds of ``limits`` (the plant node's parameter ranges).
"""

import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from edt_core.bounded_text import bounded_repr
from edt_core.guidance.change_base import changes_mean_elements, mean_change_base
from edt_core.guidance.paper.averaged_matrix import MATRIX_VARIANTS
from edt_core.guidance.request import (
    GUIDANCE_MODES,
    GuidanceOptions,
    GuidanceRequestError,
    LawKind,
    parse_overdrive,
)
from edt_core.guidance.request_checks import segments_problem
from edt_core.guidance.target import Target
from edt_core.onboard.flight_software import Onboard
from edt_core.physics.attitude_sensor import AttitudeSensorConfig
from edt_core.physics.constants import MU_EARTH_KM3_S2
from edt_core.physics.elements import elements_from_degrees
from edt_core.physics.environment import Environment
from edt_core.physics.gravity import j2_secular_rates
from edt_core.physics.libration import Libration
from edt_core.physics.navigation import NavigationConfig
from edt_core.physics.orbit_checks import OrbitFields, orbit_problem, target_problem
from edt_core.physics.plant import Vehicle

from edt_tools.inputs import bounded_yaml, environment_config, libration_config, limits, navigation_config
from edt_tools.inputs.dispersions import Dispersions, parse_dispersions
from edt_tools.inputs.libration_config import LibrationEnvelope

ELEMENT_KEYS: tuple[str, ...] = ("a_km", "e", "i_deg", "raan_deg", "argp_deg")
TOP_KEYS = {"name", "description", "vehicle", "initial", "change", "target", "guidance",
            "environment", "onboard", "dispersions", "navigation", "libration"}
VEHICLE_KEYS = ({"mass_kg", "tether_length_km", "current_limit_A"} | environment_config.CIRCUIT_KEYS
                | libration_config.MASS_KEYS)
ONBOARD_KEYS = VEHICLE_KEYS | environment_config.ENVIRONMENT_KEYS
FIELD_SPECIFIC_KEYS = {"tilt_deg", "longitude_deg", "igrf_degree"}
GUIDANCE_KEYS = {"segments", "matrix", "grid_step_deg", "free", "mode", "overdrive", "law"}
ANGLE_KEYS = {"raan_deg", "argp_deg", "nu_deg"}
VEHICLE_BOUNDS = {"mass_kg": (limits.MASS_KG, "kg"), "tether_length_km": (limits.TETHER_LENGTH_KM, "km"),
                  "current_limit_A": (limits.CURRENT_LIMIT_A, "A")}


class ScenarioError(ValueError):
    """Invalid scenario input; the message starts with the dotted name of the field at fault."""


@dataclass(frozen=True)
class Scenario:
    """A validated transfer request, in the core's units (km, rad)."""

    name: str
    vehicle: Vehicle
    initial: np.ndarray
    """[a_km, e, i, Omega, omega, nu] (rad)."""
    target: Target
    segments: int = 1
    options: GuidanceOptions = field(default_factory=GuidanceOptions)
    initial_deg: tuple[float, float, float, float, float, float] = (0.0,) * 6
    """The initial elements as written (a_km, e, i_deg, raan_deg, argp_deg, nu_deg): node
    parameters carry these, so the graph's plant starts from bit-identical radians."""
    environment: Environment = field(default_factory=Environment)
    """The plant's environment (default: the paper's ideal model)."""
    free: tuple[str, ...] = ()
    """Target elements left free (``argp``, ``raan``) by the environment-aware guidance."""
    target_epoch_utc: str | None = None
    """The epoch the target's elements were given at (``target.epoch_utc``); None: the scenario's.
    ``target`` holds them moved to the scenario's epoch (:func:`target_at_scenario_epoch`)."""
    target_at_epoch: np.ndarray | None = None
    """The target's elements [a, e, i, Omega, omega] as given at ``target_epoch_utc``."""
    change_from: str | None = None
    """What ``change:`` was added to (:data:`MEAN` or :data:`OSCULATING` initial elements); None:
    the scenario gives a ``target:``."""
    change_base: tuple | None = None
    """The elements ``change:`` was added to, (a_km, e, i_deg, raan_deg, argp_deg) (:meth:`change_base_deg`
    at the initial true anomaly); None: the scenario gives a ``target:``."""

    def change_base_deg(self, nu_deg: float) -> tuple:
        """What a ``change:`` is added to for the initial elements as written started at
        ``nu_deg``: (a_km, e, i_deg, raan_deg, argp_deg), the mean ones when :attr:`change_from`
        is :data:`MEAN`."""
        if self.change_from != MEAN:
            return tuple(self.initial_deg[:5])
        initial = elements_from_degrees(*self.initial_deg[:5], nu_deg)
        return initial_mean_deg(initial, self.vehicle, self.environment)
    onboard_override: Onboard | None = None
    """The ``onboard:`` block's model; None: the flight software's model is the truth."""
    dispersions: Dispersions | None = None
    """The ``dispersions:`` block (campaigns, ``simulate --run K``); a flight ignores it."""
    navigation: NavigationConfig | None = None
    """The ``navigation:`` block's sensor; None: the flight software sees the truth's state."""
    libration: Libration | None = None
    """``environment.libration``: the truth's librating tether; None: along the vertical."""
    envelope: LibrationEnvelope | None = None
    """The top-level ``libration:`` block: the controller's envelope; None: no shaping."""
    attitude_sensor: AttitudeSensorConfig | None = None
    """The ``navigation:`` block's ``libration_*`` keys; None: the sensor's defaults."""

    @property
    def onboard(self) -> Onboard:
        """The flight software's model: ``onboard_override``, else the truth itself."""
        if self.onboard_override is not None:
            return self.onboard_override
        return Onboard(self.vehicle, self.environment)

    @property
    def is_realistic(self) -> bool:
        """True if the flight leaves the paper's ideal setting (an environment other than point
        gravity and the aligned dipole, a power limit, free elements, an onboard model of its own or
        navigation): its result carries the realistic figures (EMF, power, mean errors)."""
        return (not self.environment.is_ideal or self.vehicle.power_limit_w < math.inf
                or bool(self.free) or self.onboard_override is not None or self.navigation is not None
                or self.options.law == LawKind.COSTATE)


def _number(value: Any, where: str) -> float:
    try:
        return limits.finite_number(value, where)
    except ValueError as err:
        raise ScenarioError(str(err)) from None


def _in_range(value: float, bounds: tuple[float, float], where: str, unit: str) -> float:
    try:
        limits.check_range(value, bounds, where, unit)
    except ValueError as err:
        raise ScenarioError(str(err)) from None
    return value


def _key_name(key: Any) -> str:
    """A key as a field name: a string without quotes, anything else as its (bounded) repr."""
    text = bounded_repr(key)
    return text[1:-1] if isinstance(key, str) else text


def _mapping(data: dict, key: str, allowed: set[str], required: bool) -> dict:
    if key not in data:
        if required:
            raise ScenarioError(f"{key}: missing (required)")
        return {}
    value = data[key]
    if not isinstance(value, dict):
        raise ScenarioError(f"{key}: must be a mapping, got {type(value).__name__}")
    unknown = sorted(set(value) - allowed, key=str)
    if unknown:
        raise ScenarioError(f"{key}.{_key_name(unknown[0])}: unknown key "
                            f"(allowed: {', '.join(sorted(allowed))})")
    return value


def _check_orbit(problem: str | None) -> None:
    """Raise an :mod:`orbit_checks` problem as a ScenarioError."""
    if problem is not None:
        raise ScenarioError(problem)


def _elements(block: dict, prefix: str, keys: tuple[str, ...], defaults: dict) -> list[float]:
    out = []
    for key in keys:
        if key in block:
            value = _number(block[key], f"{prefix}.{key}")
            if key in ANGLE_KEYS:
                _in_range(value, (-limits.MAX_ANGLE_DEG, limits.MAX_ANGLE_DEG), f"{prefix}.{key}", "deg")
            out.append(value)
        elif key in defaults:
            out.append(defaults[key])
        else:
            raise ScenarioError(f"{prefix}.{key}: missing (required)")
    return out


def _vehicle_and_environment(veh: dict, environment_block: Any) -> tuple[Vehicle, Environment]:
    """The ``vehicle:`` mapping (keys checked) and the ``environment:`` value, validated."""
    values = {}
    for key, default in (("mass_kg", Vehicle.mass_kg), ("tether_length_km", Vehicle.tether_length_km),
                         ("current_limit_A", Vehicle.current_limit_a)):
        value = _number(veh[key], f"vehicle.{key}") if key in veh else default
        if value <= 0.0:
            raise ScenarioError(f"vehicle.{key}: must be > 0, got {value}")
        bounds, unit = VEHICLE_BOUNDS[key]
        values[key] = _in_range(value, bounds, f"vehicle.{key}", unit)
    if isinstance(environment_block, dict):  # the attitude model is the truth's, apart (libration_config)
        environment_block = {k: v for k, v in environment_block.items() if k != "libration"}
    try:
        circuit = environment_config.circuit_from_dict(veh)
        environment = environment_config.environment_from_dict(environment_block)
    except ValueError as err:
        raise ScenarioError(str(err)) from None
    return Vehicle(values["mass_kg"], values["tether_length_km"], values["current_limit_A"],
                   **circuit), environment


def _onboard(data: dict, truth_vehicle: dict) -> Onboard | None:
    """The ``onboard:`` block over the truth's ``vehicle:`` and ``environment:`` keys; errors name
    ``onboard.<key>``."""
    block = _mapping(data, "onboard", ONBOARD_KEYS, required=False)
    if "onboard" not in data:
        return None
    truth_env = data.get("environment") if isinstance(data.get("environment"), dict) else {}
    environment = {k: v for k, v in truth_env.items()
                   if not ("field" in block and k in FIELD_SPECIFIC_KEYS)}
    environment.update({k: v for k, v in block.items() if k in environment_config.ENVIRONMENT_KEYS})
    vehicle = dict(truth_vehicle, **{k: v for k, v in block.items() if k in VEHICLE_KEYS})
    try:
        return Onboard(*_vehicle_and_environment(vehicle, environment))
    except ScenarioError as err:
        text = str(err)
        for prefix in ("vehicle.", "environment."):
            if text.startswith(prefix):
                text = "onboard." + text[len(prefix):]
        raise ScenarioError(text) from None


def scenario_from_dict(data: Any, default_name: str = "scenario") -> Scenario:
    """Validate a parsed scenario mapping; raise :class:`ScenarioError` naming the field."""
    if not isinstance(data, dict):
        raise ScenarioError(f"scenario: must be a mapping, got {type(data).__name__}")
    unknown = sorted(set(data) - TOP_KEYS, key=str)
    if unknown:
        raise ScenarioError(f"{_key_name(unknown[0])}: unknown key "
                            f"(allowed: {', '.join(sorted(TOP_KEYS))})")
    name = data.get("name", default_name)
    if not isinstance(name, str) or not name:
        raise ScenarioError(f"name: must be a non-empty string, got {bounded_repr(name)}")
    if not name.isprintable():
        raise ScenarioError(f"name: must be printable (no control characters), got {bounded_repr(name)}")
    veh = _mapping(data, "vehicle", VEHICLE_KEYS, required=False)
    vehicle, environment = _vehicle_and_environment(veh, data.get("environment"))
    onboard = _onboard(data, veh)
    try:
        env_block = data.get("environment")
        libration = libration_config.libration_from_dict(
            env_block.get("libration") if isinstance(env_block, dict) else None, veh, vehicle.mass_kg)
        envelope = libration_config.envelope_from_dict(data.get("libration"))
    except ValueError as err:
        raise ScenarioError(str(err)) from None
    if envelope is not None and libration is None:
        raise ScenarioError("libration: an envelope needs a librating truth (environment.libration)")
    try:
        disp = parse_dispersions(data.get("dispersions"))
        onboard_field = (onboard or Onboard(vehicle, environment)).environment.field
        if disp is not None and disp.onboard_igrf_degrees and onboard_field != "igrf":
            raise ValueError(f"dispersions.onboard_igrf_degree: the onboard field is {onboard_field}, "
                             "not igrf (give onboard: {field: igrf} to draw its degree)")
        nav_block = data.get("navigation")
        attitude_sensor = None
        if isinstance(nav_block, dict):  # the attitude sensor's keys apart (libration_config)
            attitude_sensor = libration_config.attitude_sensor_from_dict(nav_block)
            nav_block = {k: v for k, v in nav_block.items() if k not in libration_config.SENSOR_BOUNDS}
        navigation = navigation_config.navigation_from_dict(nav_block) if "navigation" in data else None
    except ValueError as err:
        raise ScenarioError(str(err)) from None
    try:
        free = environment_config.free_from_value(
            (data.get("guidance") or {}).get("free") if isinstance(data.get("guidance"), dict) else None)
    except ValueError as err:
        raise ScenarioError(str(err)) from None
    initial_keys = ELEMENT_KEYS + ("nu_deg",)
    init = _mapping(data, "initial", set(initial_keys), required=True)
    a0, e0, i0, raan0, argp0, nu0 = _elements(init, "initial", initial_keys, {"nu_deg": 0.0})
    initial = elements_from_degrees(a0, e0, i0, raan0, argp0, nu0)
    _check_orbit(orbit_problem(a0, e0, initial[2], OrbitFields(prefix="initial.")))
    guid = _mapping(data, "guidance", GUIDANCE_KEYS, required=False)
    segments = guid.get("segments", 1)
    if isinstance(segments, bool) or not isinstance(segments, int):
        raise ScenarioError(f"guidance.segments: must be an integer, got {bounded_repr(segments)}")
    problem = segments_problem(segments, "guidance.segments")
    if problem is not None:
        raise ScenarioError(problem)
    matrix = guid.get("matrix", "corrected")
    if not isinstance(matrix, str) or matrix not in MATRIX_VARIANTS:
        raise ScenarioError(f"guidance.matrix: must be one of {', '.join(MATRIX_VARIANTS)}, "
                            f"got {bounded_repr(matrix)}")
    step_deg = _number(guid.get("grid_step_deg", 1.0), "guidance.grid_step_deg")
    if not limits.MIN_GRID_STEP_DEG <= step_deg <= 30.0:
        raise ScenarioError(f"guidance.grid_step_deg: must be in [{limits.MIN_GRID_STEP_DEG:g}, 30], "
                            f"got {step_deg}")
    mode = guid.get("mode", "paper")
    if not isinstance(mode, str) or mode not in GUIDANCE_MODES:
        raise ScenarioError(f"guidance.mode: must be one of {', '.join(GUIDANCE_MODES)}, "
                            f"got {bounded_repr(mode)}")
    try:
        overdrive = parse_overdrive(guid.get("overdrive", 1.0))
        options = GuidanceOptions(matrix=matrix, grid_step_rad=math.radians(step_deg), mode=mode,
                                  overdrive=overdrive, law=guid.get("law", LawKind.EQ11))
    except GuidanceRequestError as err:
        raise ScenarioError(f"guidance.{err}") from None
    if ("change" in data) == ("target" in data):
        raise ScenarioError("change: give exactly one of 'change' and 'target'")
    key = "change" if "change" in data else "target"
    block = _mapping(data, key, set(ELEMENT_KEYS) | ({"epoch_utc"} if key == "target" else set()),
                     required=True)
    change_from = base = None
    if key == "change":
        values = _elements(block, key, ELEMENT_KEYS, dict.fromkeys(ELEMENT_KEYS, 0.0))
        base = (a0, e0, i0, raan0, argp0)
        if changes_mean_elements(environment.gravity, mode):
            change_from = MEAN
            base = initial_mean_deg(initial, vehicle, environment)
        else:
            change_from = OSCULATING
        tgt = [b + v for b, v in zip(base, values, strict=True)]
    else:
        initial_values = dict(zip(ELEMENT_KEYS, (a0, e0, i0, raan0, argp0), strict=True))
        tgt = _elements(block, key, ELEMENT_KEYS, initial_values)
    target_rad = elements_from_degrees(*tgt, 0.0)[:5]
    _check_orbit(target_problem((tgt[0], tgt[1], target_rad[2]), prefix=f"{key}.", inclination_field="i_deg"))
    target_epoch, target_at_epoch = None, None
    if "epoch_utc" in block:
        try:
            target_epoch, offset_s = environment_config.epoch_offset_s(block["epoch_utc"], "target.epoch_utc",
                                                                       environment)
        except ValueError as err:
            raise ScenarioError(str(err)) from None
        target_at_epoch = target_rad
        target_rad = target_at_scenario_epoch(target_rad, offset_s, environment)
    return Scenario(name=name, vehicle=vehicle, initial=initial, environment=environment, free=free,
                    initial_deg=(a0, e0, i0, raan0, argp0, nu0), target=Target(target_rad),
                    segments=segments, target_epoch_utc=target_epoch, target_at_epoch=target_at_epoch,
                    onboard_override=onboard, dispersions=disp, navigation=navigation, options=options,
                    change_from=change_from, change_base=base, libration=libration, envelope=envelope,
                    attitude_sensor=attitude_sensor)


MEAN, OSCULATING = "mean", "osculating"
"""What a ``change:`` is added to: the initial mean or osculating elements (``change_base``)."""


def initial_mean_deg(initial: np.ndarray, vehicle: Vehicle, environment: Environment) -> tuple:
    """The truth's mean elements of the initial state (a_km, e, i_deg, raan_deg, argp_deg)."""
    from edt_core.guidance.onboard_model import PlantModel
    from edt_core.physics.elements import elements_to_cartesian

    model = PlantModel.build(environment, vehicle.mass_kg, vehicle.tether_length_km,
                             vehicle.current_limit_a, vehicle.resistance_ohm, vehicle.power_limit_w)
    r_km, v_km_s = elements_to_cartesian(np.asarray(initial, dtype=float), MU_EARTH_KM3_S2)
    mean = mean_change_base(np.concatenate([r_km, v_km_s]), 0.0, model.params, model.env, initial)
    return (float(mean[0]), float(mean[1]), *(math.degrees(x) for x in mean[2:5]))


def target_at_scenario_epoch(elements: np.ndarray, epoch_offset_s: float,
                             environment: Environment) -> np.ndarray:
    """The target's mean elements [a, e, i, Omega, omega] given ``epoch_offset_s`` after the
    scenario's epoch (negative: before), moved to the scenario's epoch (t = 0) with the
    first-order J2 secular rates of Omega and omega (``gravity.j2_secular_rates``; a, e and i have
    none). Without J2 the orbit does not drift: the elements as given. From t = 0 on, the guidance
    moves them on with the same rates (``onboard_model.MovingTarget``), so the target at any time t
    is the given elements plus the rates times (t - epoch), the same to rounding."""
    out = np.array(elements[:5], dtype=float)
    if environment.gravity != "j2":
        return out
    raan_rate, argp_rate, _ = j2_secular_rates(out[0], out[1], out[2], MU_EARTH_KM3_S2)
    out[3] = (out[3] - raan_rate * epoch_offset_s) % (2.0 * math.pi)
    out[4] = (out[4] - argp_rate * epoch_offset_s) % (2.0 * math.pi)
    return out


def shipped_scenarios() -> list[str]:
    """Names of the scenarios shipped with the project."""
    folder = resources.files("edt_tools.inputs") / "scenarios"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".yaml"))


def load_scenario(name: str | None = None, path: str | Path | None = None) -> Scenario:
    """Load a shipped scenario by name or a user's file by path."""
    data, stem = load_scenario_data(name, path)
    return scenario_from_dict(data, default_name=stem)


def load_scenario_data(name: str | None = None, path: str | Path | None = None) -> tuple[Any, str]:
    """(the parsed mapping, the default name) of a shipped scenario or a user's file, unvalidated."""
    if (name is None) == (path is None):
        raise ScenarioError("scenario: give exactly one of a scenario name and a config file")
    if name is not None:
        if name not in shipped_scenarios():
            shipped = ", ".join(shipped_scenarios())
            raise ScenarioError(f"scenario: unknown name {bounded_repr(name)} (shipped: {shipped})")
        text = (resources.files("edt_tools.inputs") / "scenarios" / f"{name}.yaml").read_text()
        stem = name
    try:
        if name is None:
            stem = Path(path).stem
            text = bounded_yaml.read_text(path, "config")
        data = bounded_yaml.load(text, "config")
    except bounded_yaml.YamlInputError as err:
        raise ScenarioError(str(err)) from None
    return data, stem
