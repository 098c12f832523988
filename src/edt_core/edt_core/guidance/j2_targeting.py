"""Environment-aware guidance (the precise mode on a realistic plant): J2, the plant's field model
and the power limit.

What it does differently from the paper's scheme, at every segment start:

1. **Mean elements.** It plans from the orbit-averaged elements of the state (``mean_elements``:
   the orbit kept if the current stopped, J2's short-period terms averaged out), not from the
   osculating ones, which J2 moves by several km in a.
2. **Moving target.** The target is another satellite's (mean) orbit at the scenario epoch (given
   at its own epoch, it is moved there with the same rates: ``scenario.target_at_scenario_epoch``),
   which drifts with its own first-order J2 secular rates of Omega and omega. The change asked of the
   tether is the target at the *predicted end* t_f minus where the vehicle's own J2 drift takes it
   by then (its drift rates integrated with Simpson's rule along the straight path in a, e, i from
   now to the target). t_f depends on the law's TOF and the TOF on the change: fixed-point
   iteration. Elements listed in ``free`` (argp, raan) are left where they end up (their rows and
   the matching law coefficients are dropped, as the paper drops an uncontrollable element).
3. **Field-aware matrix.** A (Eq. 14) is computed numerically from the plant's own field model
   (``numerical_average``) at the predicted mid-segment mean elements, averaged over the Earth's
   rotation. It carries the field's polarity (IGRF's is the reverse of the paper's dipole), its
   tilt and its strength.
4. **Power-aware TOF (Eq. 16 generalised).** The law X = Y / TOF is scaled so that on every point of
   the enumeration grid (nu over [0, 2 pi), omega over the range it sweeps until t_f, including its
   J2 drift) both |I| <= I_limit and the supply power P = I (I R - V_emf) <= P_max hold, with V_emf
   computed from the field model on that grid at the mid-segment elements and at ``power_phases``
   Earth rotation angles (the worst one counts). For each point the largest feasible 1/TOF is the
   positive root of R Y^2 s^2 - Y V s = P_max; the TOF is the largest 1/s over the grid. Where the
   power limit sets that TOF, the main segments fly the **power overdrive** instead
   (``power_overdrive``): a law ``options.power_overdrive`` (K = 1.5) times the one that fits
   everywhere, clipped into both limits by the controller, solved with the exact averages of the
   clipped current (Eq. 14 replaced; the bound is tight only where the EMF peaks).
5. **Mean perigee.** With e ~ 1e-3 J2's short-period terms move the *osculating* perigee all
   around the orbit, so the law's cos nu and sin nu, if taken from the osculating nu, no longer
   act on the mean eccentricity vector (measured: 2 km of unplanned a in two days on Landsat). The
   law is therefore flown with nu = u - omega_m(t), u the osculating argument of latitude and
   omega_m the predicted mean perigee (its value at the segment start plus its J2 drift and the
   tether's planned rate): ``dop853.MODE_MEAN_PERIGEE`` in continuous current,
   :func:`sampled_mean_perigee_current_a` in the sampled controller.
6. **Whole revolutions, shot trims.** Segments last a whole number of draconic revolutions, so the
   tether's own short-period response (in u) returns to its start value. After the N main segments
   (the paper's split: segment k flies TOF_k / (N - k)), ``trims`` short trim segments (two
   revolutions or more, within 1 / ``trim_margin`` of the limits) land the remainder: their law
   is the averaged one refined by **shooting** (:func:`shoot_trim`): the guidance's own model of
   the plant is flown over the trim and X corrected by Newton's method until the final current-off
   mean elements are on the target. The orbit average alone leaves the response to the field's
   daily (longitude) structure, which a finite segment does not average out: measured 15 % of a
   trim's e-vector change on Landsat, 0.011 deg of omega at the end.

Everything is a function of the state and the time at a segment start, so the same code serves the
in-process flight and the guidance node. Units: km, s, kg, A, rad, V, W.
"""

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from edt_core.guidance import power_overdrive
from edt_core.guidance.current_law import (
    enumeration_grid,
    eq11_a,
    hold_gains,
    law_current_grid_a,
    true_anomaly_after,
)
from edt_core.guidance.planner import CHANGE_NAMES, GuidanceRequestError, uncontrollable_elements
from edt_core.physics.constants import MU_EARTH_KM3_S2
from edt_core.physics.elements import wrap_2pi, wrap_pi
from edt_core.physics.environment import ENV_GRAVITY, ENV_J2, ENV_J2_RADIUS
from edt_core.physics.gravity import j2_secular_rates
from edt_core.physics.mean_elements import mean_elements, mean_elements_under_law
from edt_core.physics.numerical_average import averaged_matrix_numeric, emf_grid_v
from edt_core.physics.sim_time import NS_PER_S

FREE_INDEX: dict[str, int] = {"argp": 2, "raan": 4}
"""Index in the paper-ordered Delta of each element that may be left free."""
PAPER_TO_ELEMENT: tuple[int, ...] = (0, 1, 4, 2, 3)


