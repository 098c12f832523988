"""The realistic figures of a flight (J2, tilted or IGRF field, circuit, power limit, onboard model,
navigation): the EMF and supply power over the steps, the mean and osculating errors against the
target where it is at the end, what the flight software believed, and their text lines.

``flight.fly`` fills them whenever a scenario leaves the paper's ideal model
(``Scenario.is_realistic``).
"""

import math
from dataclasses import dataclass, field

import numpy as np
from edt_core.physics.python_min_max import py_max, py_min
from edt_core.physics.tether_circuit import BOUND_CURRENT, BOUND_PLASMA, BOUND_POWER
from numba import njit

from edt_tools.flight.result import FlightResult

AT_LIMIT_TOLERANCE: float = 1e-6
"""A step whose supply power is within this fraction of P_max counts as flown at the limit [-]."""
CUT_TOLERANCE_A: float = 1e-6
"""A command the supply delivered to within this counts as delivered (a fitted band that is the
truth's to rounding is not a cut) [A]."""


@njit(cache=True)
def at_limit(power_w, limit_w: float):
    """Flown at the supply limit: P >= (1 - ``AT_LIMIT_TOLERANCE``) P_max (a float or an array)."""
    return power_w >= (1.0 - AT_LIMIT_TOLERANCE) * limit_w


@njit(cache=True)
def above_limit(power_w, limit_w: float):
    """Above the supply limit, P > P_max (the truth's supply forbids it; a float or an array)."""
    return power_w > limit_w


def power_over_limit(max_power_w: float, limit_w: float) -> float | None:
    """The largest supply power over P_max (None without a finite, positive limit) [-]."""
    return max_power_w / limit_w if 0.0 < limit_w < math.inf else None


MAX_POWER, MIN_POWER, SUM_POWER, MAX_ABS_EMF, SUM_ABS_EMF, SUM_ASKED, SUM_DELIVERED = range(7)
"""Indices of ``PowerStats.sums``: P max, P min, sum P [W], |V_emf| max, sum |V_emf| [V], sum |I|
asked, sum |I| delivered [A]."""
SAMPLES, AT_LIMIT_STEPS, ABOVE_LIMIT_STEPS = 0, 1, 2
POWER_BOUND_STEPS, CURRENT_BOUND_STEPS, PLASMA_BOUND_STEPS = 3, 4, 5
"""Indices of ``PowerStats.counts`` (the properties of the same names say what they count)."""


@njit(cache=True)
def add_power_step(sums: np.ndarray, counts: np.ndarray, limit_w: float, power_w: float, emf_v: float,
                   bound: int, shortfall_a: float) -> None:
    """One step into :class:`PowerStats`' arrays: the truth's P [W] and V_emf [V] under the supply
    limit ``limit_w`` [W], its bound and how much less than asked it delivered [A]."""
    counts[SAMPLES] += 1
    if at_limit(power_w, limit_w):
        counts[AT_LIMIT_STEPS] += 1
    if above_limit(power_w, limit_w):
        counts[ABOVE_LIMIT_STEPS] += 1
    sums[MAX_POWER] = py_max(sums[MAX_POWER], power_w)
    sums[MIN_POWER] = py_min(sums[MIN_POWER], power_w)
    sums[SUM_POWER] += power_w
    sums[MAX_ABS_EMF] = py_max(sums[MAX_ABS_EMF], abs(emf_v))
    sums[SUM_ABS_EMF] += abs(emf_v)
    if bound == BOUND_POWER and shortfall_a > CUT_TOLERANCE_A:
        counts[POWER_BOUND_STEPS] += 1
    elif bound == BOUND_CURRENT:
        counts[CURRENT_BOUND_STEPS] += 1
    elif bound == BOUND_PLASMA:
        counts[PLASMA_BOUND_STEPS] += 1


@njit(cache=True)
def add_step_currents(sums: np.ndarray, asked_a: float, delivered_a: float) -> None:
    """One step's commanded and delivered current [A] into :class:`PowerStats`' sums."""
    sums[SUM_ASKED] += abs(asked_a)
    sums[SUM_DELIVERED] += abs(delivered_a)


def _sum(index: int, doc: str) -> property:
    return property(lambda self: float(self.sums[index]), doc=doc)


