"""Reading an edt bag (written by ``edt transfer`` or ``ros2 bag record``) into arrays.

The per-step topics (``OrbitalElements``, ``TetherCurrent``: one message per control step, some
300,000 of each in the longest transfer) are decoded in one go with numpy from their raw CDR
bytes: every message of a topic has the same layout (fixed-size fields after the header's
``frame_id`` string), so the concatenated bytes are one structured array. The layout is checked
against rosbags' own deserialiser on the first and the last message, and a topic whose messages
differ in size or encoding falls back to deserialising message by message. ``CurrentLaw``
messages (one per segment) are always deserialised.
"""

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from edt_tools.bag_io.recovery import open_reader
from edt_tools.bag_io.typestore import edt_typestore

ELEMENT_FIELDS = ("a_km", "e", "inclination_rad", "raan_rad", "argp_rad", "true_anomaly_rad")
KINDS = ("OrbitalElements", "TetherCurrent", "CurrentLaw", "LibrationState")
TRUTH = "truth"
"""The kind of the ``elements_truth`` topic (OrbitalElements of the truth, with a navigation sensor)."""
ELEMENTS_TRUTH_TOPIC = "elements_truth"


@dataclass
class BagContents:
    """The edt topics of a bag; times are header stamps in sim seconds."""

    elements_t_s: np.ndarray
    elements_step: np.ndarray
    elements: np.ndarray
    """(n, 6): a_km, e, i, Omega, omega, nu (rad)."""
    elements_current_a: np.ndarray
    current_t_s: np.ndarray
    current_step: np.ndarray
    current_a: np.ndarray
    unclipped_current_a: np.ndarray
    saturated: np.ndarray
    law_active: np.ndarray
    laws: list
    """The CurrentLaw messages, deserialised, in order."""
    raw: dict[str, list[bytes]]
    """Every message's CDR bytes per topic, in bag order (for determinism checks; empty when
    read with ``raw=False``)."""
    topics: dict[str, str] = field(default_factory=dict)
    """edt message kind (OrbitalElements, TetherCurrent, CurrentLaw) -> topic name in the bag."""
    control_period_s: np.ndarray = field(default_factory=lambda: np.zeros(0))
    """The plant's control period of each elements message [s]."""
    frame_id: str = ""
    """The elements' header frame (``geomagnetic``)."""
    elements_state: np.ndarray = field(default_factory=lambda: np.zeros((0, 6)))
    """(n, 6): each elements message's inertial position [km] and velocity [km/s]."""
    truth_step: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    truth_elements: np.ndarray = field(default_factory=lambda: np.zeros((0, 6)))
    """With a navigation sensor: the truth's elements (``elements_truth``; ``elements`` holds the
    measurement), (n, 6) as ``elements``; empty otherwise."""
    truth_state: np.ndarray = field(default_factory=lambda: np.zeros((0, 6)))
    supply_power_w: np.ndarray = field(default_factory=lambda: np.zeros(0))
    """The truth's supply power of each step (``OrbitalElements.supply_power_w``: with a sensor
    from ``elements_truth``) [W]; empty for a bag recorded before the field existed."""
    electron_density_m3: np.ndarray = field(default_factory=lambda: np.zeros(0))
    """The truth's electron density of each step (``OrbitalElements.electron_density_m3``, from the
    same messages as ``supply_power_w``) [m^-3]; empty for a bag recorded before the field existed."""
    libration_step: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    libration: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    """With a librating tether: the measured libration of each ``LibrationState`` (``libration``
    topic), (n, 4) pitch, roll [rad], their rates [rad/s]; empty otherwise."""


class BagError(ValueError):
    """A bag without the edt topics, or with more than one set of them."""