@dataclass(frozen=True)
class AwareOptions:
    """Options of the environment-aware guidance."""

    free: tuple[str, ...] = ()
    """Target elements left free: a subset of ('argp', 'raan')."""
    target_drift: bool = True
    """The target drifts with its own J2 secular rates (when the plant has J2)."""
    n_nu: int = 96
    """Anomaly nodes of the numerical orbit average [-]."""
    n_phase: int = 16
    """Earth rotation angles the numerical average is taken over [-]."""
    power_phases: int = 16
    """Earth rotation angles at which the power limit is enumerated [-]."""
    power_grid_step_rad: float = math.radians(5.0)
    """Step of the (nu, omega) grid of the power enumeration [rad]."""
    grid_step_rad: float = math.radians(1.0)
    """Step of the current-limit enumeration grid (the paper's 1 deg) [rad]."""
    trims: int = 2
    """Trim segments after the main ones [-]."""
    trim_revolutions: int = 2
    """Least revolutions of a trim segment [-]."""
    trim_margin: float = 1.5
    """A trim lasts at least this times the least TOF within the limits of its first-guess law, so
    that the shooting's corrections keep it within them [-]."""
    power_overdrive: float = 1.5
    """Overdrive K of the main segments' law where the power limit sets the TOF
    (``power_overdrive``): the law is K times the one within both limits everywhere and is clipped
    into them; 1: never clipped (the power-aware TOF of Eq. 16 generalised) [-]."""
    shooting_iterations: int = 3
    """Chord-Newton steps of a trim's shooting (:func:`shoot_trim`); 0: the averaged law as it is."""
    whole_days: bool = False
    """With a rotating field, main segments also last whole days (of the Earth's rotation relative
    to the orbit plane, 2 pi / (omega_E - dOmega/dt)): the field's longitude structure makes the
    averaged rates vary over a day (measured: +-0.3 km of a on Landsat), which cancels only over
    whole days. Rounded to whole days, then to whole revolutions. Off by default: the re-planning
    takes up what a partial day leaves and the shot trims land exactly, while the rounding costs
    up to half a day per segment (measured on Landsat: 1236.7 h with it, 1231.8 h without)."""
    iterations: int = 30
    nodal_below_e: float = 0.005
    """Mean eccentricities (now and target) below this use the nodal e-vector form [-]."""


@dataclass(frozen=True)
class PlantModel:
    """What the guidance knows of the plant: its parameter and environment vectors and limits."""

    params: np.ndarray
    env: np.ndarray
    """The full environment vector (``TetherPlant.circuit_env``)."""
    current_limit_a: float
    resistance_ohm: float
    power_limit_w: float
    raan_rate_offset_rad_s: float = 0.0
    argp_rate_offset_rad_s: float = 0.0
    """Measured minus first-order J2 rates of the vehicle's own orbit (:func:`measured_offsets`):
    the first-order rates miss about 1e-3 deg/day of Omega on Landsat (J2^2 terms)."""

    @property
    def j2_on(self) -> bool:
        return self.env.size > 1 and self.env[ENV_GRAVITY] == 1.0

    @staticmethod
    def build(environment, mass_kg: float, tether_length_km: float, current_limit_a: float,
              resistance_ohm: float, power_limit_w: float) -> "PlantModel":
        """The model of a plant with these parameters (the guidance node's view of it)."""
        from edt_core.physics.environment import environment_array
        from edt_core.physics.model_vectors import plant_params

        params = plant_params(mass_kg, tether_length_km, current_limit_a)
        env = environment_array(environment, resistance_ohm, power_limit_w, force_realistic=True)
        return PlantModel(params, env, current_limit_a, resistance_ohm, power_limit_w)

    @staticmethod
    def of(plant) -> "PlantModel":
        veh = plant.vehicle
        return PlantModel(plant.params, plant.circuit_env, veh.current_limit_a, veh.resistance_ohm,
                          veh.power_limit_w)

    def first_order_rates(self, a_km: float, e: float, inclination_rad: float) -> tuple[float, float, float]:
        """(dOmega/dt, domega/dt, dM/dt) [rad/s] to first order in J2; no J2: (0, 0, n)."""
        if not self.j2_on:
            return 0.0, 0.0, math.sqrt(MU_EARTH_KM3_S2 / a_km**3)
        return j2_secular_rates(a_km, max(e, 0.0), inclination_rad, MU_EARTH_KM3_S2,
                                self.env[ENV_J2], self.env[ENV_J2_RADIUS])

    def j2_rates(self, a_km: float, e: float, inclination_rad: float) -> tuple[float, float, float]:
        """The vehicle's own drift rates: first order plus the measured offsets [rad/s]."""
        raan, argp, mean_motion = self.first_order_rates(a_km, e, inclination_rad)
        return raan + self.raan_rate_offset_rad_s, argp + self.argp_rate_offset_rad_s, mean_motion


@dataclass(frozen=True)
class MovingTarget:
    """Target mean elements [a, e, i, Omega, omega] at t = 0 (the epoch), drifting with J2."""

    elements: np.ndarray
    drift: bool = True
    epoch_s: float = 0.0
    """Time the elements are given at (simulation time from the environment's epoch) [s]."""

    def at(self, t_s: float, model: PlantModel) -> np.ndarray:
        out = np.array(self.elements[:5], dtype=float)
        if self.drift:
            raan_rate, argp_rate, _ = model.first_order_rates(out[0], out[1], out[2])
            out[3] = wrap_2pi(out[3] + raan_rate * (t_s - self.epoch_s))
            out[4] = wrap_2pi(out[4] + argp_rate * (t_s - self.epoch_s))
        return out


