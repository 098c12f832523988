"""A campaign stores a run only when it flew: a lost scheduler leaves runs unfinished (exit 1, one
line) and a rerun flies them to the rows of an uninterrupted campaign; parts that do not read
back or belong elsewhere are moved aside and flown again; one campaign per ``--out``; a
campaign whose every run failed exits 1 and says why. Each case is the real command."""

import json
import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from campaign_case import case, edt_command, rows, run_edt, write_case
from dask_processes import DaskProcesses

RUNS = 6
SEED = 11
DEADLINE_S = 240.0


def _parts(out: Path) -> list[Path]:
    return sorted((out / "parts").glob("run_*.parquet")) if (out / "parts").is_dir() else []


def _wait_for(predicate, what: str, deadline_s: float = DEADLINE_S) -> None:
    deadline = time.monotonic() + deadline_s
    while not predicate():
        assert time.monotonic() < deadline, what
        time.sleep(0.05)


def _one_line(proc: subprocess.CompletedProcess, *words: str) -> None:
    lines = [line for line in proc.stderr.splitlines() if not line.startswith(("campaign: ", "[setup.sh]"))]
    assert len(lines) == 1, proc.stderr
    assert all(w in lines[0] for w in words), proc.stderr
    assert "Traceback" not in proc.stderr, proc.stderr


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """(the config, the folder) of an uninterrupted campaign of RUNS runs on one local worker."""
    folder = tmp_path_factory.mktemp("reference")
    config = write_case(folder)
    out = folder / "whole"
    proc = run_edt("campaign", "--config", str(config), "--runs", str(RUNS), "--seed", str(SEED),
                   "--workers", "1", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    return config, out


def test_a_killed_scheduler_leaves_runs_unfinished_and_the_rerun_flies_them(reference,
                                                                            tmp_path: Path) -> None:
    config, whole = reference
    out = tmp_path / "out"
    with DaskProcesses(tmp_path) as dask:
        argv = ["campaign", "--config", str(config), "--runs", str(RUNS), "--seed", str(SEED),
                "--scheduler", dask.address, "--out", str(out)]
        proc = subprocess.Popen(edt_command(*argv), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        _wait_for(lambda: len(_parts(out)) >= 2 or proc.poll() is not None, "no 2 finished runs")
        assert proc.poll() is None, "the campaign ended before its scheduler was killed"
        dask.kill_scheduler()
        stdout, stderr = proc.communicate(timeout=120)
    done = subprocess.CompletedProcess(argv, proc.returncode, stdout, stderr)
    assert done.returncode == 1, stderr
    _one_line(done, "runs unfinished", "the same command flies them")
    stored = _parts(out)
    assert 2 <= len(stored) < RUNS
    assert all(pq.read_table(p).column("error")[0].as_py() == "" for p in stored)  # none stored as failed
    assert not (out / "runs.parquet").exists()
    with DaskProcesses(tmp_path) as dask:
        rerun = run_edt("campaign", "--config", str(config), "--runs", str(RUNS), "--seed", str(SEED),
                        "--scheduler", dask.address, "--out", str(out), "--json", "-")
    assert rerun.returncode == 0, rerun.stderr
    assert json.loads(rerun.stdout)["runs"] == RUNS
    assert rows(out) == rows(whole)


def test_a_scheduler_that_cannot_read_the_task_stores_nothing(reference, tmp_path: Path) -> None:
    config, _ = reference
    out = tmp_path / "out"
    with DaskProcesses(tmp_path, scheduler_has_project=False) as dask:
        proc = run_edt("campaign", "--config", str(config), "--runs", "3", "--seed", str(SEED),
                       "--scheduler", dask.address, "--out", str(out))
    assert proc.returncode == 1, proc.stderr
    _one_line(proc, "3 of 3 runs unfinished")
    assert _parts(out) == []


def _damage(parts: Path) -> None:
    """Each kind of bad entry, one run each."""
    cut = parts / "run_000000.parquet"
    cut.write_bytes(cut.read_bytes()[: cut.stat().st_size // 2])
    (parts / "run_000001.parquet").write_bytes(b"")
    (parts / "run_000002.parquet").write_bytes(os.urandom(4096))
    (parts / "run_000003.parquet").unlink()
    pq.write_table(pa.table({"run": [3], "tof_h": ["long"]}), parts / "run_000003.parquet")
    (parts / "run_000004.parquet").unlink()
    (parts / "run_000004.parquet").mkdir()
    shutil.copy(parts / "run_000005.parquet", parts / "run_abc.parquet")


def test_damaged_and_foreign_parts_are_set_aside_and_flown_again(reference, tmp_path: Path) -> None:
    config, whole = reference
    out = tmp_path / "out"
    shutil.copytree(whole, out)
    _damage(out / "parts")
    proc = run_edt("campaign", "--config", str(config), "--runs", str(RUNS), "--seed", str(SEED),
                   "--workers", "1", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    _one_line(proc, "6 entries", "set_aside", "does not read back", "another schema", "not a regular file",
              "not a part's name")
    assert sorted(p.name for p in (out / "set_aside").iterdir()) == [
        "run_000000.parquet", "run_000001.parquet", "run_000002.parquet", "run_000003.parquet",
        "run_000004.parquet", "run_abc.parquet"]
    assert rows(out) == rows(whole)


def test_parts_of_another_seed_are_not_taken_for_this_one(reference, tmp_path: Path) -> None:
    """With ``campaign.json`` gone, each part still says which seed it flew."""
    config, whole = reference
    out = tmp_path / "out"
    shutil.copytree(whole, out)
    (out / "campaign.json").unlink()
    other = SEED + 1000
    proc = run_edt("campaign", "--config", str(config), "--runs", "2", "--seed", str(other),
                   "--workers", "1", "--out", str(out), "--json", "-")
    assert proc.returncode == 0, proc.stderr
    _one_line(proc, f"{RUNS} entries", "another seed")
    assert [row["seed"] for row in rows(out)] == [other, other]
    assert all(f"--seed {other}" in w["command"] for w in json.loads(proc.stdout)["worst"])


def test_a_second_campaign_into_the_same_out_is_refused(reference, tmp_path: Path) -> None:
    config, _ = reference
    out = tmp_path / "out"
    argv = ["campaign", "--config", str(config), "--runs", "40", "--seed", str(SEED), "--workers", "1",
            "--out", str(out)]
    first = subprocess.Popen(edt_command(*argv), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                             start_new_session=True)
    try:
        _wait_for(lambda: (out / ".campaign.lock").exists() and (out / ".campaign.lock").read_text().strip()
                  or first.poll() is not None, "the first campaign took no lock")
        assert first.poll() is None
        second = run_edt(*argv)
    finally:
        os.killpg(first.pid, signal.SIGKILL)
        first.wait(timeout=30)
    assert second.returncode == 2, second.stderr
    _one_line(second, "--out", "in use by another campaign", f"pid {first.pid}")


def test_every_run_failed_exits_1_and_says_why(tmp_path: Path) -> None:
    """A 1e6 km sigma on a: each run's initial orbit is refused on its own (a flight's failure)."""
    data = case()
    data["dispersions"] = dict(data["dispersions"], initial={"a_km": 1.0e6})
    config = write_case(tmp_path, data)
    out = tmp_path / "out"
    proc = run_edt("campaign", "--config", str(config), "--runs", "2", "--seed", "3", "--workers", "1",
                   "--out", str(out))
    assert proc.returncode == 1, proc.stderr
    _one_line(proc, "every run failed", "2 of 2 runs failed", "initial.a_km")
    summary = (out / "summary.md").read_text()
    assert "2 of 2 runs failed" in summary and "initial.a_km" in summary
