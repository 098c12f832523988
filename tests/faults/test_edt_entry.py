"""``./edt`` started through a symbolic link, from another working directory, finds its workspace."""

import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_edt_through_a_symlink_runs(tmp_path: Path) -> None:
    link = tmp_path / "bin" / "edt"
    link.parent.mkdir()
    link.symlink_to(ROOT / "edt")
    proc = subprocess.run([str(link), "plan", "--scenario", "orbit_raising"], capture_output=True, text=True,
                          cwd=tmp_path, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "scenario orbit_raising: first current law" in proc.stdout