@dataclass(frozen=True)
class AwarePlan:
    """One segment of the environment-aware scheme."""

    kind: str
    """'main' or 'trim'."""
    index: int
    x_a: np.ndarray
    tof_s: float
    """Remaining time of flight of this solution [s]."""
    duration_s: float
    """Duration of this segment (whole revolutions; whole control periods if sampled) [s]."""
    revolutions: int
    delta: np.ndarray
    """Paper-ordered change asked of the tether over the remaining TOF."""
    limiting: str
    """'current' or 'power': which limit set the TOF (for a trim: 'duration')."""
    mean_start: np.ndarray = field(default_factory=lambda: np.zeros(6))
    t_ref_s: float = 0.0
    """Segment start [s]; the mean perigee is omega_m(t) = argp_ref + argp_rate (t - t_ref)."""
    argp_ref_rad: float = 0.0
    argp_rate_rad_s: float = 0.0
    nodal: bool = False
    """The law's second and third terms are cos u and sin u (the nodal e-vector form)."""
    power_overdrive: float = 1.0
    """K of a power-overdriven law (``power_overdrive``; 1: within both limits everywhere)."""


def own_drift(mean: np.ndarray, target: np.ndarray, tof_s: float,
              model: PlantModel) -> tuple[float, float]:
    """(Delta Omega, Delta omega) [rad] of the vehicle's own J2 drift over ``tof_s`` while a, e, i
    move linearly from ``mean`` to ``target`` (Simpson's rule, 5 nodes)."""
    if not model.j2_on:
        return 0.0, 0.0
    weights = (1.0, 4.0, 2.0, 4.0, 1.0)
    raan = 0.0
    argp = 0.0
    for k, w in enumerate(weights):
        f = k / 4.0
        a = mean[0] + f * (target[0] - mean[0])
        e = mean[1] + f * (target[1] - mean[1])
        i = mean[2] + f * (target[2] - mean[2])
        r_rate, w_rate, _ = model.j2_rates(a, e, i)
        raan += w * r_rate
        argp += w * w_rate
    return raan * tof_s / 12.0, argp * tof_s / 12.0


def kept_indices(mean: np.ndarray, free: tuple[str, ...], delta: np.ndarray, strict: bool) -> list[int]:
    """Indices of Delta steered: not free, and controllable at these elements."""
    dropped = uncontrollable_elements(float(mean[1]), float(mean[2]))
    if strict:
        for k, reason in dropped.items():
            if delta[k] != 0.0 and CHANGE_NAMES[k] not in ("argp_deg", "raan_deg"):
                raise GuidanceRequestError(CHANGE_NAMES[k], f"cannot be changed: {reason}")
    keep = [k for k in range(5) if k not in dropped and k not in {FREE_INDEX[f] for f in free}]
    if not keep:
        raise GuidanceRequestError("change", "nothing the tether can change is requested")
    return keep


def relative_day_s(mean: np.ndarray, model: PlantModel) -> float:
    """Period of the Earth's rotation relative to the orbit plane [s] (inf for a fixed field)."""
    if model.env.size <= 1 or model.env[2] == 0.0:  # ENV_FIELD: aligned dipole does not rotate
        return math.inf
    raan_rate, _, _ = model.j2_rates(mean[0], mean[1], mean[2])
    return 2.0 * math.pi / (model.env[4] - raan_rate)  # ENV_OMEGA


def whole_revolutions(duration_s: float, mean: np.ndarray, model: PlantModel, options: AwareOptions,
                      rounding: str = "nearest") -> int:
    """Revolutions for a segment of about ``duration_s``: whole days first (rotating field,
    ``options.whole_days``), then whole draconic revolutions (>= 1)."""
    period = draconic_period_s(mean, model)
    day = relative_day_s(mean, model)
    rnd = (lambda v: math.ceil(v - 1e-9)) if rounding == "up" else round
    if options.whole_days and math.isfinite(day) and duration_s > 0.5 * day:
        duration_s = max(1, rnd(duration_s / day)) * day
        return max(1, round(duration_s / period))
    return max(1, rnd(duration_s / period))


def draconic_period_s(mean: np.ndarray, model: PlantModel) -> float:
    _, argp_rate, m_rate = model.j2_rates(mean[0], mean[1], mean[2])
    return 2.0 * math.pi / (m_rate + argp_rate)


def revolution_time_s(mean: np.ndarray, a_rate_km_s: float, revolutions: int,
                      model: PlantModel) -> float:
    """Time for ``revolutions`` draconic turns while the mean a grows at ``a_rate_km_s``."""
    target = 2.0 * math.pi * revolutions
    t = revolutions * draconic_period_s(mean, model)
    for _ in range(30):
        # argument-of-latitude rate at the mean elements at time s, integrated by Simpson's rule
        total = 0.0
        for k, w in enumerate((1.0, 4.0, 2.0, 4.0, 1.0)):
            a = mean[0] + a_rate_km_s * t * k / 4.0
            _, argp_rate, m_rate = model.j2_rates(a, mean[1], mean[2])
            total += w * (m_rate + argp_rate)
        phase = total * t / 12.0
        a_end = mean[0] + a_rate_km_s * t
        _, argp_rate, m_rate = model.j2_rates(a_end, mean[1], mean[2])
        step = (phase - target) / (m_rate + argp_rate)
        t -= step
        if abs(step) < 1e-6:
            break
    return t


def _advance_mean(mean: np.ndarray, delta: np.ndarray, fraction: float, dt_s: float,
                  model: PlantModel) -> np.ndarray:
    """Mean elements after ``fraction`` of the tether's change and dt_s of J2 drift."""
    out = np.array(mean[:5], dtype=float)
    for j, k in enumerate(PAPER_TO_ELEMENT):
        out[k] += fraction * delta[j]
    out[1] = max(out[1], 1e-9)
    raan_rate, argp_rate, _ = model.j2_rates(out[0], out[1], out[2])
    out[3] += raan_rate * dt_s
    out[4] += argp_rate * dt_s
    return out


