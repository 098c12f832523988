"""The least flight time any current within the limits could achieve: a linear-programming bound.

At fixed (mid-transfer) elements the instantaneous element rates are linear in the current,
d(el)/dt = b(u, theta) I, with b from the Gauss equations of the force per ampere
(L / m) e_r x B(r, t) on the plant's field model (``numerical_average.force_grid``,
``gauss_rates``) at the argument of latitude u and the Earth's rotation angle theta. Over a transfer
of many days the vehicle visits every (u, theta) pair with the time weight dt/du / period (uniform
in theta), so a profile I(u, theta) changes the elements by T * mean_{u,theta}(b I). With s = 1/T
the least T is the linear programme

    maximise s  subject to  mean(b I) = Delta_0 s + Delta_1,  I_lo(u, theta) <= I <= I_hi(u, theta),

where Delta(T) = Delta_0 + Delta_1 T is the change the precise guidance asks for (the target's and
the vehicle's own J2 drift over T make it linear in T: ``aware.drift.own_drift``/``change_asked``), and
[I_lo, I_hi] is the feasible band ``tether_circuit.current_band_a``: |I| <= I_max and the supply's
peak power I (I R - V_emf) <= P_max. Free elements (``argp``, ``raan``) are not constrained. For a
near-circular orbit the e-vector rows take the guidance's form (the apsidal rotation over T,
``e_vector_propagation``), and the mid-transfer elements move with T: both are fixed by a secant
iteration on T (``aware.solve.secant_fixed_point``), the LP solved at each step (scipy's HiGHS).

Variants: a current depending on u only (the band the intersection over theta, the rates the mean
over theta) and no power limit (the band [-I_max, I_max]). It is a bound of the averaged problem
at one set of elements: the elements' motion along the transfer and the short-period terms are
not in it. Units: km, s, rad, A, V, W.
"""

import math
from dataclasses import dataclass

import numpy as np

from edt_core.guidance.aware.drift import advance_mean, change_asked, measured_offsets, own_drift
from edt_core.guidance.aware.options import AwareOptions
from edt_core.guidance.aware.solve import (
    kept_indices,
    nodal_e_change,
    nodal_kept_rows,
    secant_fixed_point,
    use_nodal,
)
from edt_core.guidance.onboard_model import MovingTarget, PlantModel
from edt_core.guidance.request import CHANGE_NAMES, GuidanceRequestError
from edt_core.physics.available_band import available_band_grid
from edt_core.physics.environment import ENV_OMEGA, ENV_THETA0
from edt_core.physics.mean_elements import mean_elements
from edt_core.physics.numerical_average import emf_grid_v, force_grid, gauss_rates
from edt_core.physics.tether_circuit import current_band_on_a

DAY_S: float = 86400.0
NODAL_NAMES: tuple[str, ...] = ("a_km", "e (e-vector x)", "argp_deg (e-vector y)", "i_deg", "raan_deg")
"""Names of the rows in the nodal (e-vector) form, for error messages."""
VARIANTS: tuple[tuple[str, bool, bool], ...] = (
    ("bound", True, True), ("bound_u_only", False, True),
    ("bound_no_power_limit", True, False), ("bound_u_only_no_power_limit", False, False))
"""(name, the current may follow theta, the power limit holds) of each bound computed."""
ROUND_OFF: float = 1e-12
"""Relative size of a change that counts as zero (a: times a; e and angles: absolute) [-]."""
BAND_THETA_FACTOR: int = 4
"""Earth rotation angles of the u-only band's intersection, per angle of the grid [-]."""


@dataclass(frozen=True)
class BoundGrid:
    """The (u, theta) grid of the average."""

    n_u: int = 96
    """Argument-of-latitude (true-anomaly) nodes over one orbit [-]."""
    n_theta: int = 16
    """Earth rotation angles over a sidereal day [-]."""
    tol: float = 1e-9
    """Relative change of T between iterations at which the iteration stops [-]."""
    iterations: int = 40
    settle_tol: float = 1e-5
    """After ``iterations`` without ``tol``: the iterate with the least relative |F(T) - T| is
    taken if that is within this. The LP's optimum can move in steps (a change of vertex), and
    the iteration then cycles around the step, within a few 1e-6 of T: 1e-5 of T is a few control
    steps of a plan re-made every 1/40 of the transfer [-]."""


