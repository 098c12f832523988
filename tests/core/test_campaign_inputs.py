"""``edt campaign``'s outputs and interrupts: ``--out`` refused before any cluster starts when it
is not this campaign's place (a folder of something else, ``""``, a long name, a read-only place,
``parts`` a file, the ``--json`` file), a scenario's name never a path component, and a SIGINT to
the whole process group ends a campaign of the largest size within 5 s with one line."""

import os
import signal
import subprocess
import time
from pathlib import Path

import pytest
from campaign_case import case, edt_command, group_alive, part_count, run_edt, write_case

STOP_DEADLINE_S = 5.0
EDT = Path(__file__).resolve().parents[2] / "edt"


def _only_line(proc: subprocess.CompletedProcess) -> str:
    lines = [line for line in proc.stderr.splitlines() if not line.startswith(("campaign: ", "[setup.sh]"))]
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    return lines[0]


def test_a_folder_of_something_else_is_refused_and_kept(tmp_path: Path) -> None:
    config = write_case(tmp_path)
    folder = tmp_path / "notes"
    folder.mkdir()
    (folder / "summary.md").write_text("my notes\n")
    proc = run_edt("campaign", "--config", str(config), "--runs", "1", "--workers", "1", "--out", str(folder))
    assert proc.returncode == 2, proc.stderr
    assert "--out:" in _only_line(proc) and "holds no campaign" in proc.stderr
    assert (folder / "summary.md").read_text() == "my notes\n"
    assert sorted(p.name for p in folder.iterdir()) == ["summary.md"]


OUT_CASES = [  # (case id, --out relative to tmp (None: as given), the reason in the line)
    ("empty", "", "empty path"),
    ("long name", "x" * 300, "a file name of 300 bytes"),
    ("read-only place", "/proc/edt_campaign", "cannot write in /proc"),
    ("parts a file", "with_parts_file", "parts is not a directory"),
]


@pytest.mark.parametrize("out, reason", [c[1:] for c in OUT_CASES], ids=[c[0] for c in OUT_CASES])
def test_a_bad_out_is_refused_before_the_cluster_starts(tmp_path: Path, out: str, reason: str) -> None:
    config = write_case(tmp_path)
    if out == "with_parts_file":
        (tmp_path / out).mkdir()
        (tmp_path / out / "parts").write_text("")
    target = out if out in ("", "/proc/edt_campaign") else str(tmp_path / out)
    before = sorted(p.name for p in tmp_path.iterdir())
    t0 = time.monotonic()
    proc = subprocess.run([str(EDT), "campaign", "--config", str(config), "--runs", "1", "--out", target],
                          capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    line = _only_line(proc)
    assert "--out:" in line and reason in line, line
    assert sorted(p.name for p in tmp_path.iterdir()) == before
    assert time.monotonic() - t0 < 60.0


def test_json_into_the_out_folder_is_refused_before_flying(tmp_path: Path) -> None:
    config = write_case(tmp_path)
    out = tmp_path / "D"
    proc = run_edt("campaign", "--config", str(config), "--runs", "1", "--out", str(out), "--json", str(out))
    assert proc.returncode == 2, proc.stderr
    assert "--json:" in _only_line(proc) and "is the --out folder" in proc.stderr
    assert not out.exists()


def test_a_scenario_name_never_becomes_a_path(tmp_path: Path) -> None:
    work = tmp_path / "a" / "b"
    work.mkdir(parents=True)
    config = write_case(work, case(name="x/../../elsewhere"))
    proc = subprocess.run(edt_command("campaign", "--config", str(config), "--runs", "1", "--workers", "1"),
                          capture_output=True, text=True, timeout=240, cwd=work, env=dict(os.environ))
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a"]
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == ["b"]
    assert [p.name for p in (work / "out").iterdir()] == ["campaign_x_.._.._elsewhere"]
    assert (work / "out" / "campaign_x_.._.._elsewhere" / "summary.md").is_file()




def test_sigint_to_the_group_ends_the_largest_campaign_within_5_s(tmp_path: Path) -> None:
    config = write_case(tmp_path)
    out = tmp_path / "out"
    argv = ["campaign", "--config", str(config), "--runs", "100000", "--workers", "2", "--out", str(out)]
    proc = subprocess.Popen(edt_command(*argv),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 240.0
        while part_count(out) < 2:
            assert proc.poll() is None and time.monotonic() < deadline, "no 2 finished runs"
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGINT)
        t0 = time.monotonic()
        stdout, stderr = proc.communicate(timeout=60)
        wall = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 130, stderr
    line = _only_line(subprocess.CompletedProcess([], 130, stdout, stderr))
    assert "interrupted:" in line and "of 100000 runs stored" in line, line
    assert wall < STOP_DEADLINE_S, f"{wall:.1f} s to stop"
    deadline = time.monotonic() + 30.0
    while group_alive(proc.pid):
        assert time.monotonic() < deadline, "a worker outlived the campaign"
        time.sleep(0.05)
