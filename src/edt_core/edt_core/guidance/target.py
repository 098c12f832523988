"""The target of a transfer, the goals of its accuracy and the errors against it.

Element order ``[a, e, i, Omega, omega]`` (``element_order``), angles in rad; the change still to
make is in the paper's order (the rows the guidance solves for). Units: km, rad.
"""

import math
from dataclasses import dataclass

import numpy as np

from edt_core.guidance.element_order import to_paper
from edt_core.physics.elements import wrap_pi

GOALS: tuple[float, ...] = (0.01, 1.0e-5, math.radians(1e-4), math.radians(1e-4), math.radians(0.01))
"""|final error| at most this is a success, per element [a km, e, i rad, Omega rad, omega rad]."""
GOAL_NAMES: tuple[str, ...] = ("a", "e", "i", "Omega", "omega")
"""The elements of :data:`GOALS`, in its order."""


@dataclass(frozen=True)
class Target:
    """Target elements [a_km, e, i, Omega, omega] (rad)."""

    elements: np.ndarray

    @staticmethod
    def from_change(initial: np.ndarray, change: np.ndarray) -> "Target":
        """Target = initial + change, both ``[a, e, i, Omega, omega]``; angles wrapped."""
        out = np.asarray(initial[:5], dtype=float) + np.asarray(change[:5], dtype=float)
        out[3] %= 2.0 * math.pi
        out[4] %= 2.0 * math.pi
        return Target(out)


def remaining_change(elements: np.ndarray, target: Target) -> np.ndarray:
    """Delta from the elements to the target, paper order [a, e, omega, i, Omega]; angles wrapped
    to (-pi, pi]."""
    t = target.elements
    return to_paper([t[0] - elements[0], t[1] - elements[1], t[2] - elements[2],
                     wrap_pi(t[3] - elements[3]), wrap_pi(t[4] - elements[4])])


def element_errors(elements: np.ndarray, target: Target) -> np.ndarray:
    """Elements minus target, in the element order [a, e, i, Omega, omega]; angles in (-pi, pi]."""
    t = target.elements
    return np.array([elements[0] - t[0], elements[1] - t[1], elements[2] - t[2],
                     wrap_pi(elements[3] - t[3]), wrap_pi(elements[4] - t[4])])
