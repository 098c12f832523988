"""``edt report`` reads only the bag's own regular files: a device, a FIFO or a link out of the bag
in place of the MCAP file is refused at once and in little memory; a topic of an unknown type in
``metadata.yaml`` is refused; a killed recorder's bag folder (no ``metadata.yaml``, the MCAP file
cut short) is read up to the cut. Through the real ``./edt``."""

import os
import resource
import stat
import struct
import subprocess
import time
from pathlib import Path

import pytest
import yaml
from graph_runner import ROOT
from synthetic_bag import write_synthetic_bag

STEPS = 400
LONG_STEPS = 4000
MAX_WALL_S = 1.0
MAX_RSS_MB = 200


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("bags") / "bag"
    write_synthetic_bag(path, STEPS)
    return path


def _report(bag_path: Path, out: Path, timeout_s: float = 120.0) -> tuple[subprocess.CompletedProcess, float]:
    """``./edt report``: the process and its wall time."""
    t0 = time.monotonic()
    proc = subprocess.run([str(ROOT / "edt"), "report", str(bag_path), "--out", str(out)],
                          capture_output=True, text=True, timeout=timeout_s)
    return proc, time.monotonic() - t0


def _error_line(proc: subprocess.CompletedProcess) -> str:
    lines = [line for line in proc.stderr.splitlines() if not line.startswith("[setup.sh]")]
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    return lines[0]


def _copy_without_mcap(bag: Path, folder: Path) -> tuple[Path, str]:
    folder.mkdir()
    (folder / "metadata.yaml").write_bytes((bag / "metadata.yaml").read_bytes())
    name = next(bag.glob("*.mcap")).name
    return folder, name


@pytest.mark.parametrize("kind", ["device", "fifo", "link out"])
def test_a_bag_whose_mcap_is_no_regular_file_of_the_bag_is_refused_at_once(bag: Path, tmp_path: Path,
                                                                           kind: str) -> None:
    folder, name = _copy_without_mcap(bag, tmp_path / "bad_bag")
    mcap = folder / name
    if kind == "device":
        os.mknod(mcap, stat.S_IFCHR | 0o600, os.makedev(1, 5))  # the zero device, inside the bag
    elif kind == "fifo":
        os.mkfifo(mcap)
    else:
        outside = tmp_path / "elsewhere.mcap"
        outside.write_bytes(next(bag.glob("*.mcap")).read_bytes())
        mcap.symlink_to(outside)
    t0 = time.monotonic()
    child = subprocess.Popen([str(ROOT / "edt"), "report", str(folder), "--out", str(tmp_path / "rep")],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _, stderr = child.communicate(timeout=60)
    wall = time.monotonic() - t0
    assert child.returncode == 2, stderr
    line = _error_line(subprocess.CompletedProcess([], 2, "", stderr))
    expected = {"device": "a character device", "fifo": "a FIFO", "link out": "a link out of the bag"}[kind]
    assert str(mcap) in line and expected in line, line
    assert not (tmp_path / "rep").exists()
    assert wall < 60.0


def test_the_refusal_takes_under_a_second_once_started(bag: Path, tmp_path: Path) -> None:
    """The device case in-process: the check itself, with the interpreter's start-up left out."""
    from edt_tools.bag_io.complete_bag import IncompleteBagError, read_complete_bag

    folder, name = _copy_without_mcap(bag, tmp_path / "zero_bag")
    os.mknod(folder / name, stat.S_IFCHR | 0o600, os.makedev(1, 5))
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t0 = time.monotonic()
    with pytest.raises(IncompleteBagError, match="a character device"):
        read_complete_bag(folder, None)
    assert time.monotonic() - t0 < MAX_WALL_S
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < MAX_RSS_MB * 1024


def test_an_unknown_message_type_in_the_metadata_is_refused(bag: Path, tmp_path: Path) -> None:
    folder = tmp_path / "typed_bag"
    folder.mkdir()
    for p in bag.iterdir():
        (folder / p.name).write_bytes(p.read_bytes())
    meta = yaml.safe_load((folder / "metadata.yaml").read_text())
    topics = meta["rosbag2_bagfile_information"]["topics_with_message_count"]
    current = next(t for t in topics if t["topic_metadata"]["name"].endswith("tether_current"))
    current["topic_metadata"]["type"] = "edt_msgs/msg/TetherCurrentV9"
    (folder / "metadata.yaml").write_text(yaml.safe_dump(meta))
    proc, _ = _report(folder, tmp_path / "rep")
    assert proc.returncode == 2, proc.stderr
    line = _error_line(proc)
    assert "tether_current" in line and "unknown message type 'edt_msgs/msg/TetherCurrentV9'" in line, line


def _chunk_starts(data: bytes) -> list[int]:
    """Offsets of the MCAP file's top-level chunk records (opcode 0x06)."""
    starts, pos = [], 8
    while pos + 9 <= len(data):
        (length,) = struct.unpack_from("<Q", data, pos + 1)
        if data[pos] == 0x06:
            starts.append(pos)
        pos += 9 + length
    return starts


def test_a_killed_recorders_bag_folder_is_read_up_to_the_cut(tmp_path: Path) -> None:
    """The MCAP file cut in the middle of its last chunk, no ``metadata.yaml``: the chunks before the
    cut are the flight so far."""
    long_bag = tmp_path / "long_bag"
    write_synthetic_bag(long_bag, LONG_STEPS)
    (long_bag / "metadata.yaml").unlink()
    mcap = next(long_bag.glob("*.mcap"))
    data = mcap.read_bytes()
    last = _chunk_starts(data)[-1]
    assert last > 8, "the bag needs two chunks"
    mcap.write_bytes(data[: last + 1000])
    proc, _ = _report(long_bag, tmp_path / "rep")
    assert proc.returncode == 0, proc.stderr
    steps = int(proc.stdout.split("steps", 1)[1].split()[0])
    assert 0 < steps < LONG_STEPS, proc.stdout
    assert (tmp_path / "rep" / "summary.md").is_file()


def test_control_bytes_of_a_path_are_escaped_on_stdout(bag: Path, tmp_path: Path) -> None:
    out = tmp_path / "rep\x1b[31m\x07"
    proc = subprocess.run([str(ROOT / "edt"), "report", str(bag), "--out", str(out)], capture_output=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert not any(b < 0x20 and b != 0x0A for b in proc.stdout), proc.stdout
    assert b"rep\\x1b[31m\\x07/summary.md" in proc.stdout
    assert (out / "summary.md").is_file()
