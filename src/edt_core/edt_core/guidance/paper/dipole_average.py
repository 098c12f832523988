"""Exact orbit averages of the clipped, overdriven current law at fixed elements.

The overdrive law commands ``I = clip(K * law(nu, u), -limit, +limit)`` with ``law`` the law of
Eq. 11 scaled as the paper scales it (its enumerated maximum equals the limit, Eq. 16) and ``K >= 1``
the overdrive; ``K = 1`` is the paper's law, ``K = inf`` the sign law ``limit * sign(law)``. Clipping
makes the orbit averages nonlinear in X, so Eq. 14 no longer holds; here they are computed exactly
at fixed elements (no expansion in e): the Gauss equations of the aligned dipole's tether force
(Eq. 6 before its expansion), weighted by dt = r^2 / h dnu, integrated over one orbit piecewise
between the anomalies where the clipped current has a kink or a jump (the roots of
``K law = +-limit``, or of ``law = 0`` for the sign law, found on a grid and refined by bisection),
with Gauss-Legendre quadrature on each smooth piece. For an unclipped law the result is the exact
matrix of docs/paper_notes.md times X. Also the law's short-period part, the latitude drift and the
first-order change over an arc (``paper.precise``).

Units as in the rest of the core: km, s, kg, A, rad; rates in the paper's order
(a [km/s], e [1/s], omega, i, Omega [rad/s]).
"""

import math
from dataclasses import dataclass

import numpy as np

from edt_core.guidance.law.current_law import law_current_grid_a
from edt_core.physics.constants import MU_EARTH_KM3_S2, MU_MAGNETIC_T_KM3
from edt_core.physics.elements import keplerian_period_s

GL_NODES: int = 32
ROOT_GRID: int = 720
_GL_X, _GL_W = np.polynomial.legendre.leggauss(GL_NODES)
TWO_PI = 2.0 * math.pi


def is_sign_law(overdrive: float) -> bool:
    """True for K = inf (the sign law)."""
    return math.isinf(overdrive)


def basis(nu_rad: np.ndarray, argp_rad: float) -> np.ndarray:
    """The basis currents of Eq. 11, (1, cos nu, sin nu, cos 2u, sin 2u), as rows (5 x n)."""
    nu = np.asarray(nu_rad, dtype=float)
    two_u = 2.0 * (nu + argp_rad)
    return np.vstack([np.ones_like(nu), np.cos(nu), np.sin(nu), np.cos(two_u), np.sin(two_u)])


def law_values(x_a: np.ndarray, nu_rad: np.ndarray, argp_rad: float) -> np.ndarray:
    """Eq. 11 at the anomalies ``nu_rad`` and a fixed omega [A]."""
    return law_current_grid_a(x_a, np.atleast_1d(nu_rad), np.array([argp_rad]))[0]


def _law_slope(x_a: np.ndarray, nu: np.ndarray, argp_rad: float) -> np.ndarray:
    two_u = 2.0 * (nu + argp_rad)
    return (-x_a[1] * np.sin(nu) + x_a[2] * np.cos(nu) - 2.0 * x_a[3] * np.sin(two_u)
            + 2.0 * x_a[4] * np.cos(two_u))


def clipped_current_a(x_a: np.ndarray, nu_rad: np.ndarray, argp_rad: float, overdrive: float,
                      limit_a: float) -> np.ndarray:
    """clip(K law, -limit, limit) [A]; the sign law times the limit for K = inf."""
    law = law_values(x_a, nu_rad, argp_rad)
    if is_sign_law(overdrive):
        return limit_a * np.sign(law)
    return np.clip(overdrive * law, -limit_a, limit_a)


def rate_density(a_km: float, e: float, inclination_rad: float, argp_rad: float, mass_kg: float,
                 tether_length_km: float, nu_rad: np.ndarray) -> np.ndarray:
    """Density in nu of the orbit-averaged rates per ampere (5 x n, paper order).

    ``integral over [0, 2 pi) of density(nu) I(nu) dnu`` is the orbit-averaged rate for the current
    I(nu) at fixed elements: the Gauss equations of the vertical tether's force (radial part 0,
    transverse k cos i / r^3, normal -k sin i cos u / r^3 with k = L mu_m / m per ampere) times
    dt/dnu = r^2 / h, over the period. The omega row is 0 at e = 0 (the planner drops it there).
    """
    nu = np.asarray(nu_rad, dtype=float)
    p = a_km * (1.0 - e * e)
    h = math.sqrt(MU_EARTH_KM3_S2 * p)
    period = keplerian_period_s(a_km, MU_EARTH_KM3_S2)
    k = tether_length_km * MU_MAGNETIC_T_KM3 / mass_kg
    ci, si = math.cos(inclination_rad), math.sin(inclination_rad)
    cos_nu, sin_nu = np.cos(nu), np.sin(nu)
    r = p / (1.0 + e * cos_nu)
    u = nu + argp_rad
    cos_u, sin_u = np.cos(u), np.sin(u)
    # rate * dt/dnu / period; the tether's S and W carry 1/r^3, dt/dnu carries r^2
    w = k / (h * h * period)  # common factor
    inv_r = 1.0 / r
    s_part = ci * inv_r  # S * r^2 / (h k) * h ... transverse part times r^2/h, without w
    da = 2.0 * a_km * a_km * p * inv_r * s_part
    de = ((p + r) * cos_nu + r * e) * s_part
    dargp = (((p + r) * sin_nu * s_part / e) if e > 0.0 else np.zeros_like(nu)) \
        + sin_u * cos_u * ci
    di = -si * cos_u * cos_u * np.ones_like(nu)
    draan = -sin_u * cos_u
    return w * np.vstack([da, de, dargp, di, draan])


