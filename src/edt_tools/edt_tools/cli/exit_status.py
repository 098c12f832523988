"""The exit status of a flight command that flew: 0, or 3 when the flight missed its goals."""

import sys

from edt_tools.inputs.limits import printable

MISSED_EXIT = 3
"""Exit status of a flight that ended without landing within its goals (its result is written)."""


def missed_exit(command: str, missed: str) -> int:
    """0, or :data:`MISSED_EXIT` with the one line that says why the flight missed."""
    if not missed:
        return 0
    print(f"edt {command}: missed: {printable(missed)}", file=sys.stderr)
    return MISSED_EXIT