def _count(index: int, doc: str) -> property:
    return property(lambda self: int(self.counts[index]), doc=doc)


@dataclass
class PowerStats:
    """The truth's EMF and supply power over the recorded steps (P > 0 delivered, < 0 harvested).

    ``bound`` of each step is the truth's: the limit of the vehicle's supply that set the current
    (``power_bound_steps``: the power limit, and the supply delivered at least
    ``CUT_TOLERANCE_A`` less than the flight software asked). The figures are kept in two arrays
    (``sums``, ``counts``) that :func:`add_power_step` adds to, here and in the engine's compiled
    stretch of steps."""

    limit_w: float = math.inf
    """The truth's supply limit P_max [W] (inf: none)."""
    plasma: bool = False
    """The truth has an ionosphere: the JSON gains the plasma's figures."""
    sums: np.ndarray = field(default_factory=lambda: np.array([-math.inf, math.inf, 0.0, 0.0, 0.0, 0.0, 0.0]))
    """The figures of floats (indices ``MAX_POWER`` ...)."""
    counts: np.ndarray = field(default_factory=lambda: np.zeros(6, dtype=np.int64))
    """The steps counted (indices ``SAMPLES`` ...)."""

    max_power_w = _sum(MAX_POWER, "The largest supply power [W].")
    min_power_w = _sum(MIN_POWER, "The smallest supply power [W].")
    sum_power_w = _sum(SUM_POWER, "The sum of the supply power [W].")
    max_abs_emf_v = _sum(MAX_ABS_EMF, "The largest |V_emf| [V].")
    sum_abs_emf_v = _sum(SUM_ABS_EMF, "The sum of |V_emf| [V].")
    sum_asked_a = _sum(SUM_ASKED, "The sum of |I| commanded [A].")
    sum_delivered_a = _sum(SUM_DELIVERED, "The sum of |I| delivered [A].")
    samples = _count(SAMPLES, "Steps recorded.")
    at_limit_steps = _count(AT_LIMIT_STEPS, "Steps flown at the supply limit, P >= (1 - "
                                            "``AT_LIMIT_TOLERANCE``) P_max.")
    above_limit_steps = _count(ABOVE_LIMIT_STEPS, "Steps with P > P_max (the truth's supply forbids "
                                                  "them: 0 unless the plant is wrong).")
    power_bound_steps = _count(POWER_BOUND_STEPS, "Steps whose command the supply's power limit cut.")
    current_bound_steps = _count(CURRENT_BOUND_STEPS, "Steps whose current the current limit set.")
    plasma_bound_steps = _count(PLASMA_BOUND_STEPS, "Steps whose current the plasma's availability "
                                                    "set (``tether_circuit.BOUND_PLASMA``).")

    def add(self, power_w: float, emf_v: float, bound: int, shortfall_a: float = math.inf) -> None:
        """One step: the truth's P and V_emf, its bound and how much less than asked it delivered."""
        add_power_step(self.sums, self.counts, float(self.limit_w), float(power_w), float(emf_v), int(bound),
                       float(shortfall_a))

    def add_currents(self, asked_a: float, delivered_a: float) -> None:
        """One step's commanded and delivered current [A] (their magnitudes are summed)."""
        add_step_currents(self.sums, float(asked_a), float(delivered_a))

    def json(self) -> dict[str, float | int]:
        n = max(self.samples, 1)
        return {"samples": self.samples, "max_power_W": self.max_power_w,
                "min_power_W": self.min_power_w, "mean_power_W": self.sum_power_w / n,
                "max_abs_emf_V": self.max_abs_emf_v, "mean_abs_emf_V": self.sum_abs_emf_v / n,
                "power_bound_steps": self.power_bound_steps,
                "current_bound_steps": self.current_bound_steps,
                "at_limit_steps": self.at_limit_steps, "at_limit_share": self.at_limit_steps / n,
                "above_limit_steps": self.above_limit_steps,
                "max_power_over_limit": power_over_limit(self.max_power_w, self.limit_w),
                **(self.plasma_json() if self.plasma else {})}

    def plasma_json(self) -> dict[str, float | int]:
        """The plasma's steps and the shortfall's share: 1 - sum |I delivered| / sum |I asked|."""
        return {"plasma_bound_steps": self.plasma_bound_steps,
                "plasma_bound_share": self.plasma_bound_steps / max(self.samples, 1),
                "shortfall_share": (1.0 - self.sum_delivered_a / self.sum_asked_a
                                    if self.sum_asked_a > 0.0 else 0.0)}


