"""``ros2_ws/setup.sh`` takes the short way only when none of its inputs changed.

Every ``./edt`` command runs the set-up first; a complete run leaves a stamp, and a later run whose
inputs are all there and none newer than the stamp ends at once. These tests run a copy of
``setup.sh`` in a throw-away tree (never the workspace's own venv) with a fake venv whose Python
runs the real interpreter for the set-up's probes and logs every call, a ``pip`` that only logs,
and a ``colcon`` that only logs and writes ``install/setup.bash``: what the set-up ran is read
from that log.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SHORT = "[setup.sh] up to date"

FAKE_PYTHON = """#!/usr/bin/env bash
# The venv's interpreter: logs its call; pip only logs (and a pip install of uv leaves a uv that
# only logs); the probes (-c) run the real interpreter
bin="$(dirname "$0")"
echo "python $*" >> "$bin/../../calls.log"
if [ "${1:-}" = -m ] && [ "${2:-}" = pip ]; then
  [ -n "${EDIT_DURING_PIP:-}" ] && echo "# edited during the install" >> "$EDIT_DURING_PIP"
  if [ "${*: -1}" = uv ]; then
    printf '#!/usr/bin/env bash\\necho "uv $*" >> "%s/../../calls.log"\\n' "$bin" > "$bin/uv"
    chmod +x "$bin/uv"
  fi
  exit 0