@dataclass(frozen=True)
class RateGrid:
    """Element rates per ampere and the current band on the grid (rows as ``gauss_rates``)."""

    rates: np.ndarray
    """(n_theta, n_u, 5): b(u, theta) [element/s per A] times the node's time share."""
    lo_a: np.ndarray
    """(n_theta, n_u) lower end of the band [A]."""
    hi_a: np.ndarray
    band_u_lo_a: np.ndarray | None
    """(n_u,) the band of a current depending on u only: the intersection over theta [A]; None
    for a grid made without it (``rate_grid(..., u_band=False)``)."""
    band_u_hi_a: np.ndarray | None
    emf_v: np.ndarray
    """(n_theta, n_u) the motional EMF [V]."""
    share: np.ndarray
    """(n_theta, n_u) the point's share of the time [-] (sums to 1)."""


@dataclass(frozen=True)
class PosedChange:
    """The change the guidance asks for over a TOF, and the elements the rates are taken at."""

    delta: np.ndarray
    """Paper order (a, e, omega, i, Omega); nodal: the e-vector's change in rows 1, 2."""
    row_map: np.ndarray
    """5 x 5: the change over T is T * row_map @ (the averaged rates)."""
    mid: np.ndarray
    """Mid-transfer mean elements [a, e, i, Omega, omega]."""
    t_mid_s: float


@dataclass(frozen=True)
class VariantBound:
    """One bound: its TOF, the change it was solved for and where."""

    tof_s: float
    posed: PosedChange
    iterations: int
    costates: np.ndarray
    """lambda of the targeted rows (``keep``; the LP's duals), scaled so that lambda . Delta = 1:
    the optimum sits at the band's upper end where lambda . b(u, theta) > 0, at its lower end
    where it is < 0 (``switching``), inside it on at most len(keep) grid points (an LP vertex).
    b as the LP's rows: nodal, the e-vector rows through ``PosedChange.row_map``."""
    current_a: np.ndarray
    """(n_theta, n_u) the optimum's current on the grid [A] (u only: the same for every theta)."""
    mean_power_w: float
    """Time-averaged supply power I (I R - V_emf) of the optimum [W] (< 0: harvesting)."""
    peak_power_w: float
    at_band_end_share: float
    """Share of the time the optimum's current is at an end of the band [-]."""
    switching: np.ndarray
    """(n_theta, n_u) lambda . b(u, theta) times the point's time share (u only: summed over
    theta) [-]: its sign picks the end of the band."""
    band_a: tuple[np.ndarray, np.ndarray]
    """(lo, hi), each (n_theta, n_u): the band the optimum was within [A]."""
    rates: RateGrid

    @property
    def energy_j(self) -> float:
        """Supply energy drawn over the bound's TOF, the integral of P dt [J]."""
        return self.mean_power_w * self.tof_s


@dataclass(frozen=True)
class TimeBound:
    """All variants (``VARIANTS``) at the start state."""

    variants: dict[str, VariantBound]
    keep: tuple[int, ...]
    nodal: bool
    grid: BoundGrid
    mean_start: np.ndarray
    model: PlantModel
    """The plant model with the measured own-drift offsets the change was posed with."""


def grid_time_s(mid: np.ndarray, t_s: float, model: PlantModel, grid: BoundGrid) -> float:
    """``t_s`` moved by less than a day / n_theta so that the grid's Earth rotation angles sit at
    fixed angles from the orbit's node: the grid then samples the same relative longitudes whatever
    the TOF (else the sampling noise of a coarse grid makes the bound jump with T)."""
    omega_e = model.env[ENV_OMEGA]
    if model.env.size <= 1 or not omega_e > 0.0:
        return t_s
    step = 2.0 * math.pi / grid.n_theta
    phase = model.env[ENV_THETA0] + omega_e * t_s - float(mid[3])
    return t_s - (phase - step * round(phase / step)) / omega_e


def rate_grid(mid: np.ndarray, t_s: float, model: PlantModel, grid: BoundGrid, nodal: bool,
              power_limited: bool, u_band: bool = True) -> RateGrid:
    """b(u, theta) weighted by time, and the band of currents within the limits, at ``mid``.

    The band of the u-only variant (``band_u_*``, made only if ``u_band``) is the intersection
    over ``BAND_THETA_FACTOR`` times more Earth rotation angles: a minimum over a coarse sample
    overstates it."""
    at = np.asarray(mid[:5], dtype=float)
    t_grid = grid_time_s(at, t_s, model, grid)
    geo, weight, _, force, emf = force_grid(at, t_grid, model.params, model.env, grid.n_u,
                                            grid.n_theta, nodal, True)
    rates = gauss_rates(at, model.params[0], geo, force, nodal)
    rates = rates * (weight[None, :, None] / grid.n_theta)
    emf = model.supply_emf_v(emf)
    power = model.power_limit_w if power_limited else math.inf
    lo, hi = available_band_grid(*_band_a(emf, model, power_limited), at, t_grid, model.params, model.env,
                                 power)
    share = np.broadcast_to(weight[None, :] / grid.n_theta, emf.shape)
    if not u_band:
        return RateGrid(rates, lo, hi, None, None, emf, share)
    nu = 2.0 * math.pi * np.arange(grid.n_u) / grid.n_u
    fine = emf_grid_v(at, at[4:5], nu, t_grid, model.params, model.env,
                      BAND_THETA_FACTOR * grid.n_theta)[:, 0, :]
    lo_u, hi_u = _band_a(model.supply_emf_v(fine), model, power_limited)
    return RateGrid(rates, lo, hi, np.maximum(lo_u.max(axis=0), lo.max(axis=0)),
                    np.minimum(hi_u.min(axis=0), hi.min(axis=0)), emf, share)


