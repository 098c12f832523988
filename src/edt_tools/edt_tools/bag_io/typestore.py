"""The edt message types for ``rosbags``: a typestore with the interfaces of ``edt_msgs``.

The definitions are read from the installed ``.msg`` files (share/edt_msgs/msg), or from the
source tree when run from a checkout, so the bag's type hashes are the interfaces' own.
"""

import os
from functools import cache
from pathlib import Path

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

EDT_TYPES = ("OrbitalElements", "CurrentLaw", "TetherCurrent", "LibrationState")


def _msg_dir() -> Path:
    for prefix in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        candidate = Path(prefix) / "share" / "edt_msgs" / "msg"
        if candidate.is_dir():
            return candidate
    return Path(__file__).resolve().parents[3] / "edt_msgs" / "msg"


@cache
def edt_typestore() -> Typestore:
    """The ROS 2 Kilted typestore extended with the edt message types."""
    store = get_typestore(Stores.ROS2_KILTED)
    folder = _msg_dir()
    types: dict = {}
    for name in EDT_TYPES:
        types.update(get_types_from_msg((folder / f"{name}.msg").read_text(), f"edt_msgs/msg/{name}"))
    store.register(types)
    return store
