"""The environment-aware law X for the remaining change, solved from the mean elements at a segment start.

1. **Moving target.** The change asked of the tether is the target at the *predicted end* t_f minus
   where the vehicle's own J2 drift takes it by then (``aware.drift.change_asked``). t_f depends on
   the law's TOF and the TOF on the change: fixed-point iteration (:func:`solve_aware`). Elements
   listed in ``free`` (argp, raan) are left where they end up (their rows and the matching law
   coefficients are dropped, :func:`kept_indices`). Near-circular orbits with omega targeted use
   the e-vector form (:func:`use_nodal`), the mean e-vector propagated under J2's apsidal rotation
   (:func:`e_vector_propagation`).
2. **Field-aware matrix.** A (Eq. 14) is computed numerically from the plant's own field model
   (``numerical_average``) at the predicted mid-segment mean elements, averaged over the Earth's
   rotation. It carries the field's polarity (IGRF's is the reverse of the paper's dipole), its
   tilt and its strength.
3. **Power-aware TOF (Eq. 16 generalised,** :func:`scaled_tof_s`). The law X = Y / TOF is scaled so
   that on every point of the enumeration grid (nu over [0, 2 pi), omega over the range it sweeps
   until t_f, including its J2 drift) both |I| <= I_limit and the supply power
   P = I (I R - V_emf) <= P_max hold, with V_emf computed from the field model on that grid at the
   mid-segment elements and at ``POWER_PHASES`` Earth rotation angles (the worst one counts). For
   each point the largest feasible 1/TOF is the positive root of R Y^2 s^2 - Y V s = P_max; the TOF
   is the largest 1/s over the grid. Where the power limit sets that TOF, the main segments fly the
   **power overdrive** instead (``power_overdrive``): a law ``options.power_overdrive`` (K = 1.5)
   times the one that fits everywhere, clipped into both limits by the controller, solved with the
   exact averages of the clipped current (Eq. 14 replaced; the bound is tight only where the EMF
   peaks).

Units: km, s, kg, A, rad, V, W.
"""

import math
from dataclasses import dataclass

import numpy as np

from edt_core.guidance.aware import power_overdrive
from edt_core.guidance.aware.drift import advance_mean, change_asked, own_drift
from edt_core.guidance.aware.options import AwareOptions
from edt_core.guidance.element_order import free_paper_rows
from edt_core.guidance.law.current_law import enumeration_grid, law_current_grid_a
from edt_core.guidance.onboard_model import MovingTarget, PlantModel
from edt_core.guidance.request import CHANGE_NAMES, GuidanceRequestError, uncontrollable_elements
from edt_core.physics.numerical_average import averaged_matrix_numeric, emf_grid_v
from edt_core.physics.tether_circuit import current_band_on_a

N_PHASE: int = 16
"""Earth rotation angles the numerical average is taken over [-]."""
POWER_PHASES: int = 16
"""Earth rotation angles at which the power limit is enumerated [-]."""
POWER_GRID_STEP_RAD: float = math.radians(5.0)
"""Step of the (nu, omega) grid of the power enumeration [rad]."""
NODAL_BELOW_E: float = 0.005
"""Mean eccentricities (now and target) below this use the nodal e-vector form [-]."""


