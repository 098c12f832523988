"""Values quoted in error messages, bounded: hostile input (a 1 MB string, a 5000-digit integer, a
deeply nested list) gives a short line, never a huge one or a traceback. Used by the request checks
here and by every input check of the tools."""

import math
import reprlib
from typing import Any

REPR_CHARS = 60
"""Longest quoted value in an error message."""


class _BoundedRepr(reprlib.Repr):
    """reprlib with big integers described, not written out (a 5000-digit int has no repr)."""

    def repr_int(self, x: int, level: int) -> str:
        if x.bit_length() > 64:
            return f"<an integer of {int(x.bit_length() * math.log10(2)) + 1} digits>"
        return repr(x)


_REPR = _BoundedRepr()
_REPR.maxstring = _REPR.maxother = REPR_CHARS
_REPR.maxlevel, _REPR.maxlist, _REPR.maxdict = 3, 6, 6


def bounded_repr(value: Any) -> str:
    """``repr(value)`` cut to about :data:`REPR_CHARS` characters; safe on any parsed value."""
    text = _REPR.repr(value)
    return text if len(text) <= REPR_CHARS + 10 else text[:REPR_CHARS] + "..."
