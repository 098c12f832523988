"""``Law`` <-> ``CurrentLaw``: the guidance node publishes the law in hand, the controller node
flies the one it receives, field for field (``core.law``)."""

import numpy as np
from edt_core.guidance.law.law import Law, LawForm
from edt_core.guidance.request import LawKind
from edt_core.physics.sim_time import NS_PER_S

from edt_msgs.msg import CurrentLaw


def law_message(law: Law | None, target_elements: np.ndarray | None = None, guidance_mode: str = "",
                stamp_ns: int = 0) -> CurrentLaw:
    """The message of ``law`` (None: the inactive law), stamped with the sim time ``stamp_ns`` of
    the elements it answers."""
    msg = CurrentLaw()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, NS_PER_S)
    if law is None:
        return msg
    msg.segment_start.sec, msg.segment_start.nanosec = divmod(law.start_ns, NS_PER_S)
    msg.active = True
    msg.x_a = [float(v) for v in law.x_a]
    msg.segment_index = law.index
    msg.segment_count = law.count
    msg.segment_duration_s = law.duration_s
    msg.tof_s = law.tof_s
    msg.current_limit_a = law.current_limit_a
    msg.overdrive = float(law.gain)
    msg.guidance_mode = guidance_mode
    msg.law_kind = law.law_kind
    if law.form != LawForm.COSTATE:
        msg.mean_perigee = law.form == LawForm.MEAN_PERIGEE
        msg.argp_ref_rad = law.argp_ref_rad
        msg.argp_rate_rad_s = law.argp_rate_rad_s
    else:
        msg.costates = [float(v) for v in law.costates]
        msg.costate_nodal = law.costate_nodal
        msg.mean_perigee = law.costate_mean_perigee
        msg.argp_ref_rad = law.argp_ref_rad
        msg.argp_rate_rad_s = law.argp_rate_rad_s
    if target_elements is not None:
        (msg.target_a_km, msg.target_e, msg.target_inclination_rad, msg.target_raan_rad,
         msg.target_argp_rad) = (float(v) for v in target_elements[:5])
    return msg


def law_of_message(msg: CurrentLaw) -> Law | None:
    """The law a message carries (None for the inactive law); an overdrive of 0 means 1, an empty
    ``law_kind`` Eq. 11 (version-1 laws); a kind neither Eq. 11 nor costate is kept as the form, for
    the controller to refuse."""
    if not msg.active:
        return None
    start_ns = msg.segment_start.sec * NS_PER_S + msg.segment_start.nanosec
    return Law(msg.segment_index, msg.segment_count, start_ns, msg.segment_duration_s, msg.tof_s,
               np.asarray(msg.x_a, dtype=float), msg.current_limit_a, msg.overdrive or 1.0,
               form=_form(msg.law_kind or LawKind.EQ11, msg.mean_perigee),
               argp_ref_rad=msg.argp_ref_rad, argp_rate_rad_s=msg.argp_rate_rad_s,
               costates=np.asarray(msg.costates, dtype=float), costate_nodal=msg.costate_nodal,
               costate_mean_perigee=msg.law_kind == LawKind.COSTATE and msg.mean_perigee)


def _form(law_kind: str, mean_perigee: bool) -> str:
    """The law's form of a message's ``law_kind`` and ``mean_perigee``."""
    if law_kind == LawKind.COSTATE:
        return LawForm.COSTATE
    if law_kind == LawKind.EQ11:
        return LawForm.MEAN_PERIGEE if mean_perigee else LawForm.EQ11
    return law_kind
