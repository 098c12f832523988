"""The scenario's ``dispersions:`` block (Monte Carlo campaigns) and the ``navigation:`` keys.

Format (every key optional; unknown keys are rejected)::

    dispersions: {initial: {a_km: 0.5, e: 1.0e-4, i_deg: 0.01, raan_deg: 0.01, argp_deg: 0.5},
                  nu_deg: uniform,           # or a list of start phases [deg], one drawn per run
                  tether_length_pct: 5, tether_resistance_pct: 5, mass_pct: 0,
                  epoch_h: 0,                # the epoch moved uniformly within +- epoch_h hours
                  onboard_igrf_degree: 3,    # or a list, one drawn per run (onboard field degree)
                  f107_pct: 30, ap_pct: 50,  # the truth's space weather (F10.7 and its mean alike)
                  conductivity_pct: 5, emitter_drop_pct: 20,   # the truth's bare tether
                  goals: {argp_deg: 0.05},   # the success goals, over the defaults (GOALS)
                  libration: {pitch_deg: 2, roll_deg: 2, pitch_rate_deg_s: 1e-3, roll_rate_deg_s: 1e-3},
                  tip_mass_pct: 10, tether_mass_pct: 5,   # the librating truth's (docs/libration.md)
                  runs: 200, seed: 1}

``initial`` holds Gaussian 1-sigma values added to the initial elements (the target stays the
nominal one: a ``change:`` is taken from the nominal initial elements at the run's start phase,
their mean elements on a J2 truth with the precise guidance); the percentages are
uniform within +- that percent of the nominal value. The truth (``vehicle:``, ``environment:``,
``initial:``) varies; the onboard model keeps the nominal vehicle (it is written into the run's
``onboard:`` block). Run ``k`` of a campaign of seed ``S`` draws from
``numpy.random.SeedSequence(S, spawn_key=(k,))``, the k-th child of ``SeedSequence(S).spawn``,
so one run is reproduced alone (``edt simulate --run K --seed S``) and on any worker.

Errors are ValueError whose one-line message starts with the field (``dispersions.runs: ...``).
"""

import copy
import datetime as _dt
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from edt_core.bounded_text import bounded_repr
from edt_core.guidance import target
from edt_core.guidance.element_order import ARGP, ECC, INC, RAAN, SMA

from edt_tools.inputs import limits

INITIAL_KEYS = ("a_km", "e", "i_deg", "raan_deg", "argp_deg")
PCT_KEYS = ("tether_length_pct", "tether_resistance_pct", "mass_pct")
PLASMA_PCT_KEYS = ("f107_pct", "ap_pct", "conductivity_pct", "emitter_drop_pct")
"""Drawn after every other key, and only when one of them is given (a campaign without them draws
what it drew before they existed)."""
LIBRATION_KEYS = ("pitch_deg", "roll_deg", "pitch_rate_deg_s", "roll_rate_deg_s")
"""Gaussian 1-sigma values added to the librating truth's initial attitude."""
MASS_PCT_KEYS = ("tip_mass_pct", "tether_mass_pct")
"""Uniform +- percentages of the librating truth's tip and tether masses."""
DISPERSION_KEYS = {"initial", "nu_deg", "epoch_h", "onboard_igrf_degree", "goals", "runs", "seed",
                   "libration", *PCT_KEYS, *PLASMA_PCT_KEYS, *MASS_PCT_KEYS}
GOALS: dict[str, float] = {"a_km": target.GOALS[SMA], "e": target.GOALS[ECC],
                           "argp_deg": math.degrees(target.GOALS[ARGP]),
                           "i_deg": math.degrees(target.GOALS[INC]),
                           "raan_deg": math.degrees(target.GOALS[RAAN])}
"""|true final error| at most this (mean elements against the moving target) is a success: the
core's ``target.GOALS`` in the scenario file's units."""
MAX_RUNS = 100_000
MAX_PCT = 50.0
MAX_EPOCH_H = 24.0 * 366.0
IGRF_DEGREES = (1, 13)