def kept_indices(mean: np.ndarray, free: tuple[str, ...], delta: np.ndarray, strict: bool) -> list[int]:
    """Indices of Delta steered: not free, and controllable at these elements."""
    dropped = uncontrollable_elements(float(mean[1]), float(mean[2]))
    if strict:
        for k, reason in dropped.items():
            if delta[k] != 0.0 and CHANGE_NAMES[k] not in ("argp_deg", "raan_deg"):
                raise GuidanceRequestError(CHANGE_NAMES[k], f"cannot be changed: {reason}")
    keep = [k for k in range(5) if k not in dropped and k not in free_paper_rows(free)]
    if not keep:
        raise GuidanceRequestError("change", "nothing the tether can change is requested")
    return keep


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
    nu_p, argp_p = enumeration_grid(argp_start, argp_sweep, POWER_GRID_STEP_RAD)
    law = law_current_grid_a(y_as, nu_p, argp_p)[None, :, :]
    step = POWER_GRID_STEP_RAD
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
                            model.params, model.env, POWER_PHASES)
        for j, k in enumerate(missing):
            nodes[k] = values[:, j, :]
    emf = model.supply_emf_v(np.stack([nodes[int(k)] for k in index], axis=1))
    power = model.power_limit_w
    r = model.resistance_ohm
    disc = np.sqrt(law * law * emf * emf + 4.0 * r * law * law * power)
    inv_s = (disc - law * emf) / (2.0 * power)  # 1/s of the positive root, per point
    tof_power = float(np.max(inv_s))
    if tof_power > tof_current:
        return tof_power, "power"
    return tof_current, "current"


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
    return (max(float(mean[1]), float(target.elements[1])) < NODAL_BELOW_E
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


def nodal_e_change(mean: np.ndarray, goal: np.ndarray, tof_s: float,
                   model: PlantModel) -> tuple[np.ndarray, np.ndarray]:
    """(Delta, M) of the nodal form: Delta the change of the mean e-vector (e cos omega,
    e sin omega) the tether must make over ``tof_s`` to reach the ``goal``'s, J2's rotation of the
    vehicle's own e-vector taken out, and M of :func:`e_vector_propagation` (M / tof_s maps the
    averaged rates of the e-vector rows onto it)."""
    rot, prop = e_vector_propagation(mean, goal, tof_s, model)
    e0 = float(mean[1]) * np.array([math.cos(mean[4]), math.sin(mean[4])])
    e_goal = float(goal[1]) * np.array([math.cos(goal[4]), math.sin(goal[4])])
    return e_goal - rot @ e0, prop


def nodal_kept_rows(mean: np.ndarray, free: tuple[str, ...]) -> list[int]:
    """The paper-ordered rows the nodal form steers: controllable at the mean inclination and not
    left free."""
    dropped = uncontrollable_elements(1.0, float(mean[2]))
    return [k for k in range(5) if k not in dropped and k not in free_paper_rows(free)]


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
        keep = nodal_kept_rows(mean, options.free)
    for iteration in range(options.iterations):
        goal = target.at(t_s + tof, model)
        drift = own_drift(mean, goal, tof, model)
        delta = change_asked(mean, goal, drift)
        if keep is None:
            keep = kept_indices(mean, options.free, delta, strict)
        for k in range(5):
            if k not in keep:
                delta[k] = 0.0
        seg = segment_fraction * tof
        mid = advance_mean(mean, delta, 0.5 * segment_fraction, 0.5 * seg, model)
        matrix = averaged_matrix_numeric(mid, t_s + 0.5 * seg, model.params, model.env,
                                         options.n_nu, N_PHASE, nodal)
        if nodal:
            delta[1:3], prop = nodal_e_change(mean, goal, tof, model)
            matrix[1:3] = (prop / tof) @ matrix[1:3]
        matrix = np.asarray(model.authority_gains)[:, None] * matrix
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
            tof = secant_fixed_point(od_history)
        else:
            solution = AwareSolution(y / need, need, need, delta, limiting, nodal, tuple(keep))
            converged = abs(need - tof) < 1e-3
            tof = need
        if iteration == 0:
            emf_cache.clear()  # the first guess of the TOF (a day) put the mid-segment elsewhere
        if converged:
            break
    return solution


def secant_fixed_point(history: list[tuple[float, float]]) -> float:
    """The next TOF of the fixed point TOF = F(TOF) from its (input, output) pairs: the secant
    step through the last two (F' turns negative near the fixed point, where plain iteration
    oscillates), else F's."""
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
                                                    options.n_nu, N_PHASE, nodal)
    lo, hi = current_band_on_a(model.supply_emf_v(emf), model.resistance_ohm, model.current_limit_a,
                               model.power_limit_w)
    row_map = np.diag(np.asarray(model.authority_gains, dtype=float))
    if nodal and prop is not None:
        row_map[1:3, 1:3] = row_map[1:3, 1:3] @ (prop / tof_s)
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
    except power_overdrive.PowerOverdriveError:
        return AwareSolution(y / tof_s, tof_s, 2.0 * tof_s, delta, "power", nodal, tuple(keep))
    k = avg.overdrive(x)
    need = tof_s if k <= options.power_overdrive * (1.0 + 1e-9) else tof_s * k / options.power_overdrive
    return AwareSolution(x, tof_s, need, delta, "power", nodal, tuple(keep), k)