def scaled_tof_s(y_as: np.ndarray, at: np.ndarray, argp_start: float, argp_sweep: float, t_s: float,
                 model: PlantModel, options: AwareOptions,
                 emf_cache: dict | None = None) -> tuple[float, str]:
    """Eq. 16 generalised: the least TOF for which X = Y / TOF stays within both limits on the
    enumeration grid (see the module docstring); returns (TOF, which limit set it).

    ``emf_cache`` (a dict kept over the iterations of one solve) holds V_emf on the nodes of the
    (omega, nu) torus at the first iteration's mid-segment elements, looked up at the grid's omega
    values (nearest 5 deg node): the EMF depends on the iteration's elements only weakly."""
    nu, argp = enumeration_grid(argp_start, argp_sweep, options.grid_step_rad)
    tof_current = float(np.max(np.abs(law_current_grid_a(y_as, nu, argp)))) / model.current_limit_a
    if not model.power_limit_w < math.inf:
        return tof_current, "current"
    nu_p, argp_p = enumeration_grid(argp_start, argp_sweep, options.power_grid_step_rad)
    law = law_current_grid_a(y_as, nu_p, argp_p)[None, :, :]
    step = options.power_grid_step_rad
    n_full = max(1, round(2.0 * math.pi / step))
    index = np.round(np.mod(argp_p, 2.0 * math.pi) / (2.0 * math.pi / n_full)).astype(int) % n_full
    # V_emf on the nodes of the whole (omega, nu) torus the grid's omega values fall on, computed
    # when first needed at the elements and time of the cache's first use
    cache = emf_cache if emf_cache is not None else {}
    nodes = cache.setdefault("nodes", {})
    where = cache.setdefault("at", (np.array(at[:5], dtype=float), float(t_s)))
    missing = sorted({int(k) for k in index} - set(nodes))
    if missing:
        values = emf_grid_v(where[0], np.array(missing) * (2.0 * math.pi / n_full), nu_p, where[1],
                            model.params, model.env, options.power_phases)
        for j, k in enumerate(missing):
            nodes[k] = values[:, j, :]
    emf = np.stack([nodes[int(k)] for k in index], axis=1)
    power = model.power_limit_w
    r = model.resistance_ohm
    disc = np.sqrt(law * law * emf * emf + 4.0 * r * law * law * power)
    inv_s = (disc - law * emf) / (2.0 * power)  # 1/s of the positive root, per point
    tof_power = float(np.max(inv_s))
    if tof_power > tof_current:
        return tof_power, "power"
    return tof_current, "current"


def _change(mean: np.ndarray, goal: np.ndarray, drift: tuple[float, float]) -> np.ndarray:
    return np.array([goal[0] - mean[0], goal[1] - mean[1], wrap_pi(goal[4] - mean[4] - drift[1]),
                     goal[2] - mean[2], wrap_pi(goal[3] - mean[3] - drift[0])])


@dataclass(frozen=True)
class AwareSolution:
    x_a: np.ndarray
    tof_s: float
    """TOF the law is scaled for [s] (the fixed one if given)."""
    needed_tof_s: float
    """Least TOF within the limits for this change [s]."""
    delta: np.ndarray
    limiting: str
    nodal: bool = False
    keep: tuple[int, ...] = ()
    """Indices of Delta steered (rows and law terms kept)."""
    overdrive: float = 1.0
    """K of a power-overdriven law (its largest ratio to the bounds; 1: within them everywhere)."""


def use_nodal(mean: np.ndarray, target: "MovingTarget", options: AwareOptions) -> bool:
    """Near-circular (now and at the target) with omega targeted: the e-vector form."""
    return (max(float(mean[1]), float(target.elements[1])) < options.nodal_below_e
            and "argp" not in options.free)


def e_vector_propagation(mean: np.ndarray, goal: np.ndarray, tof_s: float,
                         model: PlantModel, nodes: int = 65) -> tuple[np.ndarray, np.ndarray]:
    """(R, M) of the mean e-vector under J2's apsidal rotation over ``tof_s``:
    e(T) = R e(0) + M (A_e X), R the rotation by the total drift phi_T and
    M = integral_0^T R(phi_T - phi(s)) ds, with the drift rate linear in time between its values
    at the start and at the target's a, e, i."""
    _, w0, _ = model.j2_rates(mean[0], mean[1], mean[2])
    _, w1, _ = model.j2_rates(goal[0], goal[1], goal[2])
    t = tof_s

    def phi(s: float) -> float:
        return w0 * s + (w1 - w0) * s * s / (2.0 * t)

    phi_t = phi(t)
    m = np.zeros((2, 2))
    h = t / (nodes - 1)
    for k in range(nodes):
        w = 1.0 if k in (0, nodes - 1) else (4.0 if k % 2 else 2.0)
        ang = phi_t - phi(k * h)
        c, sn = math.cos(ang), math.sin(ang)
        m += w * np.array([[c, -sn], [sn, c]])
    m *= h / 3.0
    c, sn = math.cos(phi_t), math.sin(phi_t)
    return np.array([[c, -sn], [sn, c]]), m


