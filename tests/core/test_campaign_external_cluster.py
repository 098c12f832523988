"""``edt campaign --scheduler`` on a cluster started apart from edt, as a user starts one on a
workstation or a Slurm allocation: ``dask scheduler`` and two ``dask worker`` processes on
loopback, each its own process group. The rows equal those of the embedded ``LocalCluster`` with
the same seed; a worker killed (with its nanny) while the scheduler has given it a run loses no
run: the scheduler gives that run to the other worker, and the store holds every run once.

The reference is a different cluster of the same code: the embedded LocalCluster (TLS, its own
worker processes), so equal rows mean the flight does not depend on where it ran."""

import json
import os
import subprocess
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from campaign_case import edt_command, part_count, rows, run_edt, write_case
from dask_probe import ask
from dask_processes import DaskProcesses

RUNS = 8
SEED = 29
CONTROL = ["--control-period", "10"]
"""The sampled controller: a run lasts long enough to be in flight on a worker when it is killed."""
DEADLINE_S = 300.0
LEFT = ("handle-worker-cleanup", "worker-send-comm-fail", "remove-worker")
"""The scheduler's stimuli of a worker that left (its comm closed): a run it held goes back."""


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[dict]]:
    """(the config, the rows) of the campaign on a 2-worker LocalCluster."""
    folder = tmp_path_factory.mktemp("local")
    config = write_case(folder)
    proc = run_edt("campaign", "--config", str(config), "--runs", str(RUNS), "--seed", str(SEED), *CONTROL,
                   "--workers", "2", "--out", str(folder / "out"), timeout_s=DEADLINE_S)
    assert proc.returncode == 0, proc.stderr
    return config, rows(folder / "out")


def _two_workers(dask: DaskProcesses) -> dict[int, subprocess.Popen]:
    """Two ``dask worker`` processes, registered: {worker pid: its process (the nanny)}."""
    started = [dask.start_worker(log=f"worker{k}.log") for k in range(2)]
    pids = ask(dask.address, "workers", "2")
    assert len(pids) == 2, pids

    return {pid: next(p for p in started if os.getpgid(pid) == p.pid) for pid in pids.values()}


def _campaign(config: Path, address: str, out: Path) -> list[str]:
    return edt_command("campaign", "--config", str(config), "--runs", str(RUNS), "--seed", str(SEED),
                       *CONTROL, "--scheduler", address, "--out", str(out), "--json", "-")


def _stored_once(out: Path) -> None:
    parts = sorted(p.name for p in (out / "parts").iterdir())
    assert parts == [f"run_{k:06d}.parquet" for k in range(RUNS)], parts
    assert all(pq.read_table(out / "parts" / name).num_rows == 1 for name in parts)
    assert [row["run"] for row in rows(out)] == list(range(RUNS))


def test_an_existing_cluster_flies_the_rows_of_the_local_cluster(reference, tmp_path: Path) -> None:
    config, expected = reference
    out = tmp_path / "out"
    with DaskProcesses(tmp_path, workers=0) as dask:
        _two_workers(dask)
        proc = subprocess.run(_campaign(config, dask.address, out), capture_output=True, text=True,
                              timeout=DEADLINE_S)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["workers"] == 2
    _stored_once(out)
    assert rows(out) == expected


def _wait_for_a_run_on_a_worker(address: str, proc: subprocess.Popen, out: Path) -> tuple[int, list[str]]:
    """(a worker's pid, the run keys it holds) once a worker holds a run and another run is left."""

    deadline = time.monotonic() + DEADLINE_S
    while True:
        assert proc.poll() is None, "the campaign ended before a worker was killed"
        assert time.monotonic() < deadline, "no worker was given a run"
        held = {int(pid): keys for pid, keys in ask(address, "processing").items() if keys}
        if held and part_count(out) < RUNS - 1:
            pid = min(held)
            return pid, held[pid]


def test_a_worker_killed_mid_campaign_loses_no_run(reference, tmp_path: Path) -> None:
    config, expected = reference
    out = tmp_path / "out"
    with DaskProcesses(tmp_path, workers=0) as dask:
        workers = _two_workers(dask)
        proc = subprocess.Popen(_campaign(config, dask.address, out), stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
        try:
            pid, keys = _wait_for_a_run_on_a_worker(dask.address, proc, out)
            dask.kill_group(workers[pid])
            stdout, stderr = proc.communicate(timeout=DEADLINE_S)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait(timeout=30)
        stories = {key: ask(dask.address, "story", key) for key in keys}
    assert proc.returncode == 0, stderr
    _stored_once(out)
    assert rows(out) == expected
    # the killed worker's runs were taken from it when it left and flown to the end elsewhere
    lost = [key for key, story in stories.items()
            if any(start == "processing" and stimulus.startswith(LEFT) for start, _, stimulus in story)]
    assert lost, stories
    assert all(story[-1][1] in ("memory", "forgotten", "released") for story in stories.values()), stories
    assert json.loads(stdout)["runs"] == RUNS