def _stamp_s(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def _align(pos: int, n: int) -> int:
    return (pos + n - 1) // n * n


def _layout(kind: str, frame_len: int, size: int | None = None) -> np.dtype:
    """Structured dtype of one CDR (little-endian) message whose frame_id has ``frame_len``
    bytes (with its NUL). Offsets count the 4-byte encapsulation header; CDR aligns each
    primitive to its size relative to the end of that header."""
    names, formats, offsets = ["encaps", "sec", "nanosec", "frame_len"], [">u2", "<i4", "<u4", "<u4"], \
        [0, 4, 8, 12]
    pos = _align(12 + frame_len, 8)  # payload offset of the uint64 step

    def add(name: str, fmt: str, payload_offset: int) -> None:
        names.append(name)
        formats.append(fmt)
        offsets.append(4 + payload_offset)

    add("step", "<u8", pos)
    pos += 8
    if kind == "OrbitalElements":
        for name in ("control_period_s", *ELEMENT_FIELDS):
            add(name, "<f8", pos)
            pos += 8
        add("position_km", ("<f8", 3), pos)
        add("velocity_km_s", ("<f8", 3), pos + 24)
        pos += 48
        add("current_a", "<f8", pos)
    elif kind == "TetherCurrent":
        add("current_a", "<f8", pos)
        add("unclipped_current_a", "<f8", pos + 8)
        add("saturated", "u1", pos + 16)
        add("law_active", "u1", pos + 17)
        add("segment_index", "<u4", _align(pos + 18, 4))
    else:
        raise ValueError(kind)
    spec = {"names": names, "formats": formats, "offsets": offsets}
    if size is not None:
        spec["itemsize"] = size
    return np.dtype(spec)


def _decode_fast(kind: str, messages: list[bytes]) -> np.ndarray | None:
    """All messages as one structured array, or None if they do not share one layout.

    Only the fixed-layout prefix that holds the fields read here is decoded, so fields appended
    to the interface later (even variable-length strings) do not matter."""
    if not messages or len(messages[0]) < 16:
        return None
    frame_len = int(np.frombuffer(messages[0], dtype="<u4", count=4, offset=0)[3])
    try:
        dtype = _layout(kind, frame_len)
    except ValueError:
        return None
    prefix = dtype.itemsize  # the end of the last field read
    if any(len(m) < prefix for m in messages):
        return None
    if all(len(m) == prefix for m in messages):
        buf = b"".join(messages)
    else:
        buf = b"".join([m[:prefix] for m in messages])
    arr = np.frombuffer(buf, dtype=dtype)
    if np.any(arr["encaps"] != 1) or np.any(arr["frame_len"] != frame_len):  # CDR_LE, one frame_id
        return None
    return arr


APPENDED_OFFSETS = {"supply_power_w": 128, "electron_density_m3": 136}
"""Payload offsets of the float64 fields appended to ``OrbitalElements`` after the uint64 ``step``
(the 8-byte fields, ``fix`` and its padding before them) [bytes]."""


def _appended_field(messages: list[bytes], deserialize, name: str) -> np.ndarray:
    """The appended float64 field ``name`` of every ``OrbitalElements`` (empty if a message lacks it)."""
    if not messages:
        return np.zeros(0)
    first = messages[0]
    if first[:2] != b"\x00\x01" or len(first) < 16:
        msgs = [deserialize(m) for m in messages]
        if not all(hasattr(m, name) for m in msgs):
            return np.zeros(0)
        return np.array([getattr(m, name) for m in msgs], dtype=np.float64)
    frame_len = int(np.frombuffer(first, dtype="<u4", count=4, offset=0)[3])
    offset = 4 + _align(12 + frame_len, 8) + APPENDED_OFFSETS[name]
    if any(len(m) < offset + 8 for m in messages):
        return np.zeros(0)
    return np.array([np.frombuffer(m, dtype="<f8", count=1, offset=offset)[0] for m in messages])


def _matches(arr: np.ndarray, k: int, msg, kind: str) -> bool:
    row = arr[k]
    if (int(row["sec"]), int(row["nanosec"]), int(row["step"])) != (
            msg.header.stamp.sec, msg.header.stamp.nanosec, msg.step):
        return False
    names = (("control_period_s", *ELEMENT_FIELDS, "current_a") if kind == "OrbitalElements"
             else ("current_a", "unclipped_current_a"))
    if any(float(row[n]) != float(getattr(msg, n)) for n in names):
        return False
    if kind == "OrbitalElements":
        return (np.array_equal(row["position_km"], msg.position_km)
                and np.array_equal(row["velocity_km_s"], msg.velocity_km_s))
    return (bool(row["saturated"]) == bool(msg.saturated) and bool(row["law_active"]) == bool(msg.law_active)
            and int(row["segment_index"]) == msg.segment_index)


def _slow_rows(kind: str, messages: list[bytes], deserialize) -> np.ndarray:
    """The same structured array, built message by message with the deserialiser."""
    msgs = [deserialize(m) for m in messages]
    layout = _layout(kind, 1)
    dtype = np.dtype([(name, layout.fields[name][0]) for name in layout.names])
    arr = np.zeros(len(msgs), dtype=dtype)
    for k, msg in enumerate(msgs):
        arr["sec"][k] = msg.header.stamp.sec
        arr["nanosec"][k] = msg.header.stamp.nanosec
        arr["step"][k] = msg.step
        for name in dtype.names[5:]:
            arr[name][k] = getattr(msg, name)
    return arr


def _decode(kind: str, messages: list[bytes], deserialize) -> tuple[np.ndarray, str]:
    arr = _decode_fast(kind, messages)
    if arr is not None:
        first, last = deserialize(messages[0]), deserialize(messages[-1])
        if _matches(arr, 0, first, kind) and _matches(arr, len(arr) - 1, last, kind):
            return arr, first.header.frame_id
    arr = _slow_rows(kind, messages, deserialize)
    frame = deserialize(messages[0]).header.frame_id if messages else ""
    return arr, frame


def _times(arr: np.ndarray) -> np.ndarray:
    return arr["sec"].astype(np.float64) + arr["nanosec"].astype(np.float64) * 1e-9


def _pick_topics(connections, namespace: str | None) -> dict[str, str]:
    found: dict[str, set[str]] = {}
    for conn in connections:
        kind = conn.msgtype.rsplit("/", 1)[-1]
        if conn.topic.rsplit("/", 1)[-1] == ELEMENTS_TRUTH_TOPIC:
            kind = TRUTH
        if kind in (*KINDS, TRUTH) and conn.msgtype.startswith("edt_msgs/"):
            if namespace is None or conn.topic.startswith("/" + namespace.strip("/") + "/"):
                found.setdefault(kind, set()).add(conn.topic)
    for kind, names in found.items():
        if len(names) > 1:
            raise BagError(f"the bag has several {kind} topics ({', '.join(sorted(names))}): "
                           "give the namespace of one")
    if "OrbitalElements" not in found:
        raise BagError("the bag has no edt_msgs/msg/OrbitalElements topic")
    return {kind: next(iter(names)) for kind, names in found.items()}


def read_bag(path: str | Path, raw: bool = True, namespace: str | None = None) -> BagContents:
    """Read every edt message of the bag at ``path``.

    ``raw`` False skips keeping each message's bytes (faster, less memory); ``namespace`` picks
    one graph's topics when a bag holds several.
    """
    store = edt_typestore()
    raw_out: dict[str, list[bytes]] = {}
    with open_reader(path, store) as reader:  # a killed recorder's bag: up to its last flush
        topics = _pick_topics(reader.connections, namespace)
        by_topic = {topic: kind for kind, topic in topics.items()}
        step_msgs: dict[str, list[bytes]] = {"OrbitalElements": [], "TetherCurrent": [], TRUTH: []}
        laws = []
        attitudes = []
        wanted = reader.connections if raw else [c for c in reader.connections if c.topic in by_topic]
        for conn, _timestamp, data in reader.messages(connections=wanted):
            data = bytes(data)
            if raw:
                raw_out.setdefault(conn.topic, []).append(data)
            kind = by_topic.get(conn.topic)
            if kind == "CurrentLaw":
                laws.append(reader.deserialize(data, conn.msgtype))
            elif kind == "LibrationState":
                attitudes.append(reader.deserialize(data, conn.msgtype))
            elif kind is not None:
                step_msgs[kind].append(data)

        def deserializer(kind: str):
            return lambda data: reader.deserialize(data, f"edt_msgs/msg/{kind}")

        el, frame_id = _decode("OrbitalElements", step_msgs["OrbitalElements"],
                               deserializer("OrbitalElements"))
        cur, _ = _decode("TetherCurrent", step_msgs["TetherCurrent"], deserializer("TetherCurrent"))
        truth, _ = _decode("OrbitalElements", step_msgs[TRUTH], deserializer("OrbitalElements"))
        supply, density = (_appended_field(step_msgs[TRUTH] or step_msgs["OrbitalElements"],
                                           deserializer("OrbitalElements"), name)
                           for name in APPENDED_OFFSETS)
    elements = np.column_stack([el[name] for name in ELEMENT_FIELDS]) if len(el) else np.zeros((0, 6))
    truth_elements = (np.column_stack([truth[name] for name in ELEMENT_FIELDS]) if len(truth)
                      else np.zeros((0, 6)))

    def states(arr: np.ndarray) -> np.ndarray:
        if not len(arr):
            return np.zeros((0, 6))
        return np.ascontiguousarray(np.hstack([arr["position_km"], arr["velocity_km_s"]]), dtype=np.float64)
    return BagContents(
        elements_t_s=_times(el), elements_step=el["step"].astype(np.int64),
        elements=np.ascontiguousarray(elements, dtype=np.float64),
        elements_current_a=el["current_a"].astype(np.float64),
        current_t_s=_times(cur), current_step=cur["step"].astype(np.int64),
        current_a=cur["current_a"].astype(np.float64),
        unclipped_current_a=cur["unclipped_current_a"].astype(np.float64),
        saturated=cur["saturated"].astype(bool), law_active=cur["law_active"].astype(bool),
        laws=laws, raw=raw_out, topics=topics, control_period_s=el["control_period_s"].astype(np.float64),
        frame_id=frame_id, elements_state=states(el), truth_step=truth["step"].astype(np.int64),
        truth_elements=np.ascontiguousarray(truth_elements, dtype=np.float64), truth_state=states(truth),
        supply_power_w=supply, electron_density_m3=density,
        libration_step=np.array([m.step for m in attitudes], dtype=np.int64),
        libration=np.array([[m.pitch_rad, m.roll_rad, m.pitch_rate_rad_s, m.roll_rate_rad_s]
                            for m in attitudes], dtype=np.float64).reshape(-1, 4))