def _band_a(emf: np.ndarray, model: PlantModel, power_limited: bool) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) [A] of the currents within |I| <= I_max and, if ``power_limited``, P <= P_max."""
    power = model.power_limit_w if power_limited else math.inf
    return current_band_on_a(emf, model.resistance_ohm, model.current_limit_a, power)


def pose_change(mean: np.ndarray, t_s: float, target: MovingTarget, model: PlantModel,
                tof_s: float, keep: tuple[int, ...], nodal: bool) -> PosedChange:
    """The change over ``tof_s`` as ``aware.solve.solve_aware`` poses it for the whole transfer
    (segment fraction 1): the target where it is at the end minus the vehicle's own drift."""
    goal = target.at(t_s + tof_s, model)
    delta = change_asked(mean, goal, own_drift(mean, goal, tof_s, model))
    delta[[k for k in range(5) if k not in keep]] = 0.0
    mid = advance_mean(mean, delta, 0.5, 0.5 * tof_s, model)
    row_map = np.eye(5)
    if nodal:
        delta[1:3], prop = nodal_e_change(mean, goal, tof_s, model)
        row_map[1:3, 1:3] = prop / tof_s
    return PosedChange(delta, row_map, mid, t_s + 0.5 * tof_s)


@dataclass(frozen=True)
class LpSolution:
    """The LP's optimum: s = 1/T [1/s], the current on the variables [A] and the duals of the
    (unscaled) equality rows."""

    s: float
    current_a: np.ndarray | None
    duals: np.ndarray | None


def _lp_max_rate_scale(a_eq: np.ndarray, d0: np.ndarray, d1: np.ndarray, lo: np.ndarray,
                       hi: np.ndarray) -> LpSolution | None:
    """max s >= 0 [1/s] with a_eq I = d0 s + d1 and lo <= I <= hi; None if infeasible, s = inf if
    unbounded. The rows are scaled to unit size and s is solved in 1/day."""
    # imported here: scipy.optimize costs every node and edt command 0.3 s of start-up
    from scipy.optimize import linprog

    scale = np.max(np.abs(a_eq), axis=1) * max(float(np.max(np.abs(hi))), float(np.max(np.abs(lo))))
    scale = np.where(scale > 0.0, scale, np.maximum(np.abs(d0) / DAY_S + np.abs(d1), 1e-300))
    a_rows = np.hstack([a_eq, -(d0 / DAY_S)[:, None]]) / scale[:, None]
    cost = np.zeros(a_rows.shape[1])
    cost[-1] = -1.0
    bounds = np.column_stack([np.append(lo, 0.0), np.append(hi, np.inf)])
    res = linprog(cost, A_eq=a_rows, b_eq=d1 / scale, bounds=bounds, method="highs")
    if res.status == 3:
        return LpSolution(math.inf, None, None)
    if res.status != 0:
        return None
    return LpSolution(float(res.x[-1]) / DAY_S, res.x[:-1], np.asarray(res.eqlin.marginals) / scale)


