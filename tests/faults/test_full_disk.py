"""A full disk under the outputs: one line naming the output, a non-zero exit, no traceback.

Each command runs in a private mount namespace (``unshare --mount``, as root) over a 16 KiB
tmpfs that a file fills to the last byte, so that every write into it fails with ENOSPC."""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FULL = "/tmp/edt_full_disk"


def _on_a_full_disk(args: list[str]) -> subprocess.CompletedProcess:
    command = " ".join(f"'{a}'" for a in [sys.executable, "-m", "edt_tools", *args])
    script = (f"mkdir -p {FULL} && mount -t tmpfs -o size=16k tmpfs {FULL} && "
              f"(dd if=/dev/zero of={FULL}/filler bs=1k count=64 2>/dev/null; true) && "
              f"mkdir -p {FULL}/d 2>/dev/null; exec {command}")
    return subprocess.run(["unshare", "--mount", "sh", "-c", script], cwd=ROOT, capture_output=True,
                          text=True, timeout=600)


@pytest.mark.parametrize("case, args, names", [
    ("simulate --json", ["simulate", "--scenario", "orbit_raising", "--segments", "1",
                         "--json", f"{FULL}/result.json"], "--json"),
    ("campaign --out", ["campaign", "--config", "src/edt_tools/edt_tools/inputs/scenarios/"
                        "orbit_raising_realistic_campaign.yaml", "--runs", "1", "--workers", "1",
                        "--out", f"{FULL}/campaign"], "--out"),
])
def test_a_full_disk_is_one_line(case: str, args: list[str], names: str) -> None:
    proc = _on_a_full_disk(args)
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert proc.returncode not in (0, None), (case, proc.returncode, proc.stderr[-2000:])
    assert "Traceback" not in proc.stderr, (case, proc.stderr[-3000:])
    assert len(lines) == 1, (case, lines)
    assert names in lines[0] and "edt " in lines[0], (case, lines)
