"""Mean elements by orbit averaging: what the orbit's elements are once J2's short-period terms
(several km in a) are averaged out.

Method (documented in docs/realistic.md): from the state, the orbit is propagated with the plant's
own gravity model and **no tether current** (the orbit the vehicle keeps if the current stops) over
one draconic period (the time the argument of latitude takes to advance 2 pi: the first-order J2
value, refined by the measured advance of u over it), sampled at ``samples`` equally spaced
times. The osculating elements are averaged in the non-singular set (a, e cos omega, e sin omega,
i, Omega, u) with Omega and u unwrapped, which stays well defined for near-circular orbits. The
averages belong to the middle of the window; the angles are moved back to the start with the
first-order secular J2 rates (a, e and i have none). Without J2 the same average removes nothing
secular and gives the two-body elements' mean (identical to the osculating ones when no force
acts). :func:`mean_elements_under_law` is the variant with a law flown (for the guidance).

Returned order: [a_km, e, i, Omega, omega, u] (rad), u the mean argument of latitude at the start.
"""

import math

import numpy as np
from numba import njit

from edt_core.physics import dop853
from edt_core.physics.elements import cartesian_to_elements, wrap_2pi, wrap_pi
from edt_core.physics.environment import ENV_GRAVITY, ENV_J2, ENV_J2_RADIUS
from edt_core.physics.gravity import j2_secular_rates

DEFAULT_SAMPLES: int = 180


@njit(cache=True)
def _window_samples(y0: np.ndarray, t0: float, period: float, samples: int, params: np.ndarray,
                    env: np.ndarray, law: np.ndarray, mode: int, rtol: float,
                    atol: float) -> tuple[np.ndarray, np.ndarray, float]:
    """(a, e cos w, e sin w, i, Omega, u) at ``samples`` times over one window, one row each, with
    the state and time at the window's end."""
    mu = params[0]
    dt = period / samples
    y = y0.astype(np.float64)
    t = t0
    h = 0.0
    rotation = np.eye(3)
    rows = np.empty((samples, 6))
    for k in range(samples):
        el = cartesian_to_elements(y[:3], y[3:], mu)
        rows[k, 0] = el[0]
        rows[k, 1] = el[1] * math.cos(el[4])
        rows[k, 2] = el[1] * math.sin(el[4])
        rows[k, 3] = el[2]
        rows[k, 4] = el[3]
        rows[k, 5] = el[4] + el[5]
        y, h, _, _, _ = dop853.integrate(y, t, t + dt, h, rtol, atol, params, law, mode, 0.0,
                                         rotation, 1.0, env)
        t += dt
    return rows, y, t


@njit(cache=True)
def _wrapped_about(values: np.ndarray, base: float) -> np.ndarray:
    """wrap_pi(v - base) of each value [rad]."""
    out = np.empty(values.size)
    for k in range(values.size):
        out[k] = wrap_pi(values[k] - base)
    return out


def _window_average(y0: np.ndarray, t0: float, period: float, samples: int, params: np.ndarray,
                    env: np.ndarray, law: np.ndarray, mode: int, rtol: float, atol: float,
                    ref: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, float]:
    """Average of (a, e cos w, e sin w, i, Omega, u) over one window; returns (avg, y_end, t_end)."""
    rows, y, t = _window_samples(np.asarray(y0, dtype=float), float(t0), float(period), samples,
                                 params, env, law, mode, rtol, atol)
    for col in (4, 5):
        base = rows[0, col] if ref is None else ref[col]
        rows[:, col] = base + np.unwrap(_wrapped_about(rows[:, col], float(base)))
    return rows.mean(axis=0), y, t


def _draconic_period_s(state: np.ndarray, t_s: float, first_guess_s: float, params: np.ndarray,
                       env: np.ndarray, law: np.ndarray, mode: int, rtol: float, atol: float) -> float:
    """The time u takes to advance 2 pi from this state (the first-order J2 guess refined once by
    the measured advance of the osculating u over it; u's own short-period part is ~1e-3 rad)."""
    mu = params[0]
    el = cartesian_to_elements(state[:3], state[3:], mu)
    y, _, _, _, _ = dop853.integrate(np.array(state, dtype=float), t_s, t_s + first_guess_s, 0.0, rtol,
                                     atol, params, law, mode, 0.0, np.eye(3), 1.0, env)
    el1 = cartesian_to_elements(y[:3], y[3:], mu)
    advance = 2.0 * math.pi + wrap_pi((el1[4] + el1[5]) - (el[4] + el[5]))
    return first_guess_s * 2.0 * math.pi / advance