def supply_figures(powers_w: np.ndarray, limit_w: float) -> dict:
    """The truth's supply figures of a recorded flight (``edt transfer``: each step's
    ``supply_power_w`` in its bag), the keys of :meth:`PowerStats.json` that need no EMF."""
    powers_w = np.asarray(powers_w, dtype=float)
    n = max(powers_w.size, 1)
    at_limit_steps = int(np.sum(at_limit(powers_w, limit_w)))
    max_power = float(powers_w.max()) if powers_w.size else -math.inf
    return {"samples": int(powers_w.size), "max_power_W": max_power,
            "mean_power_W": float(powers_w.sum()) / n, "at_limit_steps": at_limit_steps,
            "at_limit_share": at_limit_steps / n,
            "above_limit_steps": int(np.sum(above_limit(powers_w, limit_w))),
            "max_power_over_limit": power_over_limit(max_power, limit_w)}


@dataclass
class RealisticResult(FlightResult):
    """A :class:`FlightResult` with the realistic figures."""

    guidance: str = "precise"
    mean_final: np.ndarray = field(default_factory=lambda: np.zeros(6))
    target_final: np.ndarray = field(default_factory=lambda: np.zeros(5))
    mean_errors: np.ndarray = field(default_factory=lambda: np.zeros(5))
    """Mean final minus the target at the end, [a, e, i, Omega, omega] (free ones: not targeted)."""
    osculating_errors: np.ndarray = field(default_factory=lambda: np.zeros(5))
    power: PowerStats = field(default_factory=PowerStats)
    resistance_ohm: float = 0.0
    power_limit_w: float = math.inf
    stopped: str = ""
    """Why the flight stopped early ('' if the guidance finished)."""
    power_overdrive: list[float] = field(default_factory=list)
    """K of each precise law (``power_overdrive``; 1: within both limits everywhere)."""
    estimated_errors: np.ndarray | None = None
    """With ``navigation:``: what the flight software believed at the end, its estimated mean
    elements minus the target (on its model), [a, e, i, Omega, omega]."""
    navigation: dict = field(default_factory=dict)
    """With ``navigation:``: fixes and dropouts, the terminal phase's trims and convergence."""
    supply_estimate: dict | None = None
    """What the flight software fitted of the supply at the end (``supply_estimate``): its
    resistance, EMF scale and bias, and the periods fitted; None without a power limit."""
    authority_gains: list[float] = field(default_factory=list)
    """The environment-aware guidance's measured over modelled control authority per paper-ordered
    row [a, e, omega, i, Omega] at the end (``authority_calibration``; empty: not measured)."""

    def extra_json(self) -> dict:
        names = ("a_km", "e", "i_deg", "raan_deg", "argp_deg")

        def errs(v: np.ndarray) -> dict[str, float]:
            return {n: (math.degrees(x) if n.endswith("_deg") else float(x))
                    for n, x in zip(names, v, strict=True)}

        env = self.scenario.environment
        return {
            "environment": environment_json(env),
            "onboard": None if self.scenario.onboard_override is None
            else onboard_json(self.scenario.onboard),
            "guidance_realistic": self.guidance,
            "free": list(self.scenario.free),
            "tether_resistance_ohm": self.resistance_ohm,
            "power_limit_W": None if math.isinf(self.power_limit_w) else self.power_limit_w,
            "mean_error": errs(self.mean_errors),
            "osculating_error": errs(self.osculating_errors),
            "target_at_end": errs(np.concatenate([self.target_final[:1], self.target_final[1:2],
                                                  self.target_final[2:5]])),
            "power": self.power.json(),
            "supply_estimate": self.supply_estimate,
            "power_overdrive": self.power_overdrive,
            "authority_gains": self.authority_gains,
            "stopped": self.stopped,
        } | ({} if self.estimated_errors is None else
             {"estimated_error": errs(self.estimated_errors),
              "navigation": self.navigation | {"estimated_error_history": [
                  errs(e) for e in self.navigation.get("estimated_error_history", [])]}})