fi
exec REAL_PYTHON "$@"
"""
FAKE_COLCON = """#!/usr/bin/env bash
echo "colcon $*" >> "$(dirname "$0")/../../calls.log"
mkdir -p install && echo '# fake' > install/setup.bash
"""


def fake_tree(tmp: Path) -> Path:
    """setup.sh in ``tmp/ros2_ws`` beside a fake venv, requirements.txt and a src/ of two packages
    (one with messages); returns ``tmp``."""
    ws = tmp / "ros2_ws"
    venv = ws / ".venv"
    (venv / "bin").mkdir(parents=True)
    (venv / "lib/python3.11/site-packages/pip").mkdir(parents=True)
    (venv / "lib/python3.11/site-packages/pip/__init__.py").write_text("")
    (venv / "pyvenv.cfg").write_text("home = /usr/bin\nversion = 3.11.7\n")
    for name, text in (("python", FAKE_PYTHON.replace("REAL_PYTHON", sys.base_prefix + "/bin/python3.11")),
                       ("colcon", FAKE_COLCON)):
        (venv / "bin" / name).write_text(text)
        (venv / "bin" / name).chmod(0o755)
    shutil.copy(ROOT / "ros2_ws/setup.sh", ws / "setup.sh")
    (tmp / "requirements.txt").write_text("numpy\n")
    for package in ("edt_msgs", "edt_core"):
        (tmp / "src" / package / "resource").mkdir(parents=True)
        (tmp / "src" / package / "package.xml").write_text(f"<package><name>{package}</name></package>\n")
    (tmp / "src/edt_msgs/msg").mkdir()
    (tmp / "src/edt_msgs/msg/Step.msg").write_text("uint64 step  # [-]\n")
    (tmp / "src/edt_core/edt_core/physics").mkdir(parents=True)
    (tmp / "src/edt_core/edt_core/physics/plant.py").write_text("X = 1\n")
    return tmp


def run_setup(tree: Path, *args: str, **env_extra: str) -> tuple[str, list[str]]:
    """Run the copy; its stderr and the calls it made (python, pip, colcon) in this run."""
    log = tree / "ros2_ws/calls.log"
    before = log.read_text().splitlines() if log.exists() else []
    env = dict(os.environ, PYTHON=sys.base_prefix + "/bin/python3.11", **env_extra)
    proc = subprocess.run(["bash", str(tree / "ros2_ws/setup.sh"), *args], cwd=tree, capture_output=True,
                          text=True, timeout=120, env=env)
    assert proc.returncode == 0, proc.stderr
    after = log.read_text().splitlines() if log.exists() else []
    return proc.stderr, after[len(before):]


def pip_runs(calls: list[str]) -> int:
    """The installs of the requirements (uv's; pip's only if uv failed)."""
    return sum(call.startswith("uv pip install") for call in calls)


@pytest.fixture()
def tree(tmp_path: Path) -> Path:
    return fake_tree(tmp_path)


def test_a_python_only_run_after_a_complete_one_takes_the_short_way_and_starts_no_python(tree: Path) -> None:
    """The stamp is the end of the run that installed: what it installed is older."""
    stderr, calls = run_setup(tree, "--python-only")
    assert pip_runs(calls) == 1 and SHORT not in stderr, (stderr, calls)
    stderr, calls = run_setup(tree, "--python-only")
    assert SHORT in stderr and calls == [], (stderr, calls)
    stderr, calls = run_setup(tree, "--python-only", "--force")
    assert SHORT not in stderr and pip_runs(calls) == 1, (stderr, calls)


def test_a_source_edited_while_the_set_up_runs_is_checked_by_the_next_run(tree: Path) -> None:
    """The requirements change while pip installs (after their key was taken): that run's stamp
    is its start, so the next run checks again and installs the edited requirements."""
    run_setup(tree, "--python-only", EDIT_DURING_PIP=str(tree / "requirements.txt"))
    stderr, calls = run_setup(tree, "--python-only")
    assert SHORT not in stderr and pip_runs(calls) == 1, (stderr, calls)
    stderr, calls = run_setup(tree, "--python-only")
    assert SHORT in stderr and calls == [], (stderr, calls)


PYTHON_CHANGES = ("requirements edited", "setup.sh edited", "a package installed", "pip stamp gone",
                  "venv recreated")


def change_python_input(tree: Path, change: str) -> None:
    venv = tree / "ros2_ws/.venv"
    if change == "requirements edited":
        (tree / "requirements.txt").write_text("numpy\nscipy\n")
    elif change == "setup.sh edited":
        with open(tree / "ros2_ws/setup.sh", "a") as f:
            f.write("# an edit\n")
    elif change == "a package installed":
        (venv / "lib/python3.11/site-packages/newpkg-1.0.dist-info").mkdir()
    elif change == "pip stamp gone":
        (venv / ".edt-pip-stamp").unlink()
    else:
        (venv / "pyvenv.cfg").write_text("home = /usr/bin\nversion = 3.11.8\n")


def test_a_changed_input_takes_the_whole_way_once(tree: Path) -> None:
    """Each change in turn: the next run checks everything (and installs only if the
    requirements' key changed), the one after takes the short way again."""
    run_setup(tree, "--python-only")
    for change in PYTHON_CHANGES:
        change_python_input(tree, change)
        stderr, calls = run_setup(tree, "--python-only")
        assert SHORT not in stderr and calls, f"{change}: {stderr} {calls}"
        installs = change in ("requirements edited", "pip stamp gone")
        assert pip_runs(calls) == installs, f"{change}: {calls}"
        stderr, calls = run_setup(tree, "--python-only")
        assert SHORT in stderr and calls == [], f"{change}: then the short way again: {stderr} {calls}"


BUILD_CHANGES = ("message edited", "package.xml edited", "config file added", "build gone")


def change_build_input(tree: Path, change: str) -> None:
    if change == "message edited":
        (tree / "src/edt_msgs/msg/Step.msg").write_text("uint64 step  # [-]\nfloat64 t_s  # [s]\n")
    elif change == "package.xml edited":
        (tree / "src/edt_core/package.xml").write_text("<package><name>edt_core</name><v/></package>\n")
    elif change == "config file added":
        (tree / "src/edt_core/config").mkdir()
        (tree / "src/edt_core/config/plant.yaml").write_text("a: 1\n")
    else:
        shutil.rmtree(tree / "ros2_ws/install")


def test_the_whole_set_up_rebuilds_on_a_build_input_and_only_then(tree: Path) -> None:
    """A message, a package's build file or a new data file is an input of the colcon build (each
    in turn rebuilds once); a Python source is not (symlink-installed): the short way stays."""
    _, calls = run_setup(tree)
    assert sum(c.startswith("colcon") for c in calls) == 1, calls
    stderr, calls = run_setup(tree)
    assert SHORT in stderr and calls == [], (stderr, calls)
    (tree / "src/edt_core/edt_core/physics/plant.py").write_text("X = 2\n")
    stderr, calls = run_setup(tree)
    assert SHORT in stderr and calls == [], f"a Python source edited: {stderr} {calls}"
    for change in BUILD_CHANGES:
        change_build_input(tree, change)
        stderr, calls = run_setup(tree)
        assert SHORT not in stderr and sum(c.startswith("colcon") for c in calls) == 1, \
            f"{change}: {stderr} {calls}"
        stderr, calls = run_setup(tree)
        assert SHORT in stderr and calls == [], f"{change}: then the short way again: {stderr} {calls}"