def mean_elements_under_law(state: np.ndarray, t_s: float, params: np.ndarray, env: np.ndarray,
                            law: np.ndarray, rtol: float = 1e-11, atol: float = 1e-11,
                            samples: int = DEFAULT_SAMPLES) -> np.ndarray:
    """Mean elements at ``t_s`` of the orbit *while a law is flown* (``dop853.MODE_MEAN_PERIGEE``
    vector ``law``): the averages over two consecutive draconic periods, extrapolated linearly back
    to the start (which removes the law's secular change and the J2 drift without a model of
    either). Unlike :func:`mean_elements` (current off), this excludes the law's own short-period
    response from the mean: it is continuous across a change of law, which the guidance needs."""
    mu = params[0]
    el0 = cartesian_to_elements(state[:3], state[3:], mu)
    if env.size > 1 and env[ENV_GRAVITY] == 1.0:
        _, argp_rate, m_rate = j2_secular_rates(el0[0], el0[1], el0[2], mu, env[ENV_J2],
                                                env[ENV_J2_RADIUS])
    else:
        argp_rate, m_rate = 0.0, math.sqrt(mu / el0[0] ** 3)
    mode = dop853.MODE_MEAN_PERIGEE
    period = _draconic_period_s(state, t_s, 2.0 * math.pi / (m_rate + argp_rate), params, env, law,
                                mode, rtol, atol)
    avg1, y1, t1 = _window_average(state, t_s, period, samples, params, env, law, mode, rtol, atol, None)
    avg2, _, _ = _window_average(y1, t1, period, samples, params, env, law, mode, rtol, atol, avg1)
    # each average belongs to its window's middle ((samples - 1) / 2 sample steps in)
    half = 0.5 * (samples - 1) / samples
    m = avg1 - (avg2 - avg1) * half
    e = math.hypot(m[1], m[2])
    return np.array([m[0], e, m[3], wrap_2pi(m[4]), wrap_2pi(math.atan2(m[2], m[1])), wrap_2pi(m[5])])


def mean_elements(state: np.ndarray, t_s: float, params: np.ndarray, env: np.ndarray,
                  rtol: float = 1e-11, atol: float = 1e-11,
                  samples: int = DEFAULT_SAMPLES) -> np.ndarray:
    """Orbit-averaged elements at time ``t_s`` of the inertial state (see the module docstring)."""
    mu = params[0]
    el0 = cartesian_to_elements(state[:3], state[3:], mu)
    j2_on = env.size > 1 and env[ENV_GRAVITY] == 1.0
    n = math.sqrt(mu / el0[0] ** 3)
    if j2_on:
        raan_rate, argp_rate, m_rate = j2_secular_rates(el0[0], el0[1], el0[2], mu, env[ENV_J2],
                                                        env[ENV_J2_RADIUS])
    else:
        raan_rate, argp_rate, m_rate = 0.0, 0.0, n
    period = _draconic_period_s(state, t_s, 2.0 * math.pi / (m_rate + argp_rate), params, env,
                                np.zeros(5), dop853.MODE_SAMPLED, rtol, atol)
    dt = period / samples
    avg, _, _ = _window_average(state, t_s, period, samples, params, env, np.zeros(5),
                                dop853.MODE_SAMPLED, rtol, atol, None)
    half = 0.5 * (samples - 1) * dt
    ex, ey = avg[1], avg[2]
    e = math.hypot(ex, ey)
    argp_mid = math.atan2(ey, ex)
    return np.array([avg[0], e, avg[3], wrap_2pi(avg[4] - raan_rate * half),
                     wrap_2pi(argp_mid - argp_rate * half),
                     wrap_2pi(avg[5] - (m_rate + argp_rate) * half)])