def environment_json(env) -> dict:
    """An :class:`Environment` as the JSON result gives it."""
    return {"gravity": env.gravity, "field": env.field, "plasma": env.plasma,
            "igrf_degree": env.igrf_degree, "epoch_utc": env.epoch_utc,
            "tilt_deg": env.tilt_deg, "longitude_deg": env.longitude_deg}


def onboard_json(onboard) -> dict:
    """The flight software's model (``onboard:``) as the JSON result gives it."""
    ob = onboard.vehicle
    return {"environment": environment_json(onboard.environment), "mass_kg": ob.mass_kg,
            "tether_length_km": ob.tether_length_km, "current_limit_A": ob.current_limit_a,
            "tether_resistance_ohm": ob.resistance_ohm,
            "power_limit_W": None if math.isinf(ob.power_limit_w) else ob.power_limit_w}


def summary_lines(result: RealisticResult) -> list[str]:
    """The realistic figures as text lines (after the common result table)."""
    data = result.extra_json()
    env = data["environment"]
    p = data["power"]
    lines = [f"realistic plant: gravity {env['gravity']}, field {env['field']}"
             + (f" (degree {env['igrf_degree']})" if env["field"] == "igrf" else "")
             + f", plasma {env['plasma']}, epoch {env['epoch_utc']}; guidance {data['guidance_realistic']}"
             + (f", free {', '.join(data['free'])}" if data["free"] else ""),
             f"  circuit: R {data['tether_resistance_ohm']:.1f} ohm, power limit "
             + ("none" if data["power_limit_W"] is None else f"{data['power_limit_W']:.0f} W"),
             f"  |V_emf| max {p['max_abs_emf_V']:.0f} V, mean {p['mean_abs_emf_V']:.0f} V; "
             f"P max {p['max_power_W']:.0f} W, mean {p['mean_power_W']:.0f} W, min {p['min_power_W']:.0f} W; "
             f"at the supply limit {p['at_limit_steps']} of {p['samples']} samples, above it "
             f"{p['above_limit_steps']}; command cut by the supply {p['power_bound_steps']}",
             f"{'error vs target at end':<24}{'mean':>14}{'osculating':>14}"]
    for key in ("a_km", "e", "i_deg", "raan_deg", "argp_deg"):
        free = key[:-4] in data["free"] if key.endswith("_deg") else False
        lines.append(f"  {key:<22}{data['mean_error'][key]:>14.3e}{data['osculating_error'][key]:>14.3e}"
                     + ("  (free)" if free else ""))
    if "estimated_error" in data:
        nav = data["navigation"]
        lines.append(f"  navigation: {nav['fixes']} fixes, {nav['dropouts']} dropouts"
                     + (f"; terminal trims {nav['terminal_trims']}, estimate within the goals: "
                        f"{'yes' if nav['converged'] else 'no'}" if "converged" in nav else ""))
        lines.append("  estimated error (believed by the flight software): "
                     + ", ".join(f"{k} {v:.3e}" for k, v in data["estimated_error"].items()))
    fit = data["supply_estimate"]
    if fit is not None:
        lines.append(f"  supply fitted by the flight software: R {fit['resistance_ohm']:.2f} ohm, "
                     f"V_emf = {fit['emf_scale']:.4f} x model + {fit['emf_bias_V']:.1f} V "
                     f"({fit['observations']} periods)")
    if any(k > 1.0 for k in data["power_overdrive"]):
        lines.append("  power overdrive K of the laws: "
                     + ", ".join(f"{k:.2f}" for k in data["power_overdrive"])
                     + " (clipped into both limits by the controller)")
    if any(g != 1.0 for g in data["authority_gains"]):
        gains = data["authority_gains"]
        lines.append(f"  authority measured over modelled: a {gains[0]:.4f}, Omega {gains[4]:.4f} "
                     "(the onboard model's matrix rows scaled by it after each main segment)")
    if data["stopped"]:
        lines.append(f"  stopped: {data['stopped']}")
    return lines