def solve_aware(mean: np.ndarray, t_s: float, target: MovingTarget, model: PlantModel,
                options: AwareOptions, segment_fraction: float, strict: bool,
                fixed_tof_s: float | None = None, tof_guess_s: float | None = None,
                overdrive: bool = True) -> AwareSolution:
    """The law for the remaining change from the mean elements at ``t_s``.

    ``segment_fraction``: the part of the TOF the next segment flies (the matrix is taken at its
    predicted middle). With ``fixed_tof_s`` the law is solved for that TOF (``needed_tof_s`` then
    says whether it is within the limits). Where the power limit sets the TOF and ``overdrive`` is
    on, the law is the clipped one of ``power_overdrive`` with ``options.power_overdrive``.
    """
    tof = fixed_tof_s if fixed_tof_s is not None else (tof_guess_s or 86400.0)
    keep: list[int] | None = None
    solution = None
    nodal = use_nodal(mean, target, options)
    emf_cache: dict = {}
    od_guess: tuple[np.ndarray, float] | None = None
    od_history: list[tuple[float, float]] = []
    if nodal:
        dropped = uncontrollable_elements(1.0, float(mean[2]))
        keep = [k for k in range(5) if k not in dropped and k not in {FREE_INDEX[f] for f in options.free}]
    for iteration in range(options.iterations):
        goal = target.at(t_s + tof, model)
        drift = own_drift(mean, goal, tof, model)
        delta = _change(mean, goal, drift)
        if keep is None:
            keep = kept_indices(mean, options.free, delta, strict)
        for k in range(5):
            if k not in keep:
                delta[k] = 0.0
        seg = segment_fraction * tof
        mid = _advance_mean(mean, delta, 0.5 * segment_fraction, 0.5 * seg, model)
        matrix = averaged_matrix_numeric(mid, t_s + 0.5 * seg, model.params, model.env,
                                         options.n_nu, options.n_phase, nodal)
        if nodal:
            rot, prop = e_vector_propagation(mean, goal, tof, model)
            e0 = float(mean[1]) * np.array([math.cos(mean[4]), math.sin(mean[4])])
            e_goal = float(goal[1]) * np.array([math.cos(goal[4]), math.sin(goal[4])])
            delta[1:3] = e_goal - rot @ e0
            matrix[1:3] = (prop / tof) @ matrix[1:3]
        y = np.zeros(5)
        y[keep] = np.linalg.solve(matrix[np.ix_(keep, keep)], delta[keep])
        if nodal:
            at_u = np.array(mid, dtype=float)
            at_u[4] = 0.0
            need, limiting = scaled_tof_s(y, at_u, 0.0, 0.0, t_s + 0.5 * seg, model, options,
                                          emf_cache)
        else:
            need, limiting = scaled_tof_s(y, mid, float(mean[4]), float(delta[2] + drift[1]),
                                          t_s + 0.5 * seg, model, options, emf_cache)
        use_od = (overdrive and options.power_overdrive > 1.0 and model.power_limit_w < math.inf
                  and limiting == "power")
        if fixed_tof_s is not None:
            if use_od and need > fixed_tof_s:
                return _fixed_overdrive(y, fixed_tof_s, need, mid, t_s + 0.5 * seg, delta, keep,
                                        nodal, prop if nodal else None, model, options)
            return AwareSolution(y / fixed_tof_s, fixed_tof_s, need, delta, "duration", nodal,
                                 tuple(keep))
        if use_od:
            avg = _clipped_average(mid, t_s + 0.5 * seg, nodal, prop if nodal else None, tof, model,
                                   options)
            x_od, tof_od = power_overdrive.solve_overdrive(avg, delta, keep, options.power_overdrive,
                                                           need, y / need, guess=od_guess)
            od_guess = (x_od, tof_od)
            solution = AwareSolution(x_od, tof_od, tof_od, delta, "power", nodal, tuple(keep),
                                     avg.overdrive(x_od))
            converged = abs(tof_od - tof) < 1e-5 * tof  # the inner solve: K to 1e-6
            od_history.append((tof, tof_od))
            tof = _secant_fixed_point(od_history)
        else:
            solution = AwareSolution(y / need, need, need, delta, limiting, nodal, tuple(keep))
            converged = abs(need - tof) < 1e-3
            tof = need
        if iteration == 0:
            emf_cache.clear()  # the first guess of the TOF (a day) put the mid-segment elsewhere
        if converged:
            break
    return solution


def _secant_fixed_point(history: list[tuple[float, float]]) -> float:
    """The next TOF of the fixed point TOF = F(TOF) from its (input, output) pairs: the secant
    step through the last two (measured on Landsat: F' about +0.3 far from the fixed point, about
    -0.5 near it, where plain iteration oscillates), else F's."""
    t1, f1 = history[-1]
    if len(history) < 2:
        return f1
    t0, f0 = history[-2]
    if t1 == t0:
        return f1
    slope = (f1 - f0) / (t1 - t0)
    if not -5.0 < slope < 0.9:
        return f1
    return (f1 - slope * t1) / (1.0 - slope)


def _clipped_average(mid: np.ndarray, t_mid_s: float, nodal: bool, prop: np.ndarray | None,
                     tof_s: float, model: PlantModel,
                     options: AwareOptions) -> "power_overdrive.ClippedAverage":
    """The clipped-law average at the mid-segment elements (rows as the solve's matrix)."""
    at = np.array(mid[:5], dtype=float)
    dens, basis, emf = power_overdrive.density_grid(at, t_mid_s, model.params, model.env,
                                                    options.n_nu, options.n_phase, nodal)
    lo, hi = power_overdrive.current_bounds(emf, model.resistance_ohm, model.current_limit_a,
                                            model.power_limit_w)
    row_map = None
    if nodal and prop is not None:
        row_map = np.eye(5)
        row_map[1:3, 1:3] = prop / tof_s
    return power_overdrive.ClippedAverage(dens, basis, lo, hi, row_map)


