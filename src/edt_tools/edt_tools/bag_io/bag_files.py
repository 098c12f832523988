"""The files of a bag that ``edt report`` may read, checked before any is opened for reading:
regular files only (never a device, FIFO or socket), each inside the bag's own folder (a link
that leads out of it is refused), the MCAP file at most :data:`MAX_BAG_BYTES`, and every topic
that ``metadata.yaml`` lists of a message type the reader knows.

Errors are :class:`BagFileError` whose one-line message starts with the path.
"""

import os
import stat
from pathlib import Path, PurePath

from edt_tools.inputs import bounded_yaml

MAX_BAG_BYTES = 4 * 1024**3
"""Largest MCAP file read (4 GiB): a killed recorder's file is read into memory whole; the longest
shipped transfer's bag is far below it."""


class BagFileError(ValueError):
    """A bag file that must not be read."""


def _kind(mode: int) -> str:
    return next((name for test, name in bounded_yaml.FILE_KINDS if test(mode)), "not a regular file")


def check_regular(path: Path, folder: Path | None, max_bytes: int | None = None) -> None:
    """``path`` is a regular file (after links), inside ``folder`` if given, of at most ``max_bytes``."""
    if folder is not None and path.is_symlink():
        inside = path.resolve()
        if folder.resolve() not in inside.parents:
            raise BagFileError(f"{path}: a link out of the bag (to {inside})")
    try:
        st = os.stat(path)
    except OSError as err:
        raise BagFileError(f"{path}: cannot read: {err.strerror}") from None
    if not stat.S_ISREG(st.st_mode):
        raise BagFileError(f"{path}: is {_kind(st.st_mode)}, not a regular file")
    if max_bytes is not None and st.st_size > max_bytes:
        raise BagFileError(f"{path}: {st.st_size / 1024**3:.1f} GiB, larger than the "
                           f"{max_bytes / 1024**3:g} GiB a bag may have")


def metadata(bag: Path) -> dict | None:
    """The bag's ``rosbag2_bagfile_information`` (bounded loader), None without the file."""
    path = bag / "metadata.yaml"
    if not path.exists() and not path.is_symlink():
        return None
    check_regular(path, bag)
    where = f"{bag}: metadata.yaml"
    try:
        info = bounded_yaml.load_file(path, where, prefix_fields=True)["rosbag2_bagfile_information"]
    except bounded_yaml.YamlInputError as err:
        raise BagFileError(str(err)) from None
    except (KeyError, TypeError):
        raise BagFileError(f"{where}: not rosbag2 metadata (no rosbag2_bagfile_information)") from None
    if not isinstance(info, dict):
        raise BagFileError(f"{where}: not rosbag2 metadata (no rosbag2_bagfile_information)")
    return info


def check_types(bag: Path, info: dict, known: set[str]) -> None:
    """Every topic ``metadata.yaml`` lists has a message type in ``known``."""
    for entry in info.get("topics_with_message_count") or []:
        try:
            topic = entry["topic_metadata"]
            name, msgtype = str(topic["name"]), str(topic["type"])
        except (KeyError, TypeError):
            raise BagFileError(f"{bag}: metadata.yaml: a topic without a name and a type") from None
        if msgtype not in known:
            raise BagFileError(f"{bag}: metadata.yaml: topic {name} has an unknown message type {msgtype!r}")


def check_bag_files(bag: Path, known: set[str]) -> None:
    """Refuse a bag (a folder or its MCAP file) with a file that must not be read."""
    if not bag.is_dir():
        check_regular(bag, None, MAX_BAG_BYTES)
        return
    info = metadata(bag)
    names = {p.name for p in bag.glob("*.mcap")}
    if info is not None:
        check_types(bag, info, known)
        names |= {PurePath(str(x)).name for x in info.get("relative_file_paths") or []}
    for name in sorted(names):
        path = bag / name
        if path.exists() or path.is_symlink():  # a listed file that is missing is the reader's to report
            check_regular(path, bag, MAX_BAG_BYTES)
