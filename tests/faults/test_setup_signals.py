"""A signal during ``ros2_ws/setup.sh`` stops it and never costs the venv.

Every ``./edt`` command runs the set-up first. It used to decide that the venv was broken when a
probe of the venv's Python failed, and deleted it; a Ctrl-C during that Python's start-up makes it
exit 1, so a Ctrl-C could delete the venv. These tests run a copy of ``setup.sh`` in a throw-away
tree (never against the workspace's venv) whose venv is a fake: its ``bin/python`` stands for an
interpreter that is slow to start and exits 1 when a signal reaches it, as Python does. The
signal goes to the copy's whole process group, as a terminal's Ctrl-C or hang-up would send it,
once the fake interpreter runs (its pid file appears).
"""

import os
import shutil
import signal
import subprocess
from pathlib import Path

import process_tree
import pytest
from support.polling import wait_for

ROOT = Path(__file__).resolve().parents[2]

FAKE_PYTHON = """#!/usr/bin/env bash
# The venv's interpreter, starting up: a signal makes it exit 1 (Python: init_import_site)
[ -n "${FAKE_PYTHON_EXIT:-}" ] && exit "$FAKE_PYTHON_EXIT"
trap 'exit 1' INT TERM HUP
echo $$ > "$(dirname "$0")/../probe.pid"
while :; do sleep 0.05; done
"""


def fake_workspace(tmp: Path) -> Path:
    """A copy of setup.sh in ``tmp`` and a fake venv of Python 3.11 next to it; returns the venv."""
    ws = tmp / "ros2_ws"
    venv = ws / ".venv"
    (venv / "bin").mkdir(parents=True)
    (venv / "lib/python3.11/site-packages/pip").mkdir(parents=True)
    (venv / "lib/python3.11/site-packages/pip/__init__.py").write_text("")
    shutil.copy(ROOT / "ros2_ws/setup.sh", ws / "setup.sh")
    (tmp / "requirements.txt").write_text("numpy\n")
    (venv / "pyvenv.cfg").write_text("home = /usr/bin\nversion = 3.11.7\n")
    python = venv / "bin/python"
    python.write_text(FAKE_PYTHON)
    python.chmod(0o755)
    (venv / "keep.me").write_text("what the set-up cannot rebuild offline\n")
    return venv


def intact(venv: Path) -> bool:
    return all((venv / name).is_file() for name in ("keep.me", "pyvenv.cfg", "bin/python"))


def start_setup(tmp: Path, **env: str) -> subprocess.Popen:
    return subprocess.Popen(["bash", str(tmp / "ros2_ws/setup.sh"), "--python-only"], cwd=tmp,
                            env=dict(os.environ, **env), start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP],
                         ids=lambda s: signal.Signals(s).name)
def test_a_signal_during_setup_stops_it_and_keeps_the_venv(tmp_path: Path, signum: int) -> None:
    venv = fake_workspace(tmp_path)
    proc = start_setup(tmp_path)
    try:
        wait_for(lambda: (venv / "probe.pid").exists() or proc.poll() is not None, 60.0,
                 "the venv's Python to start")
        assert proc.poll() is None, f"setup.sh ended before its probe: {proc.stderr.read()}"
        os.killpg(proc.pid, signum)
        _, stderr = proc.communicate(timeout=30.0)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    case = signal.Signals(signum).name
    assert proc.returncode == 128 + signum, f"{case}: exit {proc.returncode}: {stderr}"
    assert intact(venv), f"{case}: the venv was touched: {sorted(p.name for p in venv.iterdir())}"
    # each got the signal too; the probe's ends a moment after the script (nobody waits for it)
    wait_for(lambda: process_tree.in_session(proc.pid) == [], 10.0, f"{case}: the set-up's processes to end")


def test_a_failing_probe_of_the_venv_does_not_delete_it(tmp_path: Path) -> None:
    """The venv's Python fails (exit 1) with no signal: the set-up stops, the venv stays."""
    venv = fake_workspace(tmp_path)
    proc = start_setup(tmp_path, FAKE_PYTHON_EXIT="1")
    _, stderr = proc.communicate(timeout=60.0)
    assert proc.returncode != 0, stderr
    assert intact(venv), sorted(p.name for p in venv.iterdir())
    assert "creating venv" not in stderr and "recreating venv" not in stderr, stderr
