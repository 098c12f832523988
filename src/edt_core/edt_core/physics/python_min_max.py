"""CPython's ``min`` and ``max`` of two floats in compiled code: the first argument unless the
second is strictly beyond it (so a NaN second argument gives the first), which is what the
Python objects compute and the compiled stretch of steps must repeat to the bit."""

from numba import njit


@njit(cache=True)
def py_max(a: float, b: float) -> float:
    """CPython's ``max(a, b)``: ``a`` unless ``b > a``."""
    return b if b > a else a


@njit(cache=True)
def py_min(a: float, b: float) -> float:
    """CPython's ``min(a, b)``: ``a`` unless ``b < a``."""
    return b if b < a else a
