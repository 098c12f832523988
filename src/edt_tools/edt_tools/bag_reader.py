"""Reading an edt bag (written by ``edt transfer`` or ``ros2 bag record``) into arrays."""

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader

from edt_tools.bag_types import edt_typestore

ELEMENT_FIELDS = ("a_km", "e", "inclination_rad", "raan_rad", "argp_rad", "true_anomaly_rad")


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
    """Every message's CDR bytes per topic, in bag order (for determinism checks)."""


def _stamp_s(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def read_bag(path: str | Path) -> BagContents:
    """Read every edt message of the bag at ``path``."""
    store = edt_typestore()
    el_rows, el_t, el_step, el_cur = [], [], [], []
    cur_t, cur_step, cur, uncl, sat, active = [], [], [], [], [], []
    laws = []
    raw: dict[str, list[bytes]] = {}
    with AnyReader([Path(path)], default_typestore=store) as reader:
        for conn, _timestamp, data in reader.messages():
            raw.setdefault(conn.topic, []).append(bytes(data))
            kind = conn.msgtype.rsplit("/", 1)[-1]
            if kind not in ("OrbitalElements", "TetherCurrent", "CurrentLaw"):
                continue
            msg = reader.deserialize(data, conn.msgtype)
            if kind == "OrbitalElements":
                el_rows.append([getattr(msg, f) for f in ELEMENT_FIELDS])
                el_t.append(_stamp_s(msg))
                el_step.append(msg.step)
                el_cur.append(msg.current_a)
            elif kind == "TetherCurrent":
                cur_t.append(_stamp_s(msg))
                cur_step.append(msg.step)
                cur.append(msg.current_a)
                uncl.append(msg.unclipped_current_a)
                sat.append(msg.saturated)
                active.append(msg.law_active)
            else:
                laws.append(msg)
    return BagContents(
        elements_t_s=np.array(el_t), elements_step=np.array(el_step, dtype=np.int64),
        elements=np.array(el_rows).reshape(-1, 6), elements_current_a=np.array(el_cur),
        current_t_s=np.array(cur_t), current_step=np.array(cur_step, dtype=np.int64),
        current_a=np.array(cur), unclipped_current_a=np.array(uncl), saturated=np.array(sat, dtype=bool),
        law_active=np.array(active, dtype=bool), laws=laws, raw=raw)