@dataclass(frozen=True)
class Pieces:
    """The orbit split where the clipped current is not smooth: nodes, weights and current."""

    nu: np.ndarray
    """Quadrature anomalies [rad]."""
    weight: np.ndarray
    """Quadrature weights [rad]."""
    current_a: np.ndarray
    """Clipped current at the nodes [A]."""
    linear: np.ndarray
    """True where the current is K law (not clipped) [-]."""
    roots: np.ndarray
    """Sign changes of the law (K = inf only) [rad]."""


def _crossings(x_a: np.ndarray, argp_rad: float, level: float) -> np.ndarray:
    """Anomalies in [0, 2 pi) where law = level: bracketed on a grid, then refined by Newton's
    method kept inside the shrinking bracket (bisection where a Newton step would leave it)."""
    grid = np.linspace(0.0, TWO_PI, ROOT_GRID + 1)
    f = law_values(x_a, grid, argp_rad) - level
    left = np.nonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0.0)[0]
    exact = grid[:-1][f[:-1] == 0.0]
    lo, hi = grid[left], grid[left + 1]
    if lo.size:
        rising = f[left] < 0.0
        x = 0.5 * (lo + hi)
        for _ in range(12):
            fx = law_values(x_a, x, argp_rad) - level
            below = (fx < 0.0) == rising
            lo = np.where(below, x, lo)
            hi = np.where(below, hi, x)
            slope = _law_slope(x_a, x, argp_rad)
            with np.errstate(divide="ignore", invalid="ignore"):
                newton = x - fx / slope
            inside = np.isfinite(newton) & (newton >= lo) & (newton <= hi)
            x_next = np.where(inside, newton, 0.5 * (lo + hi))
            done = np.all(np.abs(x_next - x) <= 1e-14)
            x = x_next
            if done:
                break
        lo = x
    return np.sort(np.concatenate([lo, exact]))


def pieces(x_a: np.ndarray, argp_rad: float, overdrive: float, limit_a: float) -> Pieces:
    """Quadrature of one orbit for the clipped current of ``x_a``."""
    if is_sign_law(overdrive):
        roots = _crossings(x_a, argp_rad, 0.0)
        breaks = roots
    else:
        roots = np.zeros(0)
        breaks = np.sort(np.concatenate([_crossings(x_a, argp_rad, limit_a / overdrive),
                                         _crossings(x_a, argp_rad, -limit_a / overdrive)]))
    edges = np.concatenate([breaks, [breaks[0] + TWO_PI]]) if breaks.size else np.array([0.0, TWO_PI])
    lo, hi = edges[:-1], edges[1:]
    keep = hi > lo
    lo, hi = lo[keep], hi[keep]
    half = 0.5 * (hi - lo)
    nu = (0.5 * (hi + lo))[:, None] + half[:, None] * _GL_X[None, :]
    weight = half[:, None] * _GL_W[None, :]
    nu, weight = nu.ravel(), weight.ravel()
    law = law_values(x_a, nu, argp_rad)
    if is_sign_law(overdrive):
        current = limit_a * np.sign(law)
        linear = np.zeros(nu.size, dtype=bool)
    else:
        scaled = overdrive * law
        current = np.clip(scaled, -limit_a, limit_a)
        linear = np.abs(scaled) < limit_a
    return Pieces(nu=nu, weight=weight, current_a=current, linear=linear, roots=roots)


def averaged_rates(x_a: np.ndarray, elements: np.ndarray, overdrive: float, limit_a: float,
                   mass_kg: float, tether_length_km: float) -> tuple[np.ndarray, np.ndarray]:
    """Orbit-averaged rates of the clipped law at fixed ``elements`` ``[a, e, i, Omega, omega]``,
    and their Jacobian with respect to X (5 x 5, paper-ordered rows)."""
    a_km, e, inc, _, argp = (float(v) for v in elements[:5])
    x_a = np.asarray(x_a, dtype=float)
    q = pieces(x_a, argp, overdrive, limit_a)
    dens = rate_density(a_km, e, inc, argp, mass_kg, tether_length_km, q.nu) * q.weight
    rates = dens @ q.current_a
    if is_sign_law(overdrive):
        jac = np.zeros((5, 5))
        if q.roots.size:
            slope = np.abs(_law_slope(x_a, q.roots, argp))
            d_root = rate_density(a_km, e, inc, argp, mass_kg, tether_length_km, q.roots)
            jac = (2.0 * limit_a * d_root / slope) @ basis(q.roots, argp).T
    else:
        jac = overdrive * (dens * q.linear) @ basis(q.nu, argp).T
    return rates, jac


