"""The flight time a law in hand still plans: what the feedback and the status call time to go."""

from edt_core.guidance.law.law import Law
from edt_core.physics.sim_time import NS_PER_S


def predicted_remaining_s(law: Law, t_ns: int) -> float:
    """Sim time left at ``t_ns`` as ``law`` plans it [s]: the rest of its segment, then the rest of
    its solution's TOF after that segment (nothing after the last one)."""
    later = 0.0 if law.index == law.count - 1 else law.tof_s - law.duration_s
    return (law.end_ns - t_ns) / NS_PER_S + later
