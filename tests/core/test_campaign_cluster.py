"""``edt campaign`` end to end on a Dask LocalCluster (loopback): a small campaign, the same rows on
1 worker and on 2, resume after SIGKILL with no run lost or repeated, bad input kept to one line.

Each campaign is the real command in a subprocess (its own process group, so a SIGKILL ends the
client and its workers together, and the test checks that none is left)."""

import json
import os
import signal
import subprocess
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from campaign_case import case, edt_command, group_alive, part_count, rows, run_edt, write_case

RUNS = 10
SEED = 5
DEADLINE_S = 240.0


@pytest.fixture(scope="module")
def two_workers(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, dict]:
    """(the config, the folder, the JSON) of a 10-run campaign on 2 workers."""
    folder = tmp_path_factory.mktemp("campaign")
    config = write_case(folder)
    out = folder / "two"
    proc = run_edt("campaign", "--config", str(config), "--runs", str(RUNS), "--seed", str(SEED),
                   "--workers", "2", "--out", str(out), "--json", str(folder / "two.json"))
    assert proc.returncode == 0, proc.stderr
    return config, out, json.loads((folder / "two.json").read_text())


def test_a_small_campaign_writes_rows_report_plots_and_json(two_workers) -> None:
    _config, out, data = two_workers
    table = rows(out)
    assert [row["run"] for row in table] == list(range(RUNS))
    assert all(row["seed"] == SEED and row["error"] == "" and row["converged"] for row in table)
    assert sorted(p.name for p in (out / "parts").iterdir()) == [f"run_{k:06d}.parquet" for k in range(RUNS)]
    for name in ("summary.md", "errors.png", "tof.png"):
        assert (out / name).stat().st_size > 0, name
    assert {"scenario", "runs", "succeeded", "success_rate", "success_ci95", "tof_h", "error_true", "workers",
            "wall_s", "runs_per_s", "out"} <= set(data)
    assert data["runs"] == RUNS and data["workers"] == 2 and data["out"] == str(out)
    assert data["succeeded"] == sum(row["succeeded"] for row in table)
    assert set(data["error_true"]) == {"a_km", "e", "i_deg"}  # argp and raan are free
    assert set(data["tof_h"]) == {"p50", "p95", "p99", "max"}
    lo, hi = data["success_ci95"]
    assert 0.0 <= lo <= data["success_rate"] <= hi <= 1.0


def test_one_worker_gives_the_same_rows_as_two(two_workers, tmp_path: Path) -> None:
    config, out, _ = two_workers
    proc = run_edt("campaign", "--config", str(config), "--runs", str(RUNS), "--seed", str(SEED),
                   "--workers", "1", "--out", str(tmp_path / "one"), "--json", "-")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["workers"] == 1
    assert rows(tmp_path / "one") == rows(out)




def _wait_for(predicate, what: str, deadline_s: float = DEADLINE_S) -> None:
    deadline = time.monotonic() + deadline_s
    while not predicate():
        assert time.monotonic() < deadline, what
        time.sleep(0.05)