SHORT_PERIOD_GRID: int = 1024
def short_period(x_a: np.ndarray, elements: np.ndarray, overdrive: float, limit_a: float,
                 mass_kg: float, tether_length_km: float,
                 grid: int = SHORT_PERIOD_GRID) -> np.ndarray:
    """First-order short-period part of the osculating elements at the elements' anomaly
    (paper order), for the clipped law flown at these fixed elements ``[a, e, i, Omega, omega, nu]``.

    Over one orbit the osculating elements are a mean part growing at the averaged rate plus this
    periodic part, of zero time-average; ``osculating - short_period`` is the mean-like state the
    averaged rates advance. Computed by the periodic trapezoid rule on ``grid`` anomalies.
    """
    a_km, e, inc, _, argp, nu0 = (float(v) for v in elements[:6])
    nu = TWO_PI * np.arange(grid + 1) / grid
    dnu = TWO_PI / grid
    dens = rate_density(a_km, e, inc, argp, mass_kg, tether_length_km, nu)
    current = clipped_current_a(np.asarray(x_a, dtype=float), nu, argp, overdrive, limit_a)
    p = a_km * (1.0 - e * e)
    period = keplerian_period_s(a_km, MU_EARTH_KM3_S2)
    weight = (p / (1.0 + e * np.cos(nu))) ** 2 / (math.sqrt(MU_EARTH_KM3_S2 * p) * period)
    integrand = dens * current
    rates = integrand[:, :-1].sum(axis=1) * dnu
    g = period * (integrand - rates[:, None] * weight)
    h_cum = np.concatenate([np.zeros((5, 1)), np.cumsum(0.5 * (g[:, 1:] + g[:, :-1]) * dnu, axis=1)],
                           axis=1)
    mean = (h_cum[:, :-1] * weight[:-1]).sum(axis=1) * dnu
    at = np.array([np.interp(nu0 % TWO_PI, nu, h_cum[j]) for j in range(5)])
    return at - mean


def latitude_drift_rate(x_a: np.ndarray, elements: np.ndarray, overdrive: float, limit_a: float,
                        mass_kg: float, tether_length_km: float) -> float:
    """Orbit-averaged rate of the mean argument of latitude M + omega beyond the mean motion
    [rad/s], for the clipped law at fixed ``elements`` ``[a, e, i, Omega, omega]``.

    Gauss equations with no radial force: d(M + omega)/dt - n = (p + r) sin nu S (1 - b/a) / (h e)
    - r sin u cos i W / (h sin i), b = a sqrt(1 - e^2); both terms are regular at e = 0.
    """
    a_km, e, inc, _, argp = (float(v) for v in elements[:5])
    q = pieces(np.asarray(x_a, dtype=float), argp, overdrive, limit_a)
    p = a_km * (1.0 - e * e)
    h = math.sqrt(MU_EARTH_KM3_S2 * p)
    period = keplerian_period_s(a_km, MU_EARTH_KM3_S2)
    k = tether_length_km * MU_MAGNETIC_T_KM3 / mass_kg
    ci = math.cos(inc)
    r = p / (1.0 + e * np.cos(q.nu))
    u = q.nu + argp
    # (1 - sqrt(1 - e^2)) / e without cancellation
    one_minus_b = e / (1.0 + math.sqrt(1.0 - e * e))
    dens = (k / (h * h * period)) * ci * ((p + r) * np.sin(q.nu) * one_minus_b / r
                                          + np.sin(u) * np.cos(u))
    return float(np.sum(dens * q.weight * q.current_a))


def arc_matrix(elements: np.ndarray, nu_start_rad: float, nu_end_rad: float, mass_kg: float,
               tether_length_km: float) -> np.ndarray:
    """First-order change per unit coefficient of the (unclipped) law over an arc of the
    Keplerian orbit of ``elements`` ``[a, e, i, Omega, omega]``, from true anomaly
    ``nu_start_rad`` to ``nu_end_rad`` (unwrapped: several revolutions allowed) [5 x 5, per A].

    Over whole revolutions this is the exact matrix times the time flown; over a partial one it
    also carries the short-period change, so that a segment that does not end at its start phase
    is still solved exactly to first order.
    """
    a_km, e, inc, _, argp = (float(v) for v in elements[:5])
    span = nu_end_rad - nu_start_rad
    pieces_count = max(1, int(math.ceil(abs(span) / (0.5 * math.pi))))
    edges = nu_start_rad + span * np.arange(pieces_count + 1) / pieces_count
    lo, hi = edges[:-1], edges[1:]
    half = 0.5 * (hi - lo)
    nu = ((0.5 * (hi + lo))[:, None] + half[:, None] * _GL_X[None, :]).ravel()
    weight = (half[:, None] * _GL_W[None, :]).ravel()
    period = keplerian_period_s(a_km, MU_EARTH_KM3_S2)
    dens = rate_density(a_km, e, inc, argp, mass_kg, tether_length_km, nu) * weight
    return period * dens @ basis(nu, argp).T
