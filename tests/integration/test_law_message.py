"""``Law`` <-> ``CurrentLaw``: what the guidance node publishes is what the controller node flies.

Each field of the law survives the message (float64 fields bit for bit), the inactive law is the
message with ``active`` false, and a version-1 message (no ``law_kind``, overdrive 0) reads as an
Eq. 11 law with K = 1 (the message's documented meaning of those values).
"""

import dataclasses
import math

import numpy as np
import pytest
from edt_core.guidance.law.law import Law, LawForm
from edt_guidance.law_message import law_message, law_of_message

from edt_msgs.msg import CurrentLaw

LAWS = {
    "paper": Law(2, 5, 123_456_789_012, 3600.5, 7200.25, np.array([1.5, -0.25, 0.125, 3.0, -1e-3]), 5.0,
                 1.0),
    "sign law": Law(0, 1, 0, 60.0, 60.0, np.array([1.0, 0.0, 0.0, 0.5, 0.0]), 5.0, math.inf),
    "mean perigee": Law(1, 4, 10_000_000_000, 5400.0, 9e4, np.array([0.5, 1.0, -1.0, 0.0, 0.0]), 4.0,
                        1.0, form=LawForm.MEAN_PERIGEE, argp_ref_rad=1.25, argp_rate_rad_s=-3e-7),
    "costate": Law(0, 3, 0, 86400.0, 3e5, np.zeros(5), 5.0, 12.5, form=LawForm.COSTATE,
                   costates=np.array([1e3, -2e2, 0.0, 5.0, 1e-2]), costate_nodal=True),
    "costate on the mean perigee": Law(3, 40, 7_200_000_000_000, 5900.0, 3.5e5, np.zeros(5), 5.0,
                                       math.inf, form=LawForm.COSTATE,
                                       costates=np.array([1e-2, -17.5, 0.0, 140.0, 0.0]), argp_ref_rad=1.5,
                                       argp_rate_rad_s=1.3e-6, costate_mean_perigee=True),
}
SENT_FIELDS = ("index", "count", "start_ns", "duration_s", "tof_s", "current_limit_a", "gain", "form",
               "argp_ref_rad", "argp_rate_rad_s", "costate_nodal", "costate_mean_perigee")


@pytest.mark.parametrize("name", LAWS)
def test_every_field_of_the_law_survives_the_message(name: str) -> None:
    law = LAWS[name]
    target = np.array([7000.0, 0.01, 0.5, 1.0, 2.0])
    msg = law_message(law, target, "precise", stamp_ns=law.start_ns + 7)
    back = law_of_message(msg)
    for field in SENT_FIELDS:
        assert getattr(back, field) == getattr(law, field), f"{name}: {field}"
    assert np.array_equal(back.x_a, law.x_a), name
    costates = law.costates if law.form == LawForm.COSTATE else np.zeros(0)
    assert np.array_equal(back.costates, costates), name
    assert (msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec) == law.start_ns + 7, name
    assert [msg.target_a_km, msg.target_e, msg.target_inclination_rad, msg.target_raan_rad,
            msg.target_argp_rad] == target.tolist(), name


def test_the_inactive_law_and_a_version_1_message() -> None:
    assert not law_message(None, stamp_ns=5).active
    assert law_of_message(law_message(None)) is None
    v1 = CurrentLaw(active=True, x_a=[1.0, 0.0, 0.0, 0.0, 0.0], segment_duration_s=60.0, current_limit_a=5.0)
    law = law_of_message(v1)
    assert law.form == LawForm.EQ11 and law.gain == 1.0
    assert dataclasses.replace(law, x_a=law.x_a).end_ns == 60 * 10**9