def _fixed_overdrive(y: np.ndarray, tof_s: float, need_linear_s: float, mid: np.ndarray, t_mid_s: float,
                     delta: np.ndarray, keep: list[int], nodal: bool, prop: np.ndarray | None,
                     model: PlantModel, options: AwareOptions) -> AwareSolution:
    """The clipped law for a fixed TOF, reached by continuation from the linear law (its TOF
    ``need_linear_s``); ``needed_tof_s`` > ``tof_s`` if its overdrive is above
    ``options.power_overdrive`` or no clipped law makes the change in that time."""
    avg = _clipped_average(mid, t_mid_s, nodal, prop, tof_s, model, options)
    try:
        x = power_overdrive.solve_fixed_continued(avg, delta, keep, tof_s, need_linear_s,
                                                  y / need_linear_s)
    except power_overdrive.OverdriveError:
        return AwareSolution(y / tof_s, tof_s, 2.0 * tof_s, delta, "power", nodal, tuple(keep))
    k = avg.overdrive(x)
    need = tof_s if k <= options.power_overdrive * (1.0 + 1e-9) else tof_s * k / options.power_overdrive
    return AwareSolution(x, tof_s, need, delta, "power", nodal, tuple(keep), k)


def quantize_s(duration_s: float, control_period_s: float | None) -> float:
    if control_period_s is None:
        return duration_s
    return max(1, round(duration_s / control_period_s)) * control_period_s


def _with_perigee(plan: AwarePlan, t_s: float, model: PlantModel) -> AwarePlan:
    """The plan with its mean-perigee model: J2 rate at the segment's middle plus the tether's."""
    if plan.nodal:
        return dataclasses.replace(plan, t_ref_s=t_s, argp_ref_rad=0.0, argp_rate_rad_s=0.0)
    mid = _advance_mean(plan.mean_start, plan.delta, 0.5 * plan.duration_s / plan.tof_s, 0.0, model)
    _, argp_rate, _ = model.j2_rates(mid[0], mid[1], mid[2])
    rate = argp_rate + plan.delta[2] / plan.tof_s
    return dataclasses.replace(plan, t_ref_s=t_s, argp_ref_rad=float(plan.mean_start[4]),
                               argp_rate_rad_s=rate)


def sampled_mean_perigee_current_a(plan: AwarePlan, elements: np.ndarray, t_s: float,
                                   control_period_s: float, current_limit_a: float) -> tuple[float, float]:
    """The current to hold over one control period for the mean-perigee law of ``plan``
    (:func:`sampled_mean_perigee_law_a`)."""
    return sampled_mean_perigee_law_a(plan.x_a, elements, t_s, control_period_s, current_limit_a,
                                      plan.argp_ref_rad, plan.argp_rate_rad_s, plan.t_ref_s)


def sampled_mean_perigee_law_a(x_a: np.ndarray, elements: np.ndarray, t_s: float,
                               control_period_s: float, current_limit_a: float, argp_ref_rad: float,
                               argp_rate_rad_s: float, t_ref_s: float) -> tuple[float, float]:
    """The current to hold over one control period for the mean-perigee law X with
    omega_m(t) = argp_ref + argp_rate (t - t_ref): evaluated at the predicted mid-period (Kepler)
    with the harmonics divided by the sinc of their phase advance over the period (as
    ``current_law.sampled_current_a``). Returns (clipped to the current limit, unclipped) [A]."""
    a_km, e, _, _, argp, nu = (float(v) for v in elements[:6])
    if not (a_km > 0.0 and 0.0 <= e < 1.0):  # not a bound orbit: nothing the law can do
        return 0.0, 0.0
    nu_mid = true_anomaly_after(e, nu, 0.5 * control_period_s, a_km)
    gain_1, gain_2 = hold_gains(a_km, e, nu_mid, control_period_s)
    u_mid = argp + nu_mid
    argp_m = argp_ref_rad + argp_rate_rad_s * (t_s + 0.5 * control_period_s - t_ref_s)
    law = eq11_a(x_a, u_mid - argp_m, 2.0 * u_mid, gain_1, gain_2)
    return min(max(law, -current_limit_a), current_limit_a), law


def measured_offsets(state: np.ndarray, t_s: float, model: PlantModel,
                     mean_now: np.ndarray | None = None) -> PlantModel:
    """The model with its own-drift offsets measured: the current-off mean elements now and two
    draconic periods later give the true secular dOmega/dt and domega/dt of this orbit."""
    if not model.j2_on:
        return model
    from edt_core.physics import dop853

    m0 = mean_now if mean_now is not None else mean_elements(state, t_s, model.params, model.env)
    span = 2.0 * draconic_period_s(m0, model)
    y, _, _, _, _ = dop853.integrate(np.array(state, dtype=float), t_s, t_s + span, 0.0, 1e-11, 1e-11,
                                     model.params, np.zeros(5), dop853.MODE_SAMPLED, 0.0, np.eye(3), 1.0,
                                     model.env)
    m1 = mean_elements(y, t_s + span, model.params, model.env)
    raan, argp, _ = model.first_order_rates(*(0.5 * (m0[:3] + m1[:3])))
    d_raan = wrap_pi(m1[3] - m0[3]) / span - raan
    d_argp = wrap_pi(m1[4] - m0[4]) / span - argp if m0[1] > 1e-4 else 0.0
    return dataclasses.replace(model, raan_rate_offset_rad_s=d_raan, argp_rate_offset_rad_s=d_argp)


