"""The libration-safe shaping of the commanded current (docs/libration.md, "Shaping").

The guidance's law gives the nominal current; this shaping withholds part of it, never reverses
it, when the measured libration nears the envelope and the current pumps it. Per axis, the
normalised squared amplitude of the linearised motion (Eqs. L5-L6: pitch at sqrt(3) n, roll at 2 n)

    e_p = (a^2 + a'^2 / (3 n^2)) / a_lim^2,   e_r = (b^2 + b'^2 / (4 n^2)) / b_lim^2       (S1)

is 1 at the envelope. The current's share of de/dt is I times

    g_p = 2 a' a''_I / (3 n^2 a_lim^2),   g_r = 2 b' b''_I / (4 n^2 b_lim^2)             (S2)

with a''_I, b''_I the electrodynamic accelerations per ampere, whose sign is that of
(1/2 - c) [(u x B) . du/dq] (c the centre of mass's place along the tether; its magnitude does not
enter). Where I g > 0 (the current pumps that axis) and e exceeds ``onset`` the current is scaled
by (stop - e) / (stop - onset), clipped to [0, 1] (``stop`` below 1 leaves a margin for the
measurement's noise and the control period's delay); the smallest factor over the axes is applied (an
on/off switching with a linear ramp, after Zhong and Zhu's amplitude-limited on/off control).
Where the current damps the axis it flows in full. Units: rad, rad/s, s, A, km, T.
"""

import math

import numpy as np
from numba import njit

from edt_core.physics.constants import MU_EARTH_KM3_S2
from edt_core.physics.environment import field_t
from edt_core.physics.libration import orbit_frame

ONSET: float = 0.36
"""e at which the shaping starts: a libration at 60 % of the envelope's amplitude [-]."""
STOP: float = 0.81
"""e at which a pumping current is withheld whole: 90 % of the envelope's amplitude [-]."""


@njit(cache=True)
def shaping_factor(current_a: float, state: np.ndarray, attitude: np.ndarray, t_s: float,
                   params: np.ndarray, env: np.ndarray, pitch_limit_rad: float, roll_limit_rad: float,
                   moment_sign: float, onset: float, stop: float) -> float:
    """The factor in [0, 1] the command is multiplied by (module docstring, S1-S2)."""
    erx, ery, erz, etx, ety, etz, ehx, ehy, ehz, rn, _, _ = orbit_frame(state)
    n2 = MU_EARTH_KM3_S2 / (rn * rn * rn)
    alpha, beta, alpha_dot, beta_dot = attitude[0], attitude[1], attitude[2], attitude[3]
    e_p = (alpha * alpha + alpha_dot * alpha_dot / (3.0 * n2)) / (pitch_limit_rad * pitch_limit_rad)
    e_r = (beta * beta + beta_dot * beta_dot / (4.0 * n2)) / (roll_limit_rad * roll_limit_rad)
    if (e_p <= onset and e_r <= onset) or current_a == 0.0:
        return 1.0
    bx, by, bz = field_t(state[0], state[1], state[2], t_s, params, env)
    b1 = bx * erx + by * ery + bz * erz
    b2 = bx * etx + by * ety + bz * etz
    b3 = bx * ehx + by * ehy + bz * ehz
    ca, sa = math.cos(alpha), math.sin(alpha)
    cb, sb = math.cos(beta), math.sin(beta)
    u1, u2, u3 = cb * ca, cb * sa, sb
    c1, c2, c3 = u2 * b3 - u3 * b2, u3 * b1 - u1 * b3, u1 * b2 - u2 * b1
    torque_p = moment_sign * (-cb * sa * c1 + cb * ca * c2)
    torque_r = moment_sign * (-sb * ca * c1 - sb * sa * c2 + cb * c3)
    factor = 1.0
    if e_p > onset and current_a * torque_p * alpha_dot > 0.0:
        factor = min(factor, (stop - e_p) / (stop - onset))
    if e_r > onset and current_a * torque_r * beta_dot > 0.0:
        factor = min(factor, (stop - e_r) / (stop - onset))
    return min(1.0, max(0.0, factor))


N_NOMINAL, N_WITHHELD = 0, 1
"""Indices of the shaper's sums (:func:`shape_current_a`'s ``sums``) [A s]."""


@njit(cache=True)
def shape_current_a(current_a: float, state: np.ndarray, attitude: np.ndarray, t_s: float,
                    period_s: float, params: np.ndarray, env: np.ndarray, pitch_limit_rad: float,
                    roll_limit_rad: float, moment_sign: float, onset: float, stop: float,
                    sums: np.ndarray) -> float:
    """The shaped command of one control period [A]: ``current_a`` times :func:`shaping_factor`;
    ``sums`` gets |the nominal| dt and |the nominal| - |the shaped| dt [A s]."""
    factor = shaping_factor(current_a, state, attitude, t_s, params, env, pitch_limit_rad, roll_limit_rad,
                            moment_sign, onset, stop)
    shaped = current_a * factor
    sums[N_NOMINAL] += abs(current_a) * period_s
    sums[N_WITHHELD] += (abs(current_a) - abs(shaped)) * period_s
    return shaped


class LibrationShaper:
    """Shapes each command to the measured libration on the onboard field model."""

    def __init__(self, params: np.ndarray, env: np.ndarray, pitch_limit_rad: float,
                 roll_limit_rad: float, moment_sign: float = 1.0, onset: float = ONSET,
                 stop: float = STOP) -> None:
        self.params = params
        self.env = env
        self.pitch_limit_rad = pitch_limit_rad
        self.roll_limit_rad = roll_limit_rad
        self.moment_sign = moment_sign
        """Sign of 1/2 - c: +1 for a tether hanging from its heaviest end below the centre."""
        self.onset = onset
        self.stop = stop
        self.sums = np.zeros(2)
        """The integrals of |the nominal command| dt and of |the nominal| - |the shaped| dt [A s]
        (``N_NOMINAL``, ``N_WITHHELD``)."""

    @property
    def nominal_a_s(self) -> float:
        return float(self.sums[N_NOMINAL])

    @property
    def withheld_a_s(self) -> float:
        return float(self.sums[N_WITHHELD])

    def shape(self, current_a: float, state: np.ndarray, attitude: np.ndarray, t_s: float,
              period_s: float) -> float:
        """The shaped command of one control period [A] (the nominal ``current_a`` times the factor)."""
        return shape_current_a(float(current_a), state, attitude, float(t_s), float(period_s), self.params,
                               self.env, self.pitch_limit_rad, self.roll_limit_rad, self.moment_sign,
                               self.onset, self.stop, self.sums)

    @property
    def withheld_share(self) -> float:
        """The share of the nominal current withheld so far [-]."""
        return self.withheld_a_s / self.nominal_a_s if self.nominal_a_s > 0.0 else 0.0
