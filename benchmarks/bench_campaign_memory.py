"""A campaign worker's resident memory over a campaign: is it flat?

The runs of a shipped campaign scenario are flown on a LocalCluster of ``--workers`` processes
(one thread each, as ``edt campaign`` runs them), a window of two runs per worker in flight. Each
time a run comes back, every worker's resident set (``VmRSS``) and its peak so far (``VmHWM``)
are read from ``/proc/<pid>/status`` of the worker process. Printed: per worker, the RSS after its
first, middle and last runs, the peak, and the least-squares slope of RSS against the runs it
has flown over the campaign's second half (MB per 100 runs; flat memory is a slope near 0 and a
last RSS near the middle one). ``--csv FILE`` writes every sample.

Run: ``python benchmarks/bench_campaign_memory.py [--scenario NAME] [--runs N] [--workers W]
[--control-period S] [--seed S] [--csv FILE]``.
"""

import argparse
import csv
import itertools
import logging
import os
import sys
import time

import numpy as np
from bench_campaign import load_average
from dask.distributed import Client, as_completed
from edt_tools.campaign.cluster import local_cluster
from edt_tools.campaign.flying import RUNS_IN_FLIGHT_PER_WORKER
from edt_tools.campaign.run import run_row
from edt_tools.inputs.scenario import load_scenario_data

MB = 1024.0 * 1024.0


def status_bytes(pid: int) -> tuple[float, float]:
    """(VmRSS, VmHWM) of process ``pid`` [bytes]."""
    values = {}
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            key, _, rest = line.partition(":")
            if key in ("VmRSS", "VmHWM"):
                values[key] = float(rest.split()[0]) * 1024.0
    return values["VmRSS"], values["VmHWM"]


def slope_mb_per_100(runs: list[int], rss: list[float]) -> float:
    """Least-squares slope of RSS over the second half of a worker's runs [MB per 100 runs]."""
    half = len(runs) // 2
    x, y = np.asarray(runs[half:], dtype=float), np.asarray(rss[half:], dtype=float) / MB
    if len(x) < 2 or np.ptp(x) == 0:
        return float("nan")
    return float(np.polyfit(x, y, 1)[0] * 100.0)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenario", default="landsat_realistic_campaign")
    parser.add_argument("--runs", type=int, default=200)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--control-period", type=float, default=10.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--csv", default=None)
    args = parser.parse_args()
    data, _ = load_scenario_data(name=args.scenario)
    cluster = local_cluster(args.workers, dashboard_address=None, silence_logs=logging.CRITICAL)
    samples = []  # (run index finished, wall s, worker pid, runs flown by that worker, rss, hwm)
    flown: dict[str, int] = {}
    t0 = time.perf_counter()
    with cluster, Client(cluster) as client:
        pids = client.run(os.getpid)
        for address, pid in pids.items():
            rss, hwm = status_bytes(pid)
            flown[address] = 0
            samples.append((-1, 0.0, pid, 0, rss, hwm))
        window = args.workers * RUNS_IN_FLIGHT_PER_WORKER
        queue = iter(range(args.runs))

        def submit(run: int):
            return client.submit(run_row, data, args.scenario, args.seed, run, args.control_period,
                                 key=f"mem-{run}", pure=False)

        futures = as_completed([submit(run) for run in itertools.islice(queue, window)],
                               with_results=False)
        failed = 0
        for done, future in enumerate(futures):
            who = client.who_has([future])[future.key]
            row = future.result()
            failed += bool(row["error"])
            for address in who:
                flown[address] = flown.get(address, 0) + 1
            for address, pid in pids.items():
                rss, hwm = status_bytes(pid)
                samples.append((done, time.perf_counter() - t0, pid, flown.get(address, 0), rss, hwm))
            future.release()
            following = next(queue, None)
            if following is not None:
                futures.add(submit(following))
            print(f"run {row['run']:4d} done ({done + 1}/{args.runs}, {time.perf_counter() - t0:7.1f} s): "
                  + "  ".join(f"pid {pid} RSS {status_bytes(pid)[0] / MB:6.1f} MB" for pid in pids.values()),
                  flush=True)
    wall = time.perf_counter() - t0
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["finished", "wall_s", "pid", "worker_runs", "rss_bytes", "hwm_bytes"])
            writer.writerows(samples)
    print(f"\n{args.scenario}, {args.runs} runs, {args.workers} workers, control period "
          f"{args.control_period:g} s, seed {args.seed}: {wall:.0f} s wall, {failed} failed runs, "
          f"load average {load_average()}")
    print("| worker pid | runs | RSS before | after 1st run | at mid | last | peak (VmHWM) "
          "| slope, 2nd half |")
    print("|---|---|---|---|---|---|---|---|")
    for pid in pids.values():
        mine = [s for s in samples if s[2] == pid]
        by_run: dict[int, float] = {}
        for s in mine:
            by_run[s[3]] = s[4]  # the RSS once the worker had flown that many runs (latest sample)
        runs = sorted(k for k in by_run if k > 0)
        if not runs:
            print(f"| {pid} | 0 | | | | | | |")
            continue
        rss = [by_run[k] for k in runs]
        peak = max(s[5] for s in mine)
        print(f"| {pid} | {runs[-1]} | {mine[0][4] / MB:.1f} MB | {rss[0] / MB:.1f} MB | "
              f"{rss[len(rss) // 2] / MB:.1f} MB | {rss[-1] / MB:.1f} MB | {peak / MB:.1f} MB | "
              f"{slope_mb_per_100(runs, rss):+.1f} MB/100 runs |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