def law_vector(plan: AwarePlan) -> np.ndarray:
    """The ``dop853.MODE_MEAN_PERIGEE`` law vector of a plan (7 entries)."""
    return np.concatenate([np.asarray(plan.x_a, dtype=float)[:5],
                           [plan.argp_ref_rad - plan.argp_rate_rad_s * plan.t_ref_s,
                            plan.argp_rate_rad_s]])


def plan_aware(index: int, main_segments: int, state: np.ndarray, t_s: float, target: MovingTarget,
               model: PlantModel, options: AwareOptions, control_period_s: float | None = None,
               strict: bool = True, previous: AwarePlan | None = None) -> AwarePlan:
    """Segment ``index`` (0..N-1 main, N.. trims) planned from the inertial state at ``t_s``.

    The mean elements are those under the ``previous`` main segment's law, continued, so that
    law's short-period response (up to 1 km in a at 5 A) is not mistaken for a change of the mean;
    at the start and after a trim they are the current-off mean, the final measure.
    """
    if previous is None or previous.kind == "trim":
        # after a trim (a small current) the current-off mean is what the transfer is judged by
        mean = mean_elements(state, t_s, model.params, model.env)
        model = measured_offsets(state, t_s, model, mean)
    else:
        mean = mean_elements_under_law(state, t_s, model.params, model.env, law_vector(previous))
        model = measured_offsets(state, t_s, model)
    a_km, e = float(mean[0]), float(mean[1])
    if not (a_km > 0.0 and 0.0 <= e < 1.0):
        raise GuidanceRequestError("elements", f"need a > 0 and 0 <= e < 1, got a={a_km}, e={e}")
    if index < main_segments:
        remaining = main_segments - index
        fraction = 1.0 / remaining
        sol = solve_aware(mean, t_s, target, model, options, fraction, strict and index == 0)
        a_rate = sol.delta[0] / sol.tof_s
        if index < main_segments - 1:
            revs = whole_revolutions(fraction * sol.tof_s, mean, model, options)
            duration = quantize_s(revolution_time_s(mean, a_rate, revs, model), control_period_s)
            return _with_perigee(AwarePlan("main", index, sol.x_a, sol.tof_s, duration, revs,
                                           sol.delta, sol.limiting, mean, nodal=sol.nodal,
                                           power_overdrive=sol.overdrive), t_s, model)
        # the last main segment: the whole remaining change in whole revolutions (rounded up)
        revs = whole_revolutions(sol.tof_s, mean, model, options, "up")
        for _ in range(10):
            duration = quantize_s(revolution_time_s(mean, a_rate, revs, model), control_period_s)
            fixed = solve_aware(mean, t_s, target, model, options, 1.0, False, fixed_tof_s=duration)
            if fixed.needed_tof_s <= duration * (1.0 + 1e-9):
                break
            revs += 1
        return _with_perigee(AwarePlan("main", index, fixed.x_a, duration, duration, revs,
                                       fixed.delta, sol.limiting, mean, nodal=fixed.nodal,
                                       power_overdrive=fixed.overdrive), t_s, model)
    # trim: whole revolutions at a reduced current, its law refined by shooting on the model
    period = draconic_period_s(mean, model)
    revs = options.trim_revolutions
    averaged: AwarePlan | None = None
    for _ in range(20):
        duration = quantize_s(revolution_time_s(mean, 0.0, revs, model), control_period_s)
        fixed = solve_aware(mean, t_s, target, model, options, 1.0, False, fixed_tof_s=duration,
                            overdrive=False)
        if fixed.needed_tof_s * options.trim_margin <= duration * (1.0 + 1e-9):
            plan = _with_perigee(AwarePlan("trim", index, fixed.x_a, duration, duration, revs,
                                           fixed.delta, "duration", mean, nodal=fixed.nodal), t_s,
                                 model)
            averaged = averaged or plan
            x_a = shoot_trim(state, t_s, plan, fixed.keep, target, model, options)
            if np.all(np.isfinite(x_a)) and within_limits(x_a, plan, t_s, model, options):
                return dataclasses.replace(plan, x_a=x_a)
            if revs > 4 * options.trim_revolutions + averaged.revolutions:
                break  # the shooting keeps leaving the limits: fly the averaged law
        revs = max(revs + 1, math.ceil(fixed.needed_tof_s * options.trim_margin / period))
    if averaged is None:
        raise GuidanceRequestError("trim", f"no trim within the limits in {revs} revolutions")
    return averaged


def targeted_difference(mean: np.ndarray, goal: np.ndarray, nodal: bool) -> np.ndarray:
    """Mean elements minus the goal in the paper's order (a, e, omega, i, Omega), angles wrapped;
    ``nodal``: (a, e cos omega, e sin omega, i, Omega), the near-circular form."""
    out = np.array([mean[0] - goal[0], mean[1] - goal[1], wrap_pi(mean[4] - goal[4]),
                    mean[2] - goal[2], wrap_pi(mean[3] - goal[3])])
    if nodal:
        out[1] = mean[1] * math.cos(mean[4]) - goal[1] * math.cos(goal[4])
        out[2] = mean[1] * math.sin(mean[4]) - goal[1] * math.sin(goal[4])
    return out


