"""Compiled adaptive Dormand-Prince 8(5,3) integrator of the plant's equations of motion (Eq. 17).

The step-size control is scipy's ``DOP853`` (same coefficients, error norm, safety factors and first
step), written as one numba loop so that a whole transfer runs without a Python call per
right-hand-side evaluation. Two current modes share the loop:

- ``MODE_SAMPLED``: a constant commanded current over the interval (the value is supplied from
  outside; the supply's power limit still applies at every stage);
- ``MODE_CONTINUOUS``: the current law of Eq. 11 evaluated from the osculating state at every
  right-hand-side evaluation (the paper's simulation), times the overdrive gain K and clipped to
  the current limit (K = 1: the paper's law, bit for bit; K = inf: the sign law times the limit).

The ohmic energy integral of I^2 dt is accumulated alongside with the step's own quadrature (the
weights B at the stage times), without entering the error control.

Parameter vector ``params``: [mu, mu_m, tether_length_km, mass_kg, current_limit_a, e_m (3)].
Environment vector ``env`` (``edt_core.physics.environment``): ``env[0] == 0`` is the paper's ideal
model (this module's own force code, unchanged); otherwise J2, the tilted or IGRF field (which need
the time of each stage, measured from the environment's epoch) and the supply's power limit, in
every current mode, are evaluated by ``environment.environment_rhs``.
``rotation``: inertial -> geomagnetic axes; the law's angles are geomagnetic.
A state longer than the orbit's six elements is the librating tether's (``libration``: the orbit and
the dumbbell's attitude, with the full environment vector); its right-hand side is
``libration.libration_rhs``.
"""

import importlib.util
import math
from pathlib import Path
from types import ModuleType

import numpy as np
from numba import njit

from edt_core.physics.elements import orbit_angles
from edt_core.physics.environment import environment_rhs
from edt_core.physics.libration import libration_rhs

MODE_SAMPLED: int = 0
MODE_CONTINUOUS: int = 1
MODE_MEAN_PERIGEE: int = 2
"""Continuous law with nu measured from a *mean* perigee omega_m(t) = law_x[5] + law_x[6] t:
nu = u - omega_m with u the osculating argument of latitude. Used on the realistic plant, where J2's
short-period terms move the osculating perigee of a near-circular orbit around the orbit."""