@dataclass(frozen=True)
class Dispersions:
    """A validated ``dispersions:`` block."""

    initial_sigma: dict[str, float] = field(default_factory=dict)
    nu_deg: tuple[float, ...] | None = None
    """Start phases to draw from; None: uniform in [0, 360)."""
    pct: dict[str, float] = field(default_factory=dict)
    epoch_h: float = 0.0
    onboard_igrf_degrees: tuple[int, ...] = ()
    goals: dict[str, float] = field(default_factory=lambda: dict(GOALS))
    runs: int = 200
    seed: int = 1
    libration_sigma: dict[str, float] = field(default_factory=dict)
    mass_pct: dict[str, float] = field(default_factory=dict)
    """``tip_mass_pct``, ``tether_mass_pct``."""


def _mapping(value: Any, where: str, allowed: set[str] | tuple[str, ...]) -> dict:
    if not isinstance(value, dict):
        raise ValueError(f"{where}: must be a mapping, got {type(value).__name__}")
    unknown = sorted(str(k) for k in value if k not in allowed)
    if unknown:
        raise ValueError(f"{where}.{unknown[0]}: unknown key (allowed: {', '.join(sorted(allowed))})")
    return value


def _non_negative(value: Any, where: str, high: float | None = None) -> float:
    number = limits.finite_number(value, where)
    if number < 0.0:
        raise ValueError(f"{where}: must be >= 0, got {number:g}")
    if high is not None and number > high:
        raise ValueError(f"{where}: must be at most {high:g}, got {number:g}")
    return number


