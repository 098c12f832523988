"""A synthetic edt bag of any length, written fast (for the report's speed test).

One template message of each type is serialised by rosbags; the per-step fields are then written
into copies of its bytes with numpy (the fixed CDR layout of edt_tools.bag_io.reader), and the result checked
by deserialising messages with rosbags."""

import math
from pathlib import Path

import numpy as np
from edt_tools.bag_io.reader import _layout
from edt_tools.bag_io.typestore import edt_typestore
from rosbags.rosbag2 import StoragePlugin, Writer

NS = 1_000_000_000
_NUMPY = {"float64": np.float64, "float32": np.float32, "int8": np.int8, "uint8": np.uint8, "int16": np.int16,
          "uint16": np.uint16, "int32": np.int32, "uint32": np.uint32, "int64": np.int64, "uint64": np.uint64}


def _default(store, nodetype: int, detail):
    if nodetype == 1:  # base type
        name = detail[0]
        return "" if name == "string" else False if name == "bool" else 0.0 if name.startswith("float") else 0
    if nodetype == 2:  # message
        return message(store, detail)
    sub, length = detail if nodetype == 3 else (detail[0], 0)  # array or sequence
    if sub[0] == 1 and sub[1][0] in _NUMPY:
        return np.zeros(length, dtype=_NUMPY[sub[1][0]])
    return [_default(store, *sub) for _ in range(length)]


def message(store, typename: str, **values):
    """A message of ``typename`` with every field zero/empty except ``values`` (robust to fields
    added to the interfaces later)."""
    _consts, fields = store.fielddefs[typename]
    kwargs = {name: _default(store, nodetype, detail) for name, (nodetype, detail) in fields}
    kwargs.update(values)
    return store.types[typename](**kwargs)


def write_synthetic_bag(path: Path, steps: int, dt_s: float = 10.0, namespace: str = "/edt",
                        store=None) -> dict:
    """Write the bag with the interfaces of ``store`` (default: today's, ``edt_typestore``)."""
    store = store or edt_typestore()

    def header(stamp, frame_id):
        return message(store, "std_msgs/msg/Header", stamp=stamp, frame_id=frame_id)
    t = np.arange(steps + 1) * dt_s
    period = 2 * math.pi * math.sqrt(6878.0**3 / 398600.4418)
    phase = 2 * math.pi * t / period
    el = {"a_km": 6878.0 + 200.0 * t / t[-1] + 0.8 * np.sin(2 * phase), "e": 0.02 + 1e-4 * np.sin(phase),
          "inclination_rad": np.radians(30.0 + 5e-4 * np.sin(2 * phase)),
          "raan_rad": np.radians(1e-3 * np.sin(2 * phase)) % (2 * math.pi),
          "argp_rad": np.radians(30.0 + 0.5 * np.sin(2 * phase)), "true_anomaly_rad": phase % (2 * math.pi)}
    current = 1.65 - 3.31 * np.cos(2 * phase[:-1])
    target = (7078.0, 0.02, math.radians(30.0), 0.0, math.radians(30.0))

    def time_msg(ns: int):
        return message(store, "builtin_interfaces/msg/Time", sec=ns // NS, nanosec=ns % NS)

    template_el = message(store, "edt_msgs/msg/OrbitalElements", header=header(time_msg(0), "geomagnetic"),
                          control_period_s=dt_s)
    template_cur = message(store, "edt_msgs/msg/TetherCurrent", header=header(time_msg(0), ""),
                           law_active=True)
    raw_el = bytes(store.serialize_cdr(template_el, "edt_msgs/msg/OrbitalElements"))
    raw_cur = bytes(store.serialize_cdr(template_cur, "edt_msgs/msg/TetherCurrent"))
    ns = (np.arange(steps + 1) * int(round(dt_s * NS))).astype(np.int64)
    # writable views of the repeated template bytes (a numpy copy would zero the frame_id gap)
    arr_el = np.frombuffer(bytearray(raw_el * (steps + 1)), dtype=_layout("OrbitalElements", 12, len(raw_el)))
    arr_el["sec"], arr_el["nanosec"], arr_el["step"] = ns // NS, ns % NS, np.arange(steps + 1)
    for name, values in el.items():
        arr_el[name] = values
    arr_el["current_a"][1:] = current
    arr_cur = np.frombuffer(bytearray(raw_cur * steps), dtype=_layout("TetherCurrent", 1, len(raw_cur)))
    arr_cur["sec"], arr_cur["nanosec"], arr_cur["step"] = ns[:-1] // NS, ns[:-1] % NS, np.arange(steps)
    arr_cur["current_a"] = arr_cur["unclipped_current_a"] = current
    law = message(store, "edt_msgs/msg/CurrentLaw", header=header(time_msg(0), ""), active=True,
                  x_a=np.array([1.65, -0.04, -0.02, -3.31, 0.0]), segment_count=1,
                  segment_start=time_msg(0), segment_duration_s=float(t[-1]), tof_s=float(t[-1]),
                  current_limit_a=5.0, target_a_km=target[0], target_e=target[1],
                  target_inclination_rad=target[2], target_raan_rad=target[3], target_argp_rad=target[4])
    done = message(store, "edt_msgs/msg/CurrentLaw", header=header(time_msg(int(ns[-1])), ""))
    el_bytes, cur_bytes = arr_el.tobytes(), arr_cur.tobytes()
    n_el, n_cur = len(raw_el), len(raw_cur)
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        c_el = writer.add_connection(f"{namespace}/elements", "edt_msgs/msg/OrbitalElements", typestore=store)
        c_cur = writer.add_connection(f"{namespace}/tether_current", "edt_msgs/msg/TetherCurrent",
                                      typestore=store)
        c_law = writer.add_connection(f"{namespace}/current_law", "edt_msgs/msg/CurrentLaw", typestore=store)
        writer.write(c_law, 0, bytes(store.serialize_cdr(law, "edt_msgs/msg/CurrentLaw")))
        for k in range(steps + 1):
            writer.write(c_el, int(ns[k]), el_bytes[k * n_el:(k + 1) * n_el])
            if k < steps:
                writer.write(c_cur, int(ns[k]), cur_bytes[k * n_cur:(k + 1) * n_cur])
        writer.write(c_law, int(ns[-1]), bytes(store.serialize_cdr(done, "edt_msgs/msg/CurrentLaw")))
    check = store.deserialize_cdr(el_bytes[-n_el:], "edt_msgs/msg/OrbitalElements")
    assert (check.step, check.a_km, check.header.frame_id) == (steps, el["a_km"][-1], "geomagnetic"), check
    return {"final": np.array([el[k][-1] for k in el]), "target": np.array(target), "steps": steps}
