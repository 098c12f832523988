"""Orbital-motion-limited (OML) electron collection by a bare tether, in closed form and tabulated.

Along the positively biased (anodic) part of a bare tether the current I(x) grows as
dI/dx = e N_e (p / pi) sqrt(2 e dV / m_e) (Sanmartin, Martinez-Sanchez and Ahedo 1993), and the
tether-to-plasma bias dV falls as d(dV)/dx = I / (sigma A) - E_m. With i = I / (sigma E_m A),
phi = dV / (E_m L*) and xi = x / L*, the anodic segment obeys

    di/dxi = (3/4) sqrt(phi),    dphi/dxi = i - 1,

for the characteristic length L* = (9 pi^2 m_e sigma^2 h^2 E_m / (128 e^3 N_e^2))^(1/3), where
h = 2 A / p (a thin tape's thickness, a round wire's radius). The problem has the first integral
phi^(3/2) = (i_B - i)(2 - i_B - i) for a segment that ends at the current i_B where phi = 0, so its
length and its integral of i are the quadratures (docs/plasma.md)

    lambda(i_B) = (4/3) int_0^i_B phi^(-1/2) di,    J(i_B) = (4/3) int_0^i_B i phi^(-1/2) di,

with lambda(1) = 4 and J(1) = 3. Beyond the anodic segment (ion collection neglected) the current
stays i_B and the bias falls by (1 - i_B) per unit xi, until the emitter at the cathodic end needs
phi = -eta, eta = dV_emitter / (E_m L*). A passive tether of length l = L / L* therefore carries
the end current i_B with l = lambda(i_B) + eta / (1 - i_B), and the average current

    i_av = (J(i_B) + i_B (l - lambda(i_B))) / l,

which tends to 0.3 l^(3/2) for l << 1 and to 1 (the short circuit) for l >> 1.

The functions of lambda and J are tabulated once on a uniform grid of v = ln(i_B / (1 - i_B)) and
interpolated in the compiled right-hand side (:func:`passive_average_current`); the end current
is found by Newton's method on v, kept inside a bisection bracket.
Units: SI (m, V/m, m^-3, S/m, A).
"""

import math

import numpy as np
from numba import njit

ELEMENTARY_CHARGE_C: float = 1.602176634e-19
ELECTRON_MASS_KG: float = 9.1093837015e-31
ALUMINIUM_CONDUCTIVITY_S_M: float = 1.0 / 2.8e-8
"""Conductivity of aluminium [S/m] (the resistivity of ``tether_circuit``)."""

TABLE_V_MIN: float = -14.0
"""Smallest tabulated v = ln(i_B / (1 - i_B)) [-]; below it the short-segment asymptote holds."""
TABLE_V_MAX: float = 20.0
"""Largest tabulated v [-]; above it i_B = 1 (lambda = 4, J = 3)."""
TABLE_NODES: int = 3401


@njit(cache=True)
def characteristic_length_m(conductivity_s_m: float, h_m: float, field_v_m: float,
                            density_m3: float) -> float:
    """L* = (9 pi^2 m_e sigma^2 h^2 E_m / (128 e^3 N_e^2))^(1/3) [m]; h = 2 A / p [m]."""
    e = ELEMENTARY_CHARGE_C
    return (9.0 * math.pi ** 2 * ELECTRON_MASS_KG * conductivity_s_m ** 2 * h_m ** 2 * field_v_m
            / (128.0 * e ** 3 * density_m3 ** 2)) ** (1.0 / 3.0)


_GL_X, _GL_W = np.polynomial.legendre.leggauss(48)


