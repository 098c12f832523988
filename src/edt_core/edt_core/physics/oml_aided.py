"""OML collection of a bare tether whose supply aids the motional EMF (drag mode, docs/plasma.md).

The supply sits in series between the tether's cathodic end and its emitter. Its voltage V_s, in
the direction of the current, raises the tether's end bias from the emitter's -dV_emitter to
V_s - dV_emitter: in the dimensionless variables of ``oml_collection`` (i = I / (sigma E_m A),
phi = dV / (E_m L*), xi = x / L*, l = L / L*) the profile obeys the same equations

    di/dxi = (3/4) sqrt(phi) (phi > 0),   dphi/dxi = i - 1,   i(0) = 0,

with the end condition phi(l) = psi = v_s - eta, v_s = V_s / (E_m L*), eta = dV_emitter / (E_m L*).

- psi <= 0: a cathodic segment remains; the end current and the average are the passive tether's
  with the emitter's need reduced to eta - v_s (``oml_collection._passive``; v_s = 0 is the
  passive tether itself).
- psi > 0: the whole tether is anodic. The first integral phi^(3/2) = (1 - i)^2 + C holds along
  it (C = phi_A^(3/2) - 1), so with u = 1 - i the length to the end current i_l is

      l = (4/3) (K(1; C) - K(1 - i_l; C)),   K(u; C) = int_0^u (w^2 + C)^(-1/3) dw,
      C = psi^(3/2) - (1 - i_l)^2,

  and integrating dphi/dxi = i - 1 gives the average current in closed form,
  i_av = 1 + (psi - phi_A) / l. K scales to two functions of one variable: K = C^(1/6) k+(u / sqrt C)
  for C > 0, K = (-C)^(1/6) k-(u / sqrt(-C)) (from w = sqrt(-C)) for C < 0 and 3 u^(1/3) for C = 0,
  with k+(x) = int_0^x (1 + z^2)^(-1/3) dz and k-(x) = int_1^x (z^2 - 1)^(-1/3) dz, tabulated in
  t = x^(1/3) and t = (x - 1)^(1/3) (smooth in t) for cubic Hermite interpolation with their
  exact derivatives, and their asymptotes 3 x^(1/3) + c0 +- x^(-5/3) / 5 - (2/33) x^(-11/3) beyond.
  The end current i_l lies in (0, 1 + psi^(3/4)]; at its top (C = 0) phi touches 0 where i = 1,
  after the length 4 (1 + psi^(1/4)). A longer tether holds i = 1, phi = 0 between the two
  (a plateau at the short circuit): i_av = 1 + (psi - 1) / l, i_l = 1 + psi^(3/4).

The supply spends P = I_end V_s = (sigma E_m A)(E_m L*) i_l v_s. Units: SI.
"""

import math

import numpy as np
from numba import njit

from edt_core.physics.oml_collection import _TJ, _TL, _passive, characteristic_length_m

K_TABLE_T_MAX: float = 6.0
"""Largest tabulated t of k+ (x = t^3) and k- (x = 1 + t^3) [-]; the asymptote beyond."""
K_TABLE_NODES: int = 1201
_GL8_X, _GL8_W = np.polynomial.legendre.leggauss(8)


def _k_plus_dt(t: np.ndarray) -> np.ndarray:
    """d k+(t^3) / dt = 3 t^2 (1 + t^6)^(-1/3)."""
    return 3.0 * t * t / np.cbrt(1.0 + t ** 6)


def _k_minus_dt(t: np.ndarray) -> np.ndarray:
    """d k-(1 + t^3) / dt = 3 t (2 + t^3)^(-1/3)."""
    return 3.0 * t / np.cbrt(2.0 + t ** 3)


def _k_table(derivative) -> tuple[np.ndarray, np.ndarray]:
    t = np.linspace(0.0, K_TABLE_T_MAX, K_TABLE_NODES)
    a, b = t[:-1, None], t[1:, None]
    nodes = 0.5 * (b - a) * _GL8_X + 0.5 * (a + b)
    pieces = np.sum(0.5 * (b - a) * _GL8_W * derivative(nodes), axis=1)
    return np.concatenate([[0.0], np.cumsum(pieces)]), derivative(t)