def shoot_trim(state: np.ndarray, t_s: float, plan: AwarePlan, keep: tuple[int, ...],
               target: MovingTarget, model: PlantModel, options: AwareOptions,
               step_a: float | None = None) -> np.ndarray:
    """The trim's law X (the kept terms) refined by shooting: the plant model (its gravity, field
    and circuit: the guidance's own model) is flown from ``state`` for the trim's duration with the
    law, and the final current-off mean elements (the measure the transfer is judged by) are
    compared with the target there. F(X) = mean(T; X) - target(T) in the steered rows; chord
    Newton with the finite-difference Jacobian at the averaged-law guess ``plan.x_a``.

    Why: the orbit average (Eq. 14 computed numerically, ``averaged_matrix_numeric``) is the
    secular rate only. Over a finite segment the law's periodic response, at the orbit's and at
    the Earth's rotation frequency relative to the orbit plane (the IGRF's longitude structure),
    does not return to its start value, and the mean e-vector of a 1e-3 eccentricity orbit is
    moved by it (measured: 1e-6 per 0.1 A of sin 2u in a day on Landsat, 15 % of the trim's
    e-vector change, 0.01 deg of omega). Flown, it is included to the model's accuracy."""
    if options.shooting_iterations <= 0:
        return np.asarray(plan.x_a, dtype=float)
    from edt_core.physics import dop853
    from edt_core.physics.constants import DEFAULT_ATOL, DEFAULT_RTOL

    template = law_vector(plan)
    t_end = t_s + plan.duration_s
    goal = target.at(t_end, model)
    y0 = np.asarray(state, dtype=float)

    def residual(x: np.ndarray) -> np.ndarray:
        law = template.copy()
        law[:5] = x
        y, _, _, _, _ = dop853.integrate(y0, t_s, t_end, 0.0, DEFAULT_RTOL, DEFAULT_ATOL,
                                         model.params, law, dop853.MODE_MEAN_PERIGEE, 0.0,
                                         np.eye(3), 1.0, model.env)
        m = mean_elements(y, t_end, model.params, model.env)
        return targeted_difference(m, goal, plan.nodal)[list(keep)]

    x = np.array(plan.x_a, dtype=float)
    h = 0.02 * model.current_limit_a if step_a is None else step_a
    f = residual(x)
    jac = np.empty((len(keep), len(keep)))
    for col, k in enumerate(keep):
        probe = x.copy()
        probe[k] += h
        jac[:, col] = (residual(probe) - f) / h
    for iteration in range(options.shooting_iterations):
        step = np.linalg.lstsq(jac, -f, rcond=None)[0]  # solve, also if a row has no authority
        x[list(keep)] += step
        if float(np.max(np.abs(step))) < 1e-9 * model.current_limit_a:
            break
        if iteration < options.shooting_iterations - 1:
            f = residual(x)
    return x


def within_limits(x_a: np.ndarray, plan: AwarePlan, t_s: float, model: PlantModel,
                  options: AwareOptions) -> bool:
    """True if the law X keeps both limits on the enumeration grid of :func:`scaled_tof_s`."""
    y = np.asarray(x_a, dtype=float) * plan.duration_s
    mid = _advance_mean(plan.mean_start, plan.delta, 0.5, 0.5 * plan.duration_s, model)
    if plan.nodal:
        mid[4] = 0.0
        need, _ = scaled_tof_s(y, mid, 0.0, 0.0, t_s + 0.5 * plan.duration_s, model, options)
    else:
        need, _ = scaled_tof_s(y, mid, float(plan.mean_start[4]), float(plan.delta[2]),
                               t_s + 0.5 * plan.duration_s, model, options)
    return need <= plan.duration_s * (1.0 + 1e-9)


class AwareSchedule:
    """The environment-aware segment scheme run against integer-nanosecond time (like
    ``segments.SegmentSchedule``, but fed the inertial state, which the mean elements need)."""

    def __init__(self, target: MovingTarget, segments: int, model: PlantModel,
                 options: AwareOptions = AwareOptions(), control_period_s: float | None = None) -> None:
        if segments < 1:
            raise ValueError(f"segments: must be >= 1, got {segments}")
        self.target = target
        self.segments = segments
        self.model = model
        self.options = options
        self.control_period_s = control_period_s
        self.plan: AwarePlan | None = None
        self.start_ns = 0
        self.end_ns = 0
        self.finished = False

    def update(self, t_ns: int, state: np.ndarray) -> AwarePlan | None:
        """Return the new plan if a segment starts at ``t_ns``, else None; sets ``finished``."""
        if self.finished:
            return None
        if self.plan is not None and t_ns < self.end_ns:
            return None
        index = 0 if self.plan is None else self.plan.index + 1
        if index >= self.segments + self.options.trims:
            self.finished = True
            return None
        self.plan = self._plan(index, np.asarray(state, dtype=float), t_ns / NS_PER_S)
        self.start_ns = t_ns
        self.end_ns = t_ns + int(round(self.plan.duration_s * NS_PER_S))
        return self.plan

    def _plan(self, index: int, state: np.ndarray, t_s: float) -> AwarePlan:
        """Segment ``index`` planned from the inertial ``state`` at ``t_s`` (:func:`plan_aware`)."""
        return plan_aware(index, self.segments, state, t_s, self.target, self.model, self.options,
                          self.control_period_s, strict=self.plan is None, previous=self.plan)
