"""A recorded bag read whole, or refused with one line: a missing or damaged file, a device or a
link in place of a file (``bag_files``), or fewer messages than its ``metadata.yaml`` lists (an
MCAP file cut short after the recorder finished)."""

from pathlib import Path

from edt_tools.bag_io.bag_files import BagFileError, check_bag_files
from edt_tools.bag_io.reader import BagContents, BagError, read_bag
from edt_tools.bag_io.recovery import bag_is_complete, scan_mcap
from edt_tools.bag_io.typestore import edt_typestore
from edt_tools.inputs import bounded_yaml


class IncompleteBagError(RuntimeError):
    """The bag cannot be read as a whole record (missing, unreadable, truncated)."""


def metadata_counts(bag_path: Path) -> dict[str, int]:
    """Messages per topic that the bag's ``metadata.yaml`` lists (read with the bounded loader;
    empty without the file: a killed recorder's bag)."""
    path = bag_path / "metadata.yaml"
    if not path.exists():
        return {}
    where = f"{bag_path}: metadata.yaml"
    try:
        info = bounded_yaml.load_file(path, where, prefix_fields=True)["rosbag2_bagfile_information"]
        return {str(t["topic_metadata"]["name"]): int(t["message_count"])
                for t in info.get("topics_with_message_count") or []}
    except bounded_yaml.YamlInputError as err:
        raise IncompleteBagError(str(err)) from None
    except (KeyError, TypeError, ValueError, AttributeError):
        raise IncompleteBagError(f"{where}: not rosbag2 metadata (no topics_with_message_count)") from None


def read_complete_bag(bag_path: Path, namespace: str | None) -> BagContents:
    """The bag's edt messages; IncompleteBagError if it cannot be read or holds fewer messages than its
    ``metadata.yaml`` lists (an MCAP file cut short after the recorder finished)."""
    if not bag_path.exists():
        raise IncompleteBagError(f"{bag_path}: not a rosbag2 bag (no such file or folder)")
    try:
        check_bag_files(bag_path, set(edt_typestore().fielddefs))
    except BagFileError as err:
        raise IncompleteBagError(str(err)) from None
    if bag_path.is_dir() and not (bag_path / "metadata.yaml").exists() and not any(bag_path.glob("*.mcap")):
        raise IncompleteBagError(f"{bag_path}: not a rosbag2 bag (no metadata.yaml, no .mcap file)")
    listed = metadata_counts(bag_path) if bag_path.is_dir() else {}
    try:
        if listed and not bag_is_complete(bag_path):
            readable = len(scan_mcap(bag_path)[1])
            raise IncompleteBagError(f"{bag_path}: truncated: metadata.yaml lists {sum(listed.values())} "
                                     f"messages, the MCAP file ends early ({readable} readable); not "
                                     "reported as a flight")
        bag = read_bag(bag_path, raw=False, namespace=namespace)
    except IncompleteBagError:
        raise
    except Exception as err:  # noqa: BLE001 - a damaged file: any reader error is one line
        text = str(err)[:200] if isinstance(err, (BagError, OSError, ValueError)) else \
            f"cannot read the bag ({type(err).__name__}: {str(err)[:200]})"
        raise IncompleteBagError(text if text.startswith(str(bag_path)) else f"{bag_path}: {text}") from None
    held = {bag.topics[k]: n for k, n in (("OrbitalElements", len(bag.elements)),
                                          ("TetherCurrent", len(bag.current_a)),
                                          ("CurrentLaw", len(bag.laws))) if k in bag.topics}
    for topic, count in held.items():
        if listed.get(topic, count) != count:
            raise IncompleteBagError(f"{bag_path}: truncated or damaged: metadata.yaml lists {listed[topic]} "
                                     f"messages on {topic}, the MCAP file holds {count}")
    return bag
