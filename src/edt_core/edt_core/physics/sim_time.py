"""Simulation time: integer nanoseconds from the environment's epoch, as the plant owns it.

Every flight (in-process, the graph's nodes, the bag tools) counts time in integer nanoseconds so
that the same inputs give the same steps; seconds are derived at the edge.
"""

NS_PER_S: int = 1_000_000_000
"""Nanoseconds per second [ns/s]."""


def control_period_ns(control_period_s: float) -> int:
    """A control period as integer nanoseconds (> 0); ValueError naming ``control_period_s``."""
    dt_ns = int(round(control_period_s * NS_PER_S))
    if dt_ns <= 0:
        raise ValueError(f"control_period_s: must be > 0, got {control_period_s}")
    return dt_ns


def quantize_s(duration_s: float, control_period_s: float | None) -> float:
    """A duration rounded to a whole number (>= 1) of control periods (None: unchanged)."""
    if control_period_s is None:
        return duration_s
    return max(1, round(duration_s / control_period_s)) * control_period_s