_KP_F, _KP_D = _k_table(_k_plus_dt)
_KM_F, _KM_D = _k_table(_k_minus_dt)
_X_MAX = K_TABLE_T_MAX ** 3


def _tail(x: float, sign: float) -> float:
    return 3.0 * x ** (1.0 / 3.0) + sign * 0.2 * x ** (-5.0 / 3.0) - (2.0 / 33.0) * x ** (-11.0 / 3.0)


_KP_C0 = float(_KP_F[-1] - _tail(_X_MAX, 1.0))
"""k+(x) - its asymptote's power terms at large x (-3 sqrt(pi) Gamma(5/6) / Gamma(1/3))."""
_KM_C0 = float(_KM_F[-1] - _tail(1.0 + _X_MAX, -1.0))
"""k-(x) - its asymptote's power terms at large x (-3 Gamma(5/6) Gamma(2/3) / sqrt(pi))."""


@njit(cache=True)
def _hermite(t: float, f: np.ndarray, d: np.ndarray) -> float:
    h = K_TABLE_T_MAX / (K_TABLE_NODES - 1)
    s = t / h
    k = min(int(s), K_TABLE_NODES - 2)
    r = s - k
    r2 = r * r
    r3 = r2 * r
    return ((2.0 * r3 - 3.0 * r2 + 1.0) * f[k] + (r3 - 2.0 * r2 + r) * h * d[k]
            + (-2.0 * r3 + 3.0 * r2) * f[k + 1] + (r3 - r2) * h * d[k + 1])


@njit(cache=True)
def _k_plus(x: float) -> float:
    """k+(x) = int_0^x (1 + z^2)^(-1/3) dz for x >= 0."""
    if x >= _X_MAX:
        return (3.0 * x ** (1.0 / 3.0) + _KP_C0 + 0.2 * x ** (-5.0 / 3.0)
                - (2.0 / 33.0) * x ** (-11.0 / 3.0))
    return _hermite(x ** (1.0 / 3.0), _KP_F, _KP_D)


@njit(cache=True)
def _k_minus(x: float) -> float:
    """k-(x) = int_1^x (z^2 - 1)^(-1/3) dz for x >= 1."""
    if x - 1.0 >= _X_MAX:
        return (3.0 * x ** (1.0 / 3.0) + _KM_C0 - 0.2 * x ** (-5.0 / 3.0)
                - (2.0 / 33.0) * x ** (-11.0 / 3.0))
    return _hermite(max(x - 1.0, 0.0) ** (1.0 / 3.0), _KM_F, _KM_D)


@njit(cache=True)
def _k_of(u: float, c: float) -> float:
    """K(u; C) up to a constant of C: int (w^2 + C)^(-1/3) dw, for u^2 + C >= 0 (u >= sqrt(-C)
    when C < 0)."""
    if c > 0.0:
        r = math.sqrt(c)
        return c ** (1.0 / 6.0) * math.copysign(_k_plus(abs(u) / r), u)
    if c < 0.0:
        r = math.sqrt(-c)
        return (-c) ** (1.0 / 6.0) * _k_minus(max(u / r, 1.0))
    return 3.0 * math.copysign(abs(u) ** (1.0 / 3.0), u)


@njit(cache=True)
def _anodic_length(i_l: float, q: float) -> float:
    """The length l of the wholly anodic tether whose end, at the end bias psi = q^(2/3), carries
    i_l (0 < i_l <= 1 + q^(1/2))."""
    u = 1.0 - i_l
    c = q - u * u
    if u < 0.0 and c < 0.0:  # rounding at the top, where C = 0
        c = 0.0
    return (4.0 / 3.0) * (_k_of(1.0, c) - _k_of(u, c))


