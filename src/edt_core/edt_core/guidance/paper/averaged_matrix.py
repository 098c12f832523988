"""The matrix A of Eq. 14: orbit-averaged element rates per unit coefficient of the current law.

Rows: rates of (a [km/s], e [1/s], omega [rad/s], i [rad/s], Omega [rad/s]); columns: the basis
currents (1, cos nu, sin nu, cos 2u, sin 2u) of Eq. 11, each per ampere. Three variants:

- ``corrected`` (default): the Appendix matrix with A31 = 0 (docs/paper_notes.md item 1);
- ``paper``: the Appendix as printed, A31 = 4 C e cos i;
- ``exact``: the exact orbit average at fixed elements, no expansion in e (docs/paper_notes.md).
"""

import math

import numpy as np

from edt_core.guidance.request import MatrixVariant
from edt_core.physics.constants import MU_EARTH_KM3_S2, MU_MAGNETIC_T_KM3

MATRIX_VARIANTS: tuple[str, ...] = ("corrected", "paper", "exact")


def coupling_constant(a_km: float, mass_kg: float, tether_length_km: float) -> float:
    """C = L mu_m / (4 m n a^4) of the Appendix [1/(A s)]."""
    n = math.sqrt(MU_EARTH_KM3_S2 / a_km**3)
    return tether_length_km * MU_MAGNETIC_T_KM3 / (4.0 * mass_kg * n * a_km**4)


def averaged_matrix(a_km: float, e: float, inclination_rad: float, argp_rad: float,
                    mass_kg: float, tether_length_km: float,
                    variant: MatrixVariant = "corrected") -> np.ndarray:
    """A (5 x 5) of Eq. 14 at the given elements; ``A @ X * t`` is the secular change in time t.

    The omega row carries a 1/e: callers must not ask for it at e = 0 (the planner drops it).
    """
    c = coupling_constant(a_km, mass_kg, tether_length_km)
    ci, si = math.cos(inclination_rad), math.sin(inclination_rad)
    c2w, s2w = math.cos(2.0 * argp_rad), math.sin(2.0 * argp_rad)
    inv_e = 1.0 / e if e > 0.0 else 0.0
    if variant == "exact":
        q = 1.0 - e * e
        return np.array([
            [8 * c * a_km * ci / q**2 * k for k in (1 + e * e / 2, e, 0.0, e * e * c2w / 4,
                                                    e * e * s2w / 4)],
            [4 * c * ci / q * k for k in (1.5 * e, 1.0, 0.0, e * c2w / 4, e * s2w / 4)],
            [4 * c * ci / q * k for k in (0.0, 0.0, inv_e, -s2w / 4, (1 + c2w) / 4)],
            [-4 * c * si / q * k for k in (0.5, 0.0, 0.0, 0.25, 0.0)],
            [-4 * c / q * k for k in (0.0, 0.0, 0.0, 0.0, 0.25)],
        ])
    if variant not in ("corrected", "paper"):
        raise ValueError(f"matrix variant: unknown value {variant!r}, expected one of {MATRIX_VARIANTS}")
    a31 = 4 * c * e * ci if variant == "paper" else 0.0
    return np.array([
        [8 * c * a_km * ci, 8 * c * a_km * e * ci, 0.0, 0.0, 0.0],
        [6 * c * e * ci, 4 * c * ci, 0.0, c * e * ci * c2w, c * e * ci * s2w],
        [a31, 0.0, 4 * c * ci * inv_e, -c * ci * s2w, c * ci * (c2w + 1.0)],
        [-2 * c * si, 0.0, 0.0, -c * si, 0.0],
        [0.0, 0.0, 0.0, 0.0, -c],
    ])
