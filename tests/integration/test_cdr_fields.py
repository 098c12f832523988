"""The fields the nodes read from raw CDR bytes equal rclpy's deserialisation of the same bytes."""

import math

import numpy as np
import pytest
from edt_ros.cdr_fields import (
    CurrentWriter,
    ElementsWriter,
    command_step_and_current,
    step_elements,
)
from rclpy.serialization import deserialize_message, serialize_message

from edt_msgs.msg import OrbitalElements, TetherCurrent

CASES = [("", 0, 0.0), ("", 7, -4.25), ("g", 2**40, 1e-300), ("geomagnetic", 3, 5.0),
         ("abcdefg", 1, float("inf"))]


@pytest.mark.parametrize("frame_id,step,current_a", CASES, ids=[f"frame{len(c[0])}" for c in CASES])
def test_command_step_and_current(frame_id: str, step: int, current_a: float) -> None:
    msg = TetherCurrent(step=step, current_a=current_a, unclipped_current_a=9.0, limit_bound="power")
    msg.header.frame_id = frame_id
    msg.header.stamp.sec, msg.header.stamp.nanosec = 12, 345
    assert command_step_and_current(serialize_message(msg)) == (step, current_a)


ELEMENT_CASES = [("", 0, 10.0), ("g", 2**40, 1e-3), ("geomagnetic", 3, 60.0), ("abcdefg", 12, 283.8)]


@pytest.mark.parametrize("frame_id,step,period_s", ELEMENT_CASES,
                         ids=[f"frame{len(c[0])}" for c in ELEMENT_CASES])
def test_step_elements(frame_id: str, step: int, period_s: float) -> None:
    rng = np.random.default_rng(step)
    values = rng.normal(size=15) * 1e3
    msg = OrbitalElements(step=step, control_period_s=period_s, a_km=values[0], e=values[1],
                          inclination_rad=values[2], raan_rad=values[3], argp_rad=values[4],
                          true_anomaly_rad=values[5], position_km=values[6:9], velocity_km_s=values[9:12],
                          current_a=values[12], fix=True)
    msg.header.frame_id = frame_id
    msg.header.stamp.sec, msg.header.stamp.nanosec = 2**31 - 1, 999_999_999
    read = step_elements(serialize_message(msg))
    case = f"frame_id {frame_id!r}"
    assert (read.t_ns, read.step) == ((2**31 - 1) * 10**9 + 999_999_999, step), case
    assert read.control_period_s == period_s, case
    np.testing.assert_array_equal(read.elements, values[:6], err_msg=case)
    np.testing.assert_array_equal(read.state, values[6:12], err_msg=case)
    assert read.finite, case


FLOAT_FIELDS = ["control_period_s", "a_km", "e", "inclination_rad", "raan_rad", "argp_rad",
                "true_anomaly_rad", *(f"position_km[{k}]" for k in range(3)),
                *(f"velocity_km_s[{k}]" for k in range(3))]


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf], ids=["nan", "inf", "-inf"])
@pytest.mark.parametrize("field", FLOAT_FIELDS)
def test_step_elements_is_not_finite_when_any_float_is_not(field: str, bad: float) -> None:
    """``finite`` is false when any float the controller computes with is not finite, and only
    then (the flown ``current_a``, which it does not read, may be anything)."""
    msg = OrbitalElements(step=7, control_period_s=10.0, a_km=7000.0, e=0.001, current_a=bad,
                          position_km=[7000.0, 0.0, 0.0], velocity_km_s=[0.0, 7.5, 0.0])
    assert step_elements(serialize_message(msg)).finite, "current_a alone"
    name, _, index = field.partition("[")
    if index:
        values = list(getattr(msg, name))
        values[int(index[:-1])] = bad
        setattr(msg, name, values)
    else:
        setattr(msg, name, bad)
    assert not step_elements(serialize_message(msg)).finite, f"{field} = {bad}"


def assert_rclpys_serialisation(packed: bytes, msg, case: str) -> None:
    """rclpy's deserialiser reads ``msg`` back from ``packed``, which is as long as rclpy's own
    serialisation. (Byte for byte they differ only in padding: rclpy's serialiser leaves whatever
    its buffer held there, the writers put zeros.)"""
    assert deserialize_message(packed, type(msg)) == msg, case
    assert len(packed) == len(serialize_message(msg)), case


@pytest.mark.parametrize("frame_id", ["", "g", "abc", "geomagnetic", "a" * 13])
@pytest.mark.parametrize("fix", [False, True])
def test_elements_writer_is_rclpys_serialisation(frame_id: str, fix: bool) -> None:
    rng = np.random.default_rng(len(frame_id))
    values = rng.normal(size=15) * 1e3
    t_ns, step = 123_456_789_012_345, 2**33 + 5
    msg = OrbitalElements(step=step, control_period_s=10.0, a_km=values[0], e=values[1],
                          inclination_rad=values[2], raan_rad=values[3], argp_rad=values[4],
                          true_anomaly_rad=values[5], position_km=values[6:9], velocity_km_s=values[9:12],
                          current_a=values[12], fix=fix, supply_power_w=values[13],
                          electron_density_m3=values[14])
    msg.header.frame_id = frame_id
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(t_ns, 10**9)
    packed = ElementsWriter(frame_id).pack(t_ns, step, 10.0, values[:6].tolist(), values[6:12],
                                           values[12], fix, values[13], values[14])
    assert_rclpys_serialisation(packed, msg, f"frame_id {frame_id!r}")


@pytest.mark.parametrize("frame_id", ["", "g", "abc", "geomagnetic"])
@pytest.mark.parametrize("limit_bound", ["", "none", "power", "current"])
def test_current_writer_is_rclpys_serialisation(frame_id: str, limit_bound: str) -> None:
    fields = dict(step=2**40 + 3, current_a=-4.5, unclipped_current_a=-7.25, saturated=True, law_active=True,
                  segment_index=2**32 - 1, emf_v=812.5, supply_voltage_v=-1.0e3, power_w=4.5e3,
                  power_limit_w=5.0e3, limit_bound=limit_bound)
    msg = TetherCurrent(**fields)
    msg.header.frame_id = frame_id
    msg.header.stamp.sec, msg.header.stamp.nanosec = 2**31 - 1, 999_999_999
    packed = CurrentWriter(frame_id).pack((2**31 - 1) * 10**9 + 999_999_999, **fields)
    assert_rclpys_serialisation(packed, msg, f"frame_id {frame_id!r}, limit_bound {limit_bound!r}")