@njit(cache=True)
def _anodic(length: float, psi: float) -> tuple:
    """(i_av, i_end) of the wholly anodic tether of length l with the end bias psi > 0."""
    q = psi ** 1.5
    top = 1.0 + psi ** 0.75
    if length >= 4.0 * (1.0 + psi ** 0.25):  # the plateau at the short circuit
        return 1.0 + (psi - 1.0) / length, top
    # l(i_l) rises from 0 to 4 (1 + psi^(1/4)): regula falsi (Illinois) kept inside bisection
    lo, hi = 0.0, top
    g_lo, g_hi = -length, 4.0 * (1.0 + psi ** 0.25) - length
    i_l = 0.5 * top
    side = 0
    for _ in range(200):
        i_l = (lo * g_hi - hi * g_lo) / (g_hi - g_lo)
        if not lo < i_l < hi:
            i_l = 0.5 * (lo + hi)
        g = _anodic_length(i_l, q) - length
        if g > 0.0:
            hi, g_hi = i_l, g
            if side == 1:
                g_lo *= 0.5
            side = 1
        else:
            lo, g_lo = i_l, g
            if side == -1:
                g_hi *= 0.5
            side = -1
        if hi - lo < 1e-14 * top or g == 0.0:
            break
    u = 1.0 - i_l
    phi_a = (1.0 + q - u * u) ** (2.0 / 3.0)
    return 1.0 + (psi - phi_a) / length, i_l


@njit(cache=True)
def _aided(length: float, eta: float, v_s: float, tl: np.ndarray, tj: np.ndarray) -> tuple:
    psi = v_s - eta
    if psi <= 0.0:
        return _passive(length, -psi, tl, tj)
    if length <= 0.0:
        return 0.0, 0.0
    return _anodic(length, psi)


@njit(cache=True)
def aided_dimensionless(length: float, eta: float, v_s: float) -> tuple:
    """(i_av, i_end) of the tether of dimensionless length l whose emitter needs eta and whose
    supply adds v_s = V_s / (E_m L*) to the EMF (v_s = 0: ``oml_collection.passive_dimensionless``;
    v_s < 0: the supply loads the tether)."""
    return _aided(length, eta, v_s, _TL, _TJ)


POWER, AVERAGE = 0, 1
"""What :func:`_supply_voltage` solves for: the supply's power i_end v_s, or the average i_av."""


@njit(cache=True)
def _rise(length: float, eta: float, v_s: float, kind: int, tl: np.ndarray, tj: np.ndarray) -> tuple:
    """(the quantity ``kind`` at v_s, i_av, i_end); both kinds rise with v_s."""
    i_av, i_end = _aided(length, eta, v_s, tl, tj)
    return (i_end * v_s if kind == POWER else i_av), i_av, i_end


@njit(cache=True)
def _supply_voltage(length: float, eta: float, target: float, kind: int, tl: np.ndarray,
                    tj: np.ndarray) -> tuple:
    """(v_lo, v_hi, i_av, i_end at v_lo): the bracket v_lo <= v_s <= v_hi, from v_s = 0 up, of the
    supply voltage at which the quantity ``kind`` reaches ``target`` (above its value at 0);
    regula falsi (Illinois) kept inside the bracket, which doubling first finds."""
    lo = 0.0
    g_lo, i_av, i_end = _rise(length, eta, 0.0, kind, tl, tj)
    lo_av, lo_end = i_av, i_end
    g_lo -= target
    hi = target / i_end if kind == POWER and i_end > 0.0 else eta + 1.0
    for _ in range(200):
        g_hi, i_av, i_end = _rise(length, eta, hi, kind, tl, tj)
        g_hi -= target
        if g_hi >= 0.0:
            break
        lo, g_lo, lo_av, lo_end = hi, g_hi, i_av, i_end
        hi *= 2.0
    side = 0
    for _ in range(200):
        if hi - lo <= 1e-13 * hi:
            break
        v = (lo * g_hi - hi * g_lo) / (g_hi - g_lo)
        if not lo < v < hi:
            v = 0.5 * (lo + hi)
        g, i_av, i_end = _rise(length, eta, v, kind, tl, tj)
        g -= target
        if g >= 0.0:
            hi, g_hi = v, g
            if side == 1:
                g_lo *= 0.5
            side = 1
        else:
            lo, g_lo, lo_av, lo_end = v, g, i_av, i_end
            if side == -1:
                g_hi *= 0.5
            side = -1
        if g == 0.0:
            lo, lo_av, lo_end = v, i_av, i_end
            break
    return lo, hi, lo_av, lo_end