def _scipy_dop853_coefficients() -> ModuleType:
    """scipy's DOP853 tableau (``scipy/integrate/_ivp/dop853_coefficients.py``), loaded from its
    file: importing it as ``scipy.integrate._ivp...`` runs ``scipy.integrate``'s package import
    (scipy.optimize, linalg, special: 0.3-0.45 s), which every node process and every ``edt``
    command would pay for a table of constants that needs only numpy."""
    scipy_dir = Path(importlib.util.find_spec("scipy").submodule_search_locations[0])
    path = scipy_dir / "integrate" / "_ivp" / "dop853_coefficients.py"
    spec = importlib.util.spec_from_file_location("edt_core.physics._scipy_dop853_coefficients", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_coef = _scipy_dop853_coefficients()
_N_STAGES = dop853_coefficients_n = _coef.N_STAGES
_A = np.ascontiguousarray(_coef.A[:_N_STAGES, :_N_STAGES])
_B = np.ascontiguousarray(_coef.A[_N_STAGES, :_N_STAGES])
_C = np.ascontiguousarray(_coef.C[:_N_STAGES])
_E3 = np.ascontiguousarray(_coef.E3)
_E5 = np.ascontiguousarray(_coef.E5)
_SAFETY = 0.9
_MIN_FACTOR = 0.2
_MAX_FACTOR = 10.0
_ERROR_EXPONENT = -1.0 / 8.0


@njit(cache=True)
def law_current_a(x_a: np.ndarray, cos_nu: float, sin_nu: float, cos_u: float,
                  sin_u: float) -> float:
    """Eq. 11: X1 + X2 cos nu + X3 sin nu + X4 cos 2u + X5 sin 2u [A]."""
    cos_2u = cos_u * cos_u - sin_u * sin_u
    sin_2u = 2.0 * sin_u * cos_u
    return x_a[0] + x_a[1] * cos_nu + x_a[2] * sin_nu + x_a[3] * cos_2u + x_a[4] * sin_2u


@njit(cache=True)
def overdriven_current_a(law_a: float, gain: float, limit_a: float) -> float:
    """clip(K law, -limit, limit) [A]; for K = inf the sign law, limit * sign(law)."""
    if gain != 1.0:
        if math.isinf(gain):
            if law_a > 0.0:
                return limit_a
            if law_a < 0.0:
                return -limit_a
            return 0.0
        law_a = gain * law_a
    if law_a > limit_a:
        return limit_a
    if law_a < -limit_a:
        return -limit_a
    return law_a


@njit(cache=True)
def _rhs(y: np.ndarray, out: np.ndarray, params: np.ndarray, law_x: np.ndarray, mode: int,
         current_a: float, rotation: np.ndarray, gain: float, t_s: float, env: np.ndarray) -> float:
    """Write dy/dt at time t_s into ``out``; return the current flown [A]."""
    mu = params[0]
    rx, ry, rz = y[0], y[1], y[2]
    r2 = rx * rx + ry * ry + rz * rz
    rn = math.sqrt(r2)
    if mode != MODE_SAMPLED:
        m = rotation
        cos_nu, sin_nu, cos_u, sin_u = orbit_angles(
            m[0, 0] * rx + m[0, 1] * ry + m[0, 2] * rz,
            m[1, 0] * rx + m[1, 1] * ry + m[1, 2] * rz,
            m[2, 0] * rx + m[2, 1] * ry + m[2, 2] * rz,
            m[0, 0] * y[3] + m[0, 1] * y[4] + m[0, 2] * y[5],
            m[1, 0] * y[3] + m[1, 1] * y[4] + m[1, 2] * y[5],
            m[2, 0] * y[3] + m[2, 1] * y[4] + m[2, 2] * y[5], mu)
        if mode == MODE_MEAN_PERIGEE:
            argp_m = law_x[5] + law_x[6] * t_s
            cw, sw = math.cos(argp_m), math.sin(argp_m)
            cos_nu, sin_nu = cos_u * cw + sin_u * sw, sin_u * cw - cos_u * sw
        current = overdriven_current_a(law_current_a(law_x, cos_nu, sin_nu, cos_u, sin_u), gain,
                                       params[4])
    else:
        current = current_a
    if y.size > 6:
        return libration_rhs(y, out, t_s, params, env, current)
    if env[0] != 0.0:
        return environment_rhs(y, out, t_s, params, env, current)
    grav = -mu / (r2 * rn)
    tether = params[2] * current * params[1] / (params[3] * r2 * r2)
    ex, ey, ez = params[5], params[6], params[7]
    out[0] = y[3]
    out[1] = y[4]
    out[2] = y[5]
    out[3] = grav * rx + tether * (ry * ez - rz * ey)
    out[4] = grav * ry + tether * (rz * ex - rx * ez)
    out[5] = grav * rz + tether * (rx * ey - ry * ex)
    return current


@njit(cache=True)
def _rms(x: np.ndarray) -> float:
    return math.sqrt(np.sum(x * x) / x.size)


@njit(cache=True)
def _initial_step(y0: np.ndarray, f0: np.ndarray, t_span: float, rtol: float, atol: float,
                  params: np.ndarray, law_x: np.ndarray, mode: int, current_a: float,
                  rotation: np.ndarray, gain: float, t0_s: float, env: np.ndarray) -> float:
    """scipy's ``select_initial_step`` (Hairer, Norsett and Wanner, Sec. II.4) for order 8."""
    scale = atol + np.abs(y0) * rtol
    d0 = _rms(y0 / scale)
    d1 = _rms(f0 / scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, t_span)
    y1 = y0 + h0 * f0
    f1 = np.empty(y0.size)
    _rhs(y1, f1, params, law_x, mode, current_a, rotation, gain, t0_s + h0, env)
    d2 = _rms((f1 - f0) / scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    return min(100.0 * h0, h1, t_span)


@njit(cache=True)
def integrate(y0: np.ndarray, t0_s: float, t1_s: float, h_s: float, rtol: float, atol: float,
              params: np.ndarray, law_x: np.ndarray, mode: int, current_a: float,
              rotation: np.ndarray, gain: float, env: np.ndarray) -> tuple:
    """Integrate from t0_s to t1_s exactly.

    ``h_s`` is the first step to try (<= 0: select one); ``gain`` the overdrive K of the
    continuous law. Returns (y1, next step to try [s], right-hand-side evaluations, max |I| flown
    [A], integral of I^2 dt [A^2 s]). The returned step lets a caller that advances one control
    period at a time continue with the step-size history intact.
    """
    n = y0.size
    y = y0.copy()
    t = t0_s
    k = np.zeros((_N_STAGES + 1, n))
    f = np.empty(n)
    y_stage = np.empty(n)
    y_new = np.empty(n)
    stage_current = np.empty(_N_STAGES + 1)
    current_now = _rhs(y, f, params, law_x, mode, current_a, rotation, gain, t, env)
    max_current = abs(current_now)
    energy = 0.0
    nfev = 1
    span = t1_s - t0_s
    if span <= 0.0:
        return y, h_s, nfev, max_current, energy
    if h_s <= 0.0:
        h_abs = _initial_step(y, f, span, rtol, atol, params, law_x, mode, current_a, rotation,
                              gain, t, env)
        nfev += 1
    else:
        h_abs = h_s
    h_carry = h_abs
    while t < t1_s:
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        h_abs = max(h_abs, min_step)
        rejected = False
        while True:
            t_new = t + h_abs
            last = t_new >= t1_s
            if last:
                t_new = t1_s
            h = t_new - t
            k[0, :] = f
            stage_current[0] = current_now
            for s in range(1, _N_STAGES):
                for j in range(n):
                    acc = 0.0
                    for q in range(s):
                        acc += _A[s, q] * k[q, j]
                    y_stage[j] = y[j] + h * acc
                stage_current[s] = _rhs(y_stage, k[s], params, law_x, mode, current_a, rotation,
                                        gain, t + _C[s] * h, env)
                max_current = max(max_current, abs(stage_current[s]))
            for j in range(n):
                acc = 0.0
                for q in range(_N_STAGES):
                    acc += _B[q] * k[q, j]
                y_new[j] = y[j] + h * acc
            stage_current[_N_STAGES] = _rhs(y_new, k[_N_STAGES], params, law_x, mode, current_a,
                                            rotation, gain, t_new, env)
            max_current = max(max_current, abs(stage_current[_N_STAGES]))
            nfev += _N_STAGES
            err5 = 0.0
            err3 = 0.0
            for j in range(n):
                sc = atol + max(abs(y[j]), abs(y_new[j])) * rtol
                e5 = 0.0
                e3 = 0.0
                for q in range(_N_STAGES + 1):
                    e5 += k[q, j] * _E5[q]
                    e3 += k[q, j] * _E3[q]
                err5 += (e5 / sc) ** 2
                err3 += (e3 / sc) ** 2
            if err5 == 0.0 and err3 == 0.0:
                error_norm = 0.0
            else:
                error_norm = abs(h) * err5 / math.sqrt((err5 + 0.01 * err3) * n)
            if error_norm < 1.0:
                if error_norm == 0.0:
                    factor = _MAX_FACTOR
                else:
                    factor = min(_MAX_FACTOR, _SAFETY * error_norm**_ERROR_EXPONENT)
                if rejected:
                    factor = min(1.0, factor)
                # scipy continues with |h| * factor; a step shortened to land on t1 would shrink the
                # step carried into the next call, so the size proposed before shortening is kept.
                h_carry = max(h * factor, h_abs) if last else h * factor
                h_abs = h * factor
                break
            h_abs *= max(_MIN_FACTOR, _SAFETY * error_norm**_ERROR_EXPONENT)
            rejected = True
        acc = 0.0
        for q in range(_N_STAGES):
            acc += _B[q] * stage_current[q] * stage_current[q]
        energy += h * acc
        t = t_new
        y[:] = y_new
        f[:] = k[_N_STAGES]
        current_now = stage_current[_N_STAGES]
    return y, h_carry, nfev, max_current, energy
