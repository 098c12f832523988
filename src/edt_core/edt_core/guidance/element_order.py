"""The two orders of the five orbital elements, with named indices and the conversions.

- The element order ``[a, e, i, Omega, omega]`` (``physics.elements``; targets, errors, goals).
- The paper's order ``[a, e, omega, i, Omega]`` (the rows of Eq. 14: the averaged matrix, the
  changes Delta and the rates the guidance solves for).

Every change of order goes through :func:`to_paper` and :func:`from_paper`.
"""

import numpy as np

SMA, ECC, INC, RAAN, ARGP = 0, 1, 2, 3, 4
"""Indices in the element order (a, e, i, Omega, omega)."""
PAPER_TO_ELEMENT: tuple[int, ...] = (SMA, ECC, ARGP, INC, RAAN)
"""Index in the element order of each row of the paper's order."""
ELEMENT_TO_PAPER: tuple[int, ...] = tuple(PAPER_TO_ELEMENT.index(k) for k in range(5))
"""Row in the paper's order of each index of the element order."""
FREE_ELEMENTS: dict[str, int] = {"argp": ARGP, "raan": RAAN}
"""The elements a request may leave free, by name: their index in the element order."""


def to_paper(elements: np.ndarray) -> np.ndarray:
    """The first five of ``elements`` (element order) in the paper's order (a new array)."""
    return np.asarray(elements, dtype=float)[list(PAPER_TO_ELEMENT)]


def from_paper(paper: np.ndarray, size: int = 5) -> np.ndarray:
    """A paper-ordered 5-vector in the element order, zero-padded to ``size`` (a new array)."""
    out = np.zeros(size)
    out[list(PAPER_TO_ELEMENT)] = np.asarray(paper, dtype=float)[:5]
    return out


def free_paper_rows(free: tuple[str, ...] | list[str]) -> set[int]:
    """The paper-ordered rows of the elements named in ``free`` (``FREE_ELEMENTS``' names)."""
    return {ELEMENT_TO_PAPER[FREE_ELEMENTS[name]] for name in free}
