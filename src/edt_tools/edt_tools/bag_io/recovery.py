"""Reading and re-indexing a bag whose recorder was killed.

A recorder killed by ``kill -9`` cannot write the MCAP summary and footer nor ``metadata.yaml``,
and rosbags' reader refuses such a file. The recorder closes and flushes its pending chunk every
``flush_period_s`` (``recorder_node``), so the file holds every message up to the last flush
before the kill; :func:`scan_mcap` reads the records up to the last complete one,
:func:`open_reader` gives ``read_bag`` a reader over them, and :func:`reindex_bag` rewrites them
as a complete bag (what ``ros2 bag reindex`` does for sqlite3 bags).
"""

import struct
from collections.abc import Collection, Iterator
from dataclasses import dataclass
from pathlib import Path

from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys.store import Typestore

from edt_tools.bag_io.typestore import edt_typestore

MCAP_MAGIC = b"\x89MCAP0\r\n"


def mcap_file(path: str | Path) -> Path:
    """The MCAP file of a bag directory (or the file itself)."""
    path = Path(path)
    if path.is_file():
        return path
    files = sorted(path.glob("*.mcap"))
    if len(files) != 1:
        raise FileNotFoundError(f"{path}: expected one .mcap file, found {len(files)}")
    return files[0]


def bag_is_complete(path: str | Path) -> bool:
    """True if the bag has its ``metadata.yaml`` and its MCAP file ends with the footer magic."""
    path = Path(path)
    if path.is_dir() and not (path / "metadata.yaml").exists():
        return False
    with mcap_file(path).open("rb") as f:
        f.seek(0, 2)
        if f.tell() < 2 * len(MCAP_MAGIC):
            return False
        f.seek(-len(MCAP_MAGIC), 2)
        return f.read() == MCAP_MAGIC


def _records(buf: bytes, pos: int, end: int) -> Iterator[tuple[int, memoryview]]:
    """(opcode, content) of the MCAP records in buf[pos:end]; stops at a truncated record."""
    view = memoryview(buf)
    while pos + 9 <= end:
        op = view[pos]
        (length,) = struct.unpack_from("<Q", view, pos + 1)
        if pos + 9 + length > end:
            return  # cut off by the kill
        yield op, view[pos + 9:pos + 9 + length]
        pos += 9 + length


def _string(rec: memoryview, pos: int) -> tuple[str, int]:
    (n,) = struct.unpack_from("<I", rec, pos)
    return bytes(rec[pos + 4:pos + 4 + n]).decode(), pos + 4 + n


@dataclass(frozen=True)
class ScannedConnection:
    """A channel of a scanned MCAP file (what ``read_bag`` needs of a rosbags Connection)."""

    id: int
    topic: str
    msgtype: str


def scan_mcap(path: str | Path) -> tuple[list[ScannedConnection], list[tuple[int, int, bytes]]]:
    """Channels and messages ``(channel id, log time [ns], CDR bytes)`` of an MCAP file in file
    order, up to its last complete record (a truncated file is read as far as it goes)."""
    from rosbags.rosbag2.storage_mcap import decompress

    data = mcap_file(path).read_bytes()
    if not data.startswith(MCAP_MAGIC):
        raise ValueError(f"{path}: not an MCAP file")
    schemas: dict[int, str] = {}
    channels: dict[int, ScannedConnection] = {}
    messages: list[tuple[int, int, bytes]] = []

    def handle(op: int, rec: memoryview, nested: bool) -> bool:
        if op == 0x03:  # schema
            (sid,) = struct.unpack_from("<H", rec, 0)
            schemas[sid], _ = _string(rec, 2)
        elif op == 0x04:  # channel
            cid, sid = struct.unpack_from("<HH", rec, 0)
            topic, _ = _string(rec, 4)
            channels.setdefault(cid, ScannedConnection(cid, topic, schemas.get(sid, "")))
        elif op == 0x05:  # message
            cid, _seq, log_time, _publish_time = struct.unpack_from("<HIQQ", rec, 0)
            messages.append((cid, log_time, bytes(rec[22:])))
        elif op == 0x06 and not nested:  # chunk
            _t0, _t1, size, crc = struct.unpack_from("<QQQI", rec, 0)
            compression, pos = _string(rec, 28)
            (compressed_size,) = struct.unpack_from("<Q", rec, pos)
            payload = bytes(rec[pos + 8:pos + 8 + compressed_size])
            inner = decompress(payload, compression, size, crc) if compression else payload
            for inner_op, inner_rec in _records(inner, 0, len(inner)):
                handle(inner_op, inner_rec, True)
        elif op == 0x0F:  # data end: the summary follows
            return False
        return True

    for op, rec in _records(data, len(MCAP_MAGIC), len(data)):
        if not handle(op, rec, False):
            break
    return list(channels.values()), messages


class TruncatedBagReader:
    """The part of rosbags' ``AnyReader`` interface ``read_bag`` uses, over :func:`scan_mcap`.

    Messages come in time order (ties in file order), as from an indexed bag.
    """

    def __init__(self, path: str | Path, typestore: Typestore) -> None:
        self.path = Path(path)
        self.typestore = typestore
        self.connections, self._messages = scan_mcap(path)

    def __enter__(self) -> "TruncatedBagReader":
        return self

    def __exit__(self, *_exc) -> None:
        self._messages = []

    def messages(self, connections: Collection[ScannedConnection] | None = None
                 ) -> Iterator[tuple[ScannedConnection, int, bytes]]:
        by_id = {c.id: c for c in (self.connections if connections is None else connections)}
        for cid, t_ns, data in sorted(self._messages, key=lambda m: m[1]):
            if cid in by_id:
                yield by_id[cid], t_ns, data

    def deserialize(self, data: bytes, msgtype: str):
        return self.typestore.deserialize_cdr(data, msgtype)


def open_reader(path: str | Path, typestore: Typestore | None = None):
    """rosbags' reader for a complete bag, :class:`TruncatedBagReader` for a killed recorder's."""
    store = typestore or edt_typestore()
    if bag_is_complete(path):
        return AnyReader([Path(path)], default_typestore=store)
    return TruncatedBagReader(path, store)


def reindex_bag(path: str | Path, out: str | Path | None = None) -> Path:
    """Write the readable part of an incomplete bag as a complete bag (default ``<path>_reindexed``)."""
    path = Path(path)
    out = Path(out) if out is not None else path.with_name(path.name + "_reindexed")
    store = edt_typestore()
    connections, messages = scan_mcap(path)
    writer = Writer(out, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    try:
        conns = {c.id: writer.add_connection(c.topic, c.msgtype, typestore=store) for c in connections}
        for cid, t_ns, data in messages:
            writer.write(conns[cid], t_ns, data)
    finally:
        writer.close()
    return out