def _quadratures(i_b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(lambda, J) of the anodic segments that end at the currents ``i_b`` in (0, 1] (array).

    With i = i_B (1 - t^3) the quadratures become smooth in t:
    d lambda = 4 i_B^(2/3) t (2 - 2 i_B + i_B t^3)^(-1/3) dt, dJ = i d lambda; the integrand turns
    at t ~ (2 (1 - i_B) / i_B)^(1/3), where the interval is split (Gauss-Legendre on each piece).
    """
    i_b = np.asarray(i_b, dtype=float)[:, None]
    knee = np.minimum(np.cbrt(np.maximum(2.0 * (1.0 - i_b) / i_b, 0.0)), 1.0)
    lam = np.zeros(i_b.shape[0])
    jint = np.zeros(i_b.shape[0])
    for a, b in ((0.0, knee), (knee, 1.0)):
        half = 0.5 * (b - a)
        t = half * _GL_X + 0.5 * (b + a)
        w = half * _GL_W
        with np.errstate(invalid="ignore", divide="ignore"):
            g = 4.0 * np.cbrt(i_b) ** 2 * t / np.cbrt(2.0 - 2.0 * i_b + i_b * t ** 3)
        g = np.where(w > 0.0, g, 0.0)  # a piece of zero width (i_B = 1: no knee)
        lam += np.sum(w * g, axis=1)
        jint += np.sum(w * g * i_b * (1.0 - t ** 3), axis=1)
    return lam, jint


def anodic_length_and_integral(i_b: float) -> tuple[float, float]:
    """(lambda, J) of the anodic segment that ends at the current ``i_b`` in (0, 1]."""
    lam, jint = _quadratures(np.array([i_b]))
    return float(lam[0]), float(jint[0])


def _build_table() -> np.ndarray:
    v = np.linspace(TABLE_V_MIN, TABLE_V_MAX, TABLE_NODES)
    lam, jint = _quadratures(1.0 / (1.0 + np.exp(-v)))
    return np.vstack([v, np.log(lam), np.log(jint)])


ANODIC_TABLE: np.ndarray = _build_table()
"""Rows: v = ln(i_B / (1 - i_B)), ln lambda(i_B), ln J(i_B) on a uniform grid of v."""
_TV = ANODIC_TABLE[0].copy()
_TL = ANODIC_TABLE[1].copy()
_TJ = ANODIC_TABLE[2].copy()


@njit(cache=True)
def _anodic(v: float, tl: np.ndarray, tj: np.ndarray) -> tuple:
    """(i_B, lambda, J, d lambda / dv) at v = ln(i_B / (1 - i_B)) from the table (asymptotes
    outside it)."""
    if v >= TABLE_V_MAX:
        return 1.0, 4.0, 3.0, 0.0
    i_b = 1.0 / (1.0 + math.exp(-v))
    if v <= TABLE_V_MIN:
        lam = (2.0 * i_b) ** (2.0 / 3.0)
        return i_b, lam, 0.3 * lam ** 2.5, lam * (2.0 / 3.0) * (1.0 - i_b)
    step = (TABLE_V_MAX - TABLE_V_MIN) / (TABLE_NODES - 1)
    s = (v - TABLE_V_MIN) / step
    k = min(int(s), TABLE_NODES - 2)
    f = s - k
    slope = (tl[k + 1] - tl[k]) / step
    lam = math.exp(tl[k] + f * (tl[k + 1] - tl[k]))
    return i_b, lam, math.exp(tj[k] + f * (tj[k + 1] - tj[k])), lam * slope


@njit(cache=True)
def _passive(length: float, eta: float, tl: np.ndarray, tj: np.ndarray) -> tuple:
    if length <= eta or length <= 0.0:
        return 0.0, 0.0
    if eta <= 0.0 and length >= 4.0:
        return 1.0 - 1.0 / length, 1.0
    # G(v) = lambda(v) + eta (1 + e^v) - l rises with v: Newton kept inside a bisection bracket
    lo = -60.0
    hi = TABLE_V_MAX
    v = math.log(0.5 * length ** 1.5) if length < 1.0 else 0.0
    v = min(max(v, lo), hi)
    for _ in range(80):
        _, lam, _, dlam = _anodic(v, tl, tj)
        g = lam + eta * (1.0 + math.exp(v)) - length
        if g > 0.0:
            hi = v
        else:
            lo = v
        dg = dlam + eta * math.exp(v)
        nxt = v - g / dg if dg > 0.0 else 0.5 * (lo + hi)
        if not lo < nxt < hi:
            nxt = 0.5 * (lo + hi)
        if abs(nxt - v) < 1e-12 or hi - lo < 1e-12:
            v = nxt
            break
        v = nxt
    i_b, lam, jint, _ = _anodic(v, tl, tj)
    return (jint + i_b * (length - lam)) / length, i_b


@njit(cache=True)
def passive_dimensionless(length: float, eta: float) -> tuple:
    """(i_av, i_B): average and end current of a passive tether of dimensionless length
    l = L / L* whose emitter needs the bias eta = dV_emitter / (E_m L*) (both in units of the
    short-circuit current sigma E_m A)."""
    return _passive(length, eta, _TL, _TJ)


@njit(cache=True)
def passive_average_current(length_m: float, conductivity_s_m: float, area_m2: float, h_m: float,
                            field_v_m: float, density_m3: float, emitter_drop_v: float) -> float:
    """The largest average current [A] a passive bare tether collects (OML) and carries to its
    emitter: sigma E_m A i_av(L / L*, dV_emitter / (E_m L*)). ``field_v_m`` is |E_m| [V/m]."""
    if field_v_m <= 0.0 or density_m3 <= 0.0:
        return 0.0
    lstar = characteristic_length_m(conductivity_s_m, h_m, field_v_m, density_m3)
    i_av, _ = _passive(length_m / lstar, emitter_drop_v / (field_v_m * lstar), _TL, _TJ)
    return conductivity_s_m * field_v_m * area_m2 * i_av