@njit(cache=True)
def _power_limited(length: float, eta: float, p: float, tl: np.ndarray, tj: np.ndarray) -> tuple:
    """(i_av, i_end, v_s) at the largest v_s >= 0 with i_end v_s <= p (the bracket's lower end:
    the power there never above p)."""
    if not p > 0.0 or length <= 0.0:
        i_av, i_end = _aided(length, eta, 0.0, tl, tj)
        return i_av, i_end, 0.0
    lo, _, i_av, i_end = _supply_voltage(length, eta, p, POWER, tl, tj)
    return i_av, i_end, lo


@njit(cache=True)
def power_limited_dimensionless(length: float, eta: float, p: float) -> tuple:
    """(i_av, i_end, v_s): the most the aided tether carries when its supply spends at most
    p = P_max / ((sigma E_m A)(E_m L*)) (p = 0: the passive tether)."""
    return _power_limited(length, eta, p, _TL, _TJ)


@njit(cache=True)
def _loaded_voltage(length: float, eta: float, i_av: float, tl: np.ndarray, tj: np.ndarray) -> tuple:
    """(v_s, i_end) with the average current i_av at most the passive tether's: the supply loads
    the tether, v_s in [eta - l, 0] (at eta - l the emitter and the supply take the whole EMF and
    nothing flows); bisection on the rising i_av(v_s), the bracket's upper end."""
    lo, hi = eta - length, 0.0
    for _ in range(200):
        if hi - lo <= 1e-13 * (length - eta):
            break
        v = 0.5 * (lo + hi)
        if _aided(length, eta, v, tl, tj)[0] >= i_av:
            hi = v
        else:
            lo = v
    return hi, _aided(length, eta, hi, tl, tj)[1]


@njit(cache=True)
def _voltage_for(length: float, eta: float, i_av: float, tl: np.ndarray, tj: np.ndarray) -> tuple:
    """(v_s, i_end) with the average current i_av: the bracket's upper end (the average there at
    least i_av); v_s <= 0 (:func:`_loaded_voltage`) for a current within the passive tether's."""
    if i_av <= _aided(length, eta, 0.0, tl, tj)[0]:
        return _loaded_voltage(length, eta, i_av, tl, tj)
    _, hi, _, _ = _supply_voltage(length, eta, i_av, AVERAGE, tl, tj)
    _, i_end = _aided(length, eta, hi, tl, tj)
    return hi, i_end


@njit(cache=True)
def aided_average_current(length_m: float, conductivity_s_m: float, area_m2: float, h_m: float,
                          field_v_m: float, density_m3: float, emitter_drop_v: float,
                          power_limit_w: float) -> float:
    """The largest average current [A] the bare tether carries along the EMF when its supply may
    aid the EMF with at most ``power_limit_w`` (0: the passive tether; inf: no bound but the
    current limit's, returned as inf). ``field_v_m`` is |E_m| [V/m]."""
    if field_v_m <= 0.0 or density_m3 <= 0.0:
        return 0.0
    if not power_limit_w < math.inf:
        return math.inf
    lstar = characteristic_length_m(conductivity_s_m, h_m, field_v_m, density_m3)
    short = conductivity_s_m * field_v_m * area_m2
    i_av, _, _ = _power_limited(length_m / lstar, emitter_drop_v / (field_v_m * lstar),
                                power_limit_w / (short * field_v_m * lstar), _TL, _TJ)
    return short * i_av


@njit(cache=True)
def aided_supply_power_w(current_a: float, length_m: float, conductivity_s_m: float, area_m2: float,
                         h_m: float, field_v_m: float, density_m3: float,
                         emitter_drop_v: float) -> float:
    """P = I_end V_s [W] the supply spends to make the tether carry the average current
    |``current_a``| along the EMF: > 0 above the passive tether's current (the supply aids the
    EMF), <= 0 within it (the supply loads the tether and harvests; 0 at the passive current)."""
    lstar = characteristic_length_m(conductivity_s_m, h_m, field_v_m, density_m3)
    short = conductivity_s_m * field_v_m * area_m2
    v_s, i_end = _voltage_for(length_m / lstar, emitter_drop_v / (field_v_m * lstar),
                              abs(current_a) / short, _TL, _TJ)
    return short * i_end * field_v_m * lstar * v_s