def _lp_rows(grid: RateGrid, posed: PosedChange, keep: tuple[int, ...],
             follow_theta: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(a_eq, lo, hi) over the variables: I at every (theta, u), or at every u (the band the
    intersection over theta, the rates summed over it)."""
    rates = np.einsum("rc,jkc->rjk", posed.row_map, grid.rates)[list(keep)]
    if follow_theta:
        return rates.reshape(len(keep), -1), grid.lo_a.ravel(), grid.hi_a.ravel()
    return rates.sum(axis=1), grid.band_u_lo_a, grid.band_u_hi_a


def _unreachable(a_eq: np.ndarray, d0: np.ndarray, d1: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                 keep: tuple[int, ...], nodal: bool, tof_s: float) -> GuidanceRequestError:
    """The error naming the element that no current within the band can change as asked (each
    alone first; else the targeted ones together)."""
    names = NODAL_NAMES if nodal else CHANGE_NAMES
    for row, k in enumerate(keep):
        sol = _lp_max_rate_scale(a_eq[row:row + 1], d0[row:row + 1], d1[row:row + 1], lo, hi)
        if sol is None or sol.s <= 0.0:
            return GuidanceRequestError(names[k], "unreachable: no current within the limits "
                                        "changes it as asked (at the mid-transfer elements, "
                                        f"TOF guess {tof_s / 3600.0:.4g} h)")
    return GuidanceRequestError("change", "unreachable: no current within the limits makes the "
                                f"targeted changes ({', '.join(names[k] for k in keep)}) together")


def _lp_of_tof(mean: np.ndarray, t_s: float, target: MovingTarget, model: PlantModel,
               keep: tuple[int, ...], nodal: bool, grid: BoundGrid, follow_theta: bool,
               power_limited: bool, tof: float) -> tuple[float, LpSolution, tuple, RateGrid]:
    """(F(T), its LP, rows, rates): the least TOF of the LP posed at the TOF ``tof`` [s]."""
    posed = pose_change(mean, t_s, target, model, tof, keep, nodal)
    step = 1e-6 * tof
    d1 = (pose_change(mean, t_s, target, model, tof + step, keep, nodal).delta - posed.delta) / step
    d0 = posed.delta - d1 * tof
    d0k, d1k = d0[list(keep)], d1[list(keep)]
    size = np.array([ROUND_OFF * (float(mean[0]) if k == 0 else 1.0) for k in keep])
    if np.all(np.abs(d0k) <= size) and np.all(np.abs(d1k) * tof <= size):
        raise GuidanceRequestError("change", "empty request: every targeted change is zero "
                                   "(to round-off)")
    rates = rate_grid(posed.mid, posed.t_mid_s, model, grid, nodal, power_limited,
                      u_band=not follow_theta)
    rows = _lp_rows(rates, posed, keep, follow_theta)
    sol = _lp_max_rate_scale(*rows[:1], d0k, d1k, *rows[1:])
    if sol is None or sol.s <= 0.0:
        raise _unreachable(rows[0], d0k, d1k, rows[1], rows[2], keep, nodal, tof)
    new = 1.0 / sol.s
    if not new > 0.0 or sol.current_a is None:
        raise GuidanceRequestError("change", "the targeted change needs no time: nothing to do")
    return new, sol, rows, rates


def _sign_change(history: list[tuple[float, float]]) -> tuple[float, float] | None:
    """The narrowest (T_a, T_b) among the iterates with F(T) - T > 0 at T_a and < 0 at T_b."""
    above = [t for t, f in history if f > t]
    below = [t for t, f in history if f < t]
    pairs = [(a, b) for a in above for b in below]
    return min(pairs, key=lambda pair: abs(pair[0] - pair[1])) if pairs else None


def least_tof(mean: np.ndarray, t_s: float, target: MovingTarget, model: PlantModel,
              keep: tuple[int, ...], nodal: bool, grid: BoundGrid, follow_theta: bool,
              power_limited: bool, tof_guess_s: float = 10.0 * DAY_S) -> VariantBound:
    """The least TOF of one variant: the LP at the change and mid-transfer elements of the TOF,
    iterated to the fixed point (the change's linear part in T is in the LP itself).

    An iteration that neither converges nor settles (``BoundGrid.settle_tol``) bisects F(T) - T
    between the nearest iterates of opposite sign, until an iterate settles or the bracket is
    within ``settle_tol``: then F jumps across T = F(T) there, and the bound is F at the bracket's
    upper end T_b (the least T at which the LP posed at T reaches the change within T lies in the
    bracket; F(T_b) < T_b keeps the bound below it). F jumps where a cell's modelled EMF changes
    sign under an availability that caps the drag mode only: the cell's band flips.
    """
    tof = tof_guess_s
    history: list[tuple[float, float]] = []
    settled: tuple[float, float, LpSolution, tuple, RateGrid] | None = None
    """(relative |F(T) - T|, F(T), its LP, rows, rates) of the best iterate so far."""

    def lp_at(tof_s: float) -> tuple[float, LpSolution, tuple, RateGrid]:
        return _lp_of_tof(mean, t_s, target, model, keep, nodal, grid, follow_theta, power_limited, tof_s)

    def solved(new: float, sol: LpSolution, rows: tuple, rates: RateGrid, iteration: int) -> VariantBound:
        return _variant(new, pose_change(mean, t_s, target, model, new, keep, nodal), iteration, sol,
                        rows, rates, model)

    for iteration in range(1, grid.iterations + 1):
        new, sol, rows, rates = lp_at(tof)
        if abs(new - tof) <= grid.tol * new:
            return solved(new, sol, rows, rates, iteration)
        residual = abs(new - tof) / new
        if settled is None or residual < settled[0]:
            settled = (residual, new, sol, rows, rates)
        history.append((tof, new))
        tof = secant_fixed_point(history)
        if not tof > 0.0:
            tof = new
    if settled is not None and settled[0] <= grid.settle_tol:
        _, new, sol, rows, rates = settled
        return solved(new, sol, rows, rates, grid.iterations)
    bracket = _sign_change(history)
    for iteration in range(grid.iterations + 1, 2 * grid.iterations + 1):
        if bracket is None:
            break
        if bracket[1] - bracket[0] <= grid.settle_tol * bracket[1]:
            new, sol, rows, rates = lp_at(bracket[1])
            return solved(new, sol, rows, rates, iteration)
        tof = 0.5 * (bracket[0] + bracket[1])
        new, sol, rows, rates = lp_at(tof)
        if abs(new - tof) <= grid.settle_tol * new:
            return solved(new, sol, rows, rates, iteration)
        bracket = (tof, bracket[1]) if new > tof else (bracket[0], tof)
    raise GuidanceRequestError("change", f"the bound's iteration on T did not converge in "
                               f"{grid.iterations} steps nor bracket F(T) = T (last {tof / 3600.0:.6g} h)")


def _variant(tof_s: float, posed: PosedChange, iterations: int, sol: LpSolution,
             rows: tuple[np.ndarray, np.ndarray, np.ndarray], rates: RateGrid,
             model: PlantModel) -> VariantBound:
    """The bound with its optimum: costates, current, power."""
    a_eq, lo, hi = rows

    def grid_shaped(values: np.ndarray) -> np.ndarray:
        """A vector over the LP's variables as (n_theta, n_u) (u only: repeated over theta)."""
        return np.broadcast_to(values.reshape(-1, rates.share.shape[1]), rates.share.shape)

    current = grid_shaped(sol.current_a)
    power = current * (current * model.resistance_ohm - rates.emf_v)
    # a_eq I is Delta(T) / T: this makes lambda . Delta = 1
    costates = sol.duals / (tof_s * float(sol.duals @ (a_eq @ sol.current_a)))
    span = np.maximum(hi - lo, 1e-300)
    at_end = np.minimum(sol.current_a - lo, hi - sol.current_a) <= 1e-9 * span
    return VariantBound(tof_s, posed, iterations, costates, current,
                        float(np.sum(rates.share * power)), float(np.max(power)),
                        float(np.sum(rates.share * grid_shaped(at_end))),
                        grid_shaped(costates @ a_eq), (grid_shaped(lo), grid_shaped(hi)), rates)


def targeted_indices(mean: np.ndarray, t_s: float, target: MovingTarget, model: PlantModel,
                     free: tuple[str, ...], nodal: bool) -> tuple[int, ...]:
    """The rows the guidance steers (``solve_aware``): not free and controllable here."""
    if nodal:
        return tuple(nodal_kept_rows(mean, free))
    goal = target.at(t_s + DAY_S, model)
    delta = change_asked(mean, goal, own_drift(mean, goal, DAY_S, model))
    return tuple(kept_indices(mean, free, delta, strict=True))


def time_bound(state: np.ndarray, t_s: float, target: MovingTarget, model: PlantModel,
               free: tuple[str, ...] = (), grid: BoundGrid = BoundGrid(),
               variants: tuple[tuple[str, bool, bool], ...] = VARIANTS) -> TimeBound:
    """Every bound of ``variants`` for the transfer from the inertial ``state`` at ``t_s`` (mean
    elements and measured own-drift offsets as the precise guidance's first plan takes them)."""
    mean = mean_elements(np.asarray(state, dtype=float), t_s, model.params, model.env)
    model = measured_offsets(state, t_s, model, mean)
    nodal = use_nodal(mean, target, AwareOptions(free=free))
    keep = targeted_indices(mean, t_s, target, model, free, nodal)
    out: dict[str, VariantBound] = {}
    guess = 10.0 * DAY_S
    for name, follow_theta, power_limited in variants:
        out[name] = least_tof(mean, t_s, target, model, keep, nodal, grid, follow_theta,
                              power_limited, guess)
        guess = out[name].tof_s
    return TimeBound(out, keep, nodal, grid, mean, model)