def _integer(value: Any, where: str, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValueError(f"{where}: must be an integer, got {bounded_repr(value)}")
    if not low <= value <= high:
        raise ValueError(f"{where}: must be in [{low}, {high}], got {bounded_repr(value)}")
    return value


def _list_or_one(value: Any, where: str) -> list:
    items = value if isinstance(value, list) else [value]
    if not items:
        raise ValueError(f"{where}: must not be an empty list")
    return items


def check_runs(value: Any, where: str) -> int:
    """A number of runs: an integer in [1, MAX_RUNS]."""
    return _integer(value, where, 1, MAX_RUNS)


def check_seed(value: Any, where: str) -> int:
    """A campaign seed: an integer in [0, 2**63)."""
    return _integer(value, where, 0, 2**63 - 1)


def parse_dispersions(value: Any) -> Dispersions | None:
    """The ``dispersions:`` value (None: no block) validated."""
    if value is None:
        return None
    block = _mapping(value, "dispersions", DISPERSION_KEYS)
    sigma = {key: _non_negative(v, f"dispersions.initial.{key}")
             for key, v in _mapping(block.get("initial", {}), "dispersions.initial", INITIAL_KEYS).items()}
    nu = block.get("nu_deg", "uniform")
    phases = None
    if nu != "uniform":
        phases = tuple(limits.finite_number(x, f"dispersions.nu_deg[{n}]")
                       for n, x in enumerate(_list_or_one(nu, "dispersions.nu_deg")))
        for n, x in enumerate(phases):
            limits.check_range(x, (-limits.MAX_ANGLE_DEG, limits.MAX_ANGLE_DEG), f"dispersions.nu_deg[{n}]",
                               "deg")
    pct = {key: _non_negative(block[key], f"dispersions.{key}", MAX_PCT)
           for key in (*PCT_KEYS, *PLASMA_PCT_KEYS) if key in block}
    degrees = ()
    if "onboard_igrf_degree" in block:
        degrees = tuple(_integer(x, f"dispersions.onboard_igrf_degree[{n}]", *IGRF_DEGREES)
                        for n, x in enumerate(_list_or_one(block["onboard_igrf_degree"],
                                                           "dispersions.onboard_igrf_degree")))
    goals = dict(GOALS)
    for key, v in _mapping(block.get("goals", {}), "dispersions.goals", tuple(GOALS)).items():
        goals[key] = limits.finite_number(v, f"dispersions.goals.{key}")
        if goals[key] <= 0.0:
            raise ValueError(f"dispersions.goals.{key}: must be > 0, got {goals[key]:g}")
    libration_sigma = {key: _non_negative(v, f"dispersions.libration.{key}") for key, v in
                       _mapping(block.get("libration", {}), "dispersions.libration", LIBRATION_KEYS).items()}
    mass_pct = {key: _non_negative(block[key], f"dispersions.{key}", MAX_PCT)
                for key in MASS_PCT_KEYS if key in block}
    return Dispersions(initial_sigma=sigma, nu_deg=phases, pct=pct, libration_sigma=libration_sigma,
                       mass_pct=mass_pct,
                       epoch_h=_non_negative(block.get("epoch_h", 0.0), "dispersions.epoch_h", MAX_EPOCH_H),
                       onboard_igrf_degrees=degrees, goals=goals,
                       runs=check_runs(block.get("runs", 200), "dispersions.runs"),
                       seed=check_seed(block.get("seed", 1), "dispersions.seed"))


def run_rng(seed: int, run: int) -> np.random.Generator:
    """The generator of run ``run`` of the campaign of ``seed`` (SeedSequence spawn key (run,))."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(run,)))


def _shift_epoch(epoch_utc: str, hours: float) -> str:
    when = _dt.datetime.fromisoformat(epoch_utc.replace("Z", "+00:00"))
    return (when + _dt.timedelta(seconds=round(hours * 3600.0))).strftime("%Y-%m-%dT%H:%M:%SZ")


def dispersed_data(data: dict, nominal: Any, disp: Dispersions, seed: int, run: int) -> tuple[dict, dict]:
    """(run ``run``'s scenario mapping, its drawn inputs) from the nominal mapping ``data`` and its
    loaded Scenario ``nominal``. The draws are made in a fixed order, whatever the block holds."""
    rng = run_rng(seed, run)
    out = copy.deepcopy(data)
    change = out.pop("change", None) if "change" in out else None
    inputs: dict[str, float] = {}
    initial = out["initial"]
    for key, nominal_value in zip(INITIAL_KEYS, nominal.initial_deg[:5], strict=True):
        draw = rng.standard_normal() * disp.initial_sigma.get(key, 0.0)
        value = float(initial.get(key, nominal_value)) + draw
        initial[key] = abs(value) if key == "e" else value
        inputs[key] = initial[key]
    phase = rng.uniform(0.0, 360.0) if disp.nu_deg is None else disp.nu_deg[rng.integers(len(disp.nu_deg))]
    initial["nu_deg"] = inputs["nu_deg"] = float(phase)
    if change is not None:  # the nominal request at the run's start phase: an injection error
        # (the Gaussian draws) does not move the goal; what the change is added to does not depend
        # on the phase either (``Scenario.change_base_deg``: the mean elements on a J2 truth)
        base = nominal.change_base_deg(float(phase))
        out["target"] = {key: value + float((change or {}).get(key, 0.0))
                         for key, value in zip(INITIAL_KEYS, base, strict=True)}
    veh = nominal.vehicle
    nominal_vehicle = {"tether_length_km": veh.tether_length_km, "tether_resistance_ohm": veh.resistance_ohm,
                       "mass_kg": veh.mass_kg}
    vehicle = out.setdefault("vehicle", {})
    for key, pct_key in zip(nominal_vehicle, PCT_KEYS, strict=True):
        factor = 1.0 + rng.uniform(-1.0, 1.0) * disp.pct.get(pct_key, 0.0) / 100.0
        vehicle[key] = inputs[key] = float(nominal_vehicle[key]) * factor
    onboard = out.setdefault("onboard", {})
    for key, value in nominal_vehicle.items():
        onboard.setdefault(key, float(value))
    epoch_shift_h = rng.uniform(-1.0, 1.0) * disp.epoch_h
    inputs["epoch_shift_h"] = epoch_shift_h
    if disp.epoch_h > 0.0:
        environment = out.setdefault("environment", {})
        environment["epoch_utc"] = _shift_epoch(nominal.environment.epoch_utc, epoch_shift_h)
    degree = (int(disp.onboard_igrf_degrees[rng.integers(len(disp.onboard_igrf_degrees))])
              if disp.onboard_igrf_degrees else nominal.onboard.environment.igrf_degree)
    if disp.onboard_igrf_degrees:
        onboard["igrf_degree"] = degree
        onboard.setdefault("field", "igrf")
    inputs["onboard_igrf_degree"] = degree
    navigation_seed = int(rng.integers(2**63 - 1))
    if isinstance(out.get("navigation"), dict):
        out["navigation"] = dict(out["navigation"], seed=navigation_seed)
    if any(key in disp.pct for key in PLASMA_PCT_KEYS):
        _disperse_plasma(out, nominal, disp, rng, inputs)
    if nominal.libration is not None:  # drawn last: the draws before stay those of a rigid tether
        _disperse_libration(out, nominal, disp, rng, inputs)
    return out, inputs


def _disperse_plasma(out: dict, nominal: Any, disp: Dispersions, rng: np.random.Generator,
                     inputs: dict) -> None:
    """The truth's space weather and bare tether within +- their percentages; the onboard model
    keeps the nominal ones."""
    factors = {key: 1.0 + rng.uniform(-1.0, 1.0) * disp.pct.get(key, 0.0) / 100.0 for key in PLASMA_PCT_KEYS}
    weather = nominal.environment.space_weather
    nominal_weather = {"f107_sfu": weather.f107_sfu, "f107a_sfu": weather.f107a_sfu, "ap": weather.ap}
    truth_weather = {"f107_sfu": weather.f107_sfu * factors["f107_pct"],
                     "f107a_sfu": weather.f107a_sfu * factors["f107_pct"],
                     "ap": weather.ap * factors["ap_pct"]}
    out.setdefault("environment", {})["space_weather"] = truth_weather
    tether = nominal.vehicle.conductor
    nominal_tether = {"width_mm": tether.width_mm, "thickness_mm": tether.thickness_mm,
                      "conductivity_S_m": tether.conductivity_s_m, "emitter_drop_V": tether.emitter_drop_v}
    out.setdefault("vehicle", {})["tether"] = dict(
        nominal_tether, conductivity_S_m=tether.conductivity_s_m * factors["conductivity_pct"],
        emitter_drop_V=tether.emitter_drop_v * factors["emitter_drop_pct"])
    onboard = out.setdefault("onboard", {})
    onboard.setdefault("space_weather", nominal_weather)
    onboard.setdefault("tether", nominal_tether)
    inputs.update({"f107_sfu": truth_weather["f107_sfu"], "ap": truth_weather["ap"],
                   "conductivity_S_m": out["vehicle"]["tether"]["conductivity_S_m"],
                   "emitter_drop_V": out["vehicle"]["tether"]["emitter_drop_V"]})


def _disperse_libration(out: dict, nominal: Any, disp: Dispersions, rng: np.random.Generator,
                        inputs: dict) -> None:
    """The librating truth's initial attitude (Gaussian) and tip and tether masses (uniform); the
    body's mass is what the total leaves."""
    lib = nominal.libration
    environment = out.setdefault("environment", {})
    nominal_deg = dict(zip(LIBRATION_KEYS, (math.degrees(x) for x in lib.initial_attitude), strict=True))
    attitude = {"model": lib.model}
    for key in LIBRATION_KEYS:
        attitude[key] = inputs[f"libration_{key}"] = (nominal_deg[key] + rng.standard_normal()
                                                      * disp.libration_sigma.get(key, 0.0))
    environment["libration"] = attitude
    vehicle = out.setdefault("vehicle", {})
    masses = lib.masses
    for key, value in (("tip_mass_kg", masses.tip_mass_kg), ("tether_mass_kg", masses.tether_mass_kg)):
        factor = 1.0 + rng.uniform(-1.0, 1.0) * disp.mass_pct.get(key.replace("_kg", "_pct"), 0.0) / 100.0
        vehicle[key] = inputs[key] = float(value) * factor


def goal_names(free: tuple[str, ...]) -> tuple[str, ...]:
    """The error columns a campaign judges: the goals' elements less the free ones."""
    return tuple(key for key in GOALS if key.removesuffix("_deg") not in free)


def within_goals(errors: dict[str, float], goals: dict[str, float], free: tuple[str, ...]) -> bool:
    """True if every targeted error is finite and within its goal."""
    return all(math.isfinite(errors[key]) and abs(errors[key]) <= goals[key] for key in goal_names(free))