def test_resume_after_sigkill_loses_and_repeats_no_run(two_workers, tmp_path: Path) -> None:
    config, out, _ = two_workers
    resumed = tmp_path / "resumed"
    runs = RUNS + 6
    argv = ["campaign", "--config", str(config), "--runs", str(runs), "--seed", str(SEED), "--workers", "1",
            "--out", str(resumed)]
    proc = subprocess.Popen(edt_command(*argv), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        _wait_for(lambda: part_count(resumed) >= 3 or proc.poll() is not None, "no 3 finished runs")
        assert proc.poll() is None, "the campaign ended before it was killed"
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    _wait_for(lambda: not group_alive(proc.pid), "a worker outlived the SIGKILL", 30.0)
    killed = {int(p.stem[4:]) for p in (resumed / "parts").glob("run_*.parquet")}
    assert 3 <= len(killed) < runs
    for part in (resumed / "parts").glob("run_*.parquet"):
        assert pq.read_table(part).num_rows == 1, part  # every part on disk is whole
    before = {k: (resumed / "parts" / f"run_{k:06d}.parquet").stat().st_mtime_ns for k in killed}
    done = run_edt(*argv, "--json", "-")
    assert done.returncode == 0, done.stderr
    table = rows(resumed)
    assert [row["run"] for row in table] == list(range(runs))
    assert table[:RUNS] == rows(out)
    assert {k: (resumed / "parts" / f"run_{k:06d}.parquet").stat().st_mtime_ns for k in killed} == before
    assert json.loads(done.stdout)["runs"] == runs


BAD_ARGS = [  # (case id, arguments after --config FILE, the field the one-line error names)
    ("runs 0", ["--runs", "0"], "--runs"),
    ("negative seed", ["--seed", "-1"], "--seed"),
    ("workers 0", ["--workers", "0"], "--workers"),
    ("unreachable scheduler", ["--scheduler", "tcp://127.0.0.1:9"], "--scheduler"),
    ("workers above the cores", ["--workers", "200"], "--workers: at most"),
    ("ucx scheduler", ["--scheduler", "ucx://127.0.0.1:9"], "--scheduler: must be tcp://HOST:PORT or tls://"),
    ("tls scheduler, no credentials", ["--scheduler", "tls://127.0.0.1:9"], "--scheduler: tls:// needs"),
    ("dashboard off loopback", ["--dashboard", "0.0.0.0:8787"], "--dashboard: must be on loopback"),
    ("empty out", ["--out", ""], "--out: empty path"),
]


@pytest.mark.parametrize("extra, field", [c[1:] for c in BAD_ARGS], ids=[c[0] for c in BAD_ARGS])
def test_bad_arguments_one_line_exit_2_and_nothing_created(tmp_path: Path, extra: list[str],
                                                            field: str) -> None:
    config = write_case(tmp_path)
    proc = run_edt("campaign", "--config", str(config), "--out", str(tmp_path / "out"), *extra)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1 and field in proc.stderr, proc.stderr
    assert not (tmp_path / "out").exists()


BAD_FILES = [  # (case id, scenario mapping, the field)
    ("unknown key", case(dispersions={"spread": 1}), "dispersions.spread"),
    ("negative sigma", case(dispersions={"initial": {"e": -1e-4}}), "dispersions.initial.e"),
    ("no dispersions", case(dispersions=None), "dispersions"),
]


@pytest.mark.parametrize("data, field", [c[1:] for c in BAD_FILES], ids=[c[0] for c in BAD_FILES])
def test_bad_files_one_line_exit_2(tmp_path: Path, data: dict, field: str) -> None:
    if data["dispersions"] is None:
        data.pop("dispersions")
    config = write_case(tmp_path, data)
    proc = run_edt("campaign", "--config", str(config), "--out", str(tmp_path / "out"))
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1 and f"{field}:" in proc.stderr, proc.stderr
    assert not (tmp_path / "out").exists()


def test_a_refused_rerun_keeps_the_finished_runs(two_workers, tmp_path: Path) -> None:
    """Another seed into a folder holding a campaign, or an unreachable scheduler: exit 2, parts kept."""
    config, out, _ = two_workers
    before = sorted((p.name, p.stat().st_mtime_ns) for p in (out / "parts").iterdir())
    refused = ((["--seed", str(SEED + 1)], "--out"),  # runs to fly: the scheduler is needed
               (["--seed", str(SEED), "--scheduler", "tcp://127.0.0.1:9"], "--scheduler"))
    for extra, field in refused:
        proc = run_edt("campaign", "--config", str(config), "--runs", str(RUNS + 2), "--out", str(out),
                       *extra)
        assert proc.returncode == 2, (extra, proc.stderr)
        assert proc.stderr.count("\n") == 1 and field in proc.stderr, (extra, proc.stderr)
    assert sorted((p.name, p.stat().st_mtime_ns) for p in (out / "parts").iterdir()) == before


def test_the_campaigns_workers_run_no_statistical_profiler() -> None:
    """The embedded cluster's workers keep no call-tree history (their memory stays the runs')."""
    from edt_tools.campaign.cluster import close_client, open_client

    def profiling(dask_worker) -> tuple[bool, int]:
        return "profile" in dask_worker.periodic_callbacks, len(dask_worker.profile_history)

    client, count = open_client(None, 1)
    try:
        assert count == 1
        assert list(client.run(profiling).values()) == [(False, 0)]
    finally:
        close_client(client)
