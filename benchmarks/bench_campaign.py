"""Campaigns (issue 12): the speed-up of ``edt campaign`` from 1 to 2 Dask workers, runs per second,
and the success rates of the shipped campaign scenarios at a reduced run count.

The speed-up is measured in one run of this script, both worker counts on the same runs of the
same scenario, twice: end to end (the command's ``wall_s``, cluster start included) and the engine
alone (a LocalCluster whose workers have each flown one warm-up run first, so the import and
JIT-cache load of a worker process are not counted). The machine's load average is printed with
each measurement: other users' jobs take cores from the workers.

The TOF goal (``--reference-runs R``): the first R runs' TOFs against those of the same dispersed
truths flown without errors (the flight software on that truth, seeing the true state), since a
tether 5 % shorter takes about 5 % longer whatever the guidance knows: per run (ratio p50, p99,
max) and as the goal states it, TOF p99 with errors over TOF p99 without. ``--rows-from DIR``
takes the runs with errors from a finished ``edt campaign --out DIR`` of the same scenario.

Run: ``python benchmarks/bench_campaign.py [--runs N] [--shipped-runs M] [--reference-runs R]
[--rows-from DIR] [--only NAME ...] [--skip-speedup] [--output FILE|-]``.
"""

import argparse
import json
import logging
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import yaml
from dask.distributed import Client, wait
from edt_tools.campaign.cluster import local_cluster
from edt_tools.campaign.parts import part_path
from edt_tools.campaign.run import run_row, without_errors
from edt_tools.inputs.dispersions import dispersed_data
from edt_tools.inputs.scenario import load_scenario_data, scenario_from_dict

ROOT = Path(__file__).resolve().parents[1]
SPEEDUP_CASE = "orbit_raising_realistic_campaign"
CONTROL_PERIOD_S = 10.0
SHIPPED = ("orbit_raising_realistic_campaign", "inclination_change_realistic_campaign",
           "landsat_realistic_campaign", "landsat_realistic_5kw_campaign")


def load_average() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def speedup_case(change_km: float | None) -> dict:
    """The speed-up scenario: the shipped orbit-raising campaign (a run takes seconds), or, with
    ``change_km``, cut to that raise in one segment (a fraction of a second)."""
    data, _ = load_scenario_data(name=SPEEDUP_CASE)
    if change_km is not None:
        data["change"] = {"a_km": change_km}
        data["guidance"] = dict(data["guidance"], segments=1)
    return data


def engine_wall_s(data: dict, runs: int, workers: int) -> float:
    """Wall time of ``runs`` runs on a warm LocalCluster of ``workers`` processes."""
    cluster = local_cluster(workers, dashboard_address=None, silence_logs=logging.ERROR)
    with cluster, Client(cluster) as client:
        names = list(client.scheduler_info()["workers"])
        wait([client.submit(run_row, data, "bench", 99, w, CONTROL_PERIOD_S, workers=[name], pure=False)
              for w, name in enumerate(names)])
        t0 = time.perf_counter()
        futures = [client.submit(run_row, data, "bench", 1, k, CONTROL_PERIOD_S, pure=False)
                   for k in range(runs)]
        rows = client.gather(futures)
        wall = time.perf_counter() - t0
    failed = [row["error"] for row in rows if row["error"]]
    if failed:  # a failed run takes no time: it would make the figure meaningless
        raise RuntimeError(f"speed-up runs failed: {failed[0]}")
    return wall


def campaign_json(argv: list[str]) -> dict:
    """The JSON of ``edt campaign`` (a new --out folder each time)."""
    with tempfile.TemporaryDirectory() as folder:
        cmd = [sys.executable, "-m", "edt_tools", "campaign", *argv, "--out", str(Path(folder) / "out"),
               "--json", "-"]
        proc = subprocess.run(cmd, capture_output=True, text=True, check=True)
        return json.loads(proc.stdout)


def measure_speedup(runs: int, change_km: float | None, lines: list[str]) -> None:
    data = speedup_case(change_km)
    with tempfile.TemporaryDirectory() as folder:
        config = Path(folder) / "speedup.yaml"
        config.write_text(yaml.safe_dump(data))
        lines += ["## Speed-up, 1 -> 2 workers", "",
                  f"{SPEEDUP_CASE}" + ("" if change_km is None else f" cut to a {change_km:g} km raise in "
                                        "1 segment")
                  + f", {runs} runs, the sampled controller at {CONTROL_PERIOD_S:g} s.", "",
                  "| measurement | workers | wall s | runs/s | load average (1, 5, 15 min) |",
                  "|---|---|---|---|---|"]
        walls = {}
        for workers in (1, 2):
            walls[("engine", workers)] = engine_wall_s(data, runs, workers)
            lines.append(f"| engine (warm workers) | {workers} | {walls[('engine', workers)]:.1f} | "
                         f"{runs / walls[('engine', workers)]:.3f} | {load_average()} |")
        for workers in (1, 2):
            out = campaign_json(["--config", str(config), "--runs", str(runs), "--workers", str(workers),
                                 "--control-period", f"{CONTROL_PERIOD_S:g}"])
            walls[("campaign", workers)] = out["wall_s"]
            lines.append(f"| edt campaign (cluster start included) | {workers} | {out['wall_s']:.1f} | "
                         f"{out['runs_per_s']:.3f} | {load_average()} |")
    lines += ["", f"Speed-up: engine {walls[('engine', 1)] / walls[('engine', 2)]:.2f}x, edt campaign "
              f"{walls[('campaign', 1)] / walls[('campaign', 2)]:.2f}x (goal >= 1.8x).", ""]


def flown_tof_h(data: dict, name: str, control_period_s: float) -> float:
    from edt_tools.flight.engine import fly

    return fly(scenario_from_dict(data, name), control_period_s=control_period_s).flight_time_s / 3600.0


def tof_ratios(name: str, runs: int, control_period_s: float,
               rows_from: Path | None = None) -> tuple[list[float], list[float], float]:
    """(TOF of runs 0..runs-1 with the campaign's errors [h]; TOF of the same dispersed truths
    flown without errors [h]; the nominal scenario's TOF without errors [h]). With ``rows_from``
    (the ``--out`` folder of an ``edt campaign`` of ``name``, seed 1) the runs' TOFs are read from
    its Parquet rows instead of being flown again (the same seed gives the same rows)."""
    data, _ = load_scenario_data(name=name)
    nominal = scenario_from_dict(data, name)
    free_data = [without_errors(dispersed_data(data, nominal, nominal.dispersions, 1, k)[0])
                 for k in range(runs)]
    stored = None if rows_from is None else stored_tofs_h(rows_from, runs)  # before any cluster starts
    cluster = local_cluster(2, dashboard_address=None, silence_logs=logging.ERROR)
    with cluster, Client(cluster) as client:
        rows = [] if stored is not None else [
            client.submit(run_row, data, name, 1, k, control_period_s, pure=False) for k in range(runs)]
        free = [client.submit(flown_tof_h, d, name, control_period_s, pure=False) for d in free_data]
        nominal_tof = client.submit(flown_tof_h, without_errors(data), name, control_period_s, pure=False)
        flown = stored if stored is not None else [row["tof_h"] for row in client.gather(rows)]
        return flown, client.gather(free), nominal_tof.result()


def stored_tofs_h(out: Path, runs: int) -> list[float]:
    """The TOFs of runs 0..runs-1 in a campaign's ``--out`` folder [h]."""
    missing = [k for k in range(runs) if not part_path(out, k).exists()]
    if missing:
        raise SystemExit(f"--rows-from: {out} does not hold run {missing[0]} (of 0-{runs - 1})")
    return [pq.read_table(part_path(out, k)).to_pylist()[0]["tof_h"] for k in range(runs)]


def measure_shipped(runs: int, reference_runs: int, names: tuple[str, ...], lines: list[str],
                    rows_from: Path | None = None) -> None:
    lines += ["## Shipped campaigns", "", f"{runs} runs each, 2 workers, seed 1, the sampled controller at "
              f"{CONTROL_PERIOD_S:g} s (what a campaign with navigation flies).", "",
              "| scenario | succeeded | success rate | CI95 | TOF p50 h | TOF p99 h | TOF max h | runs/s | "
              "load avg |",
              "|---|---|---|---|---|---|---|---|---|"]
    for name in names if runs > 0 else ():
        out = campaign_json(["--scenario", name, "--runs", str(runs), "--workers", "2"])
        lo, hi = out["success_ci95"]
        lines.append(f"| {name} | {out['succeeded']}/{out['runs']} | {100 * out['success_rate']:.1f} % | "
                     f"{100 * lo:.1f}-{100 * hi:.1f} % | {out['tof_h']['p50']:.1f} | "
                     f"{out['tof_h']['p99']:.1f} | {out['tof_h']['max']:.1f} | {out['runs_per_s']:.4f} | "
                     f"{load_average()} |")
        for element, entry in out["error_true"].items():
            lines.append(f"|   {element} p50 / p99 / max | {entry['p50']:.3g} / {entry['p99']:.3g} / "
                         f"{entry['max_abs']:.3g} | | | | | | | |")
    lines.append("")
    if reference_runs <= 0:
        return
    lines += ["### TOF against the same run flown without errors", "",
              f"Runs 0-{reference_runs - 1}: each run's TOF over that of its own dispersed truth flown with "
              "the flight software on that truth and seeing the true state; and the nominal scenario's TOF "
              "(no dispersion, no error).", "",
              "| scenario | runs | ratio p50 | ratio p99 | ratio max | TOF p99 with / without errors h "
              "| p99 ratio | nominal TOF h | load avg |",
              "|---|---|---|---|---|---|---|---|---|"]
    for name in names:
        flown, free, nominal_tof = tof_ratios(name, reference_runs, CONTROL_PERIOD_S, rows_from)
        ratios = [a / b for a, b in zip(flown, free, strict=True)]
        p50, p99 = np.percentile(ratios, [50, 99])
        with_p99, without_p99 = np.percentile(flown, 99), np.percentile(free, 99)
        lines.append(f"| {name} | {reference_runs} | {p50:.4f} | {p99:.4f} | {max(ratios):.4f} | "
                     f"{with_p99:.1f} / {without_p99:.1f} | {with_p99 / without_p99:.4f} | "
                     f"{nominal_tof:.1f} | {load_average()} |")
    lines.append("")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=16, help="runs of the speed-up measurement")
    parser.add_argument("--cut-km", type=float, help="cut the speed-up case to this raise in 1 segment")
    parser.add_argument("--shipped-runs", type=int, default=0, help="runs of each shipped campaign (0: skip)")
    parser.add_argument("--reference-runs", type=int, default=0,
                        help="runs of each shipped campaign also flown without errors, for the TOF ratio")
    parser.add_argument("--rows-from", type=Path,
                        help="an edt campaign --out folder (seed 1) of the one --only scenario: its rows "
                             "are the runs with errors of the TOF ratio, instead of flying them again")
    parser.add_argument("--only", nargs="*", choices=SHIPPED,
                        help="shipped campaigns to measure (default: all)")
    parser.add_argument("--skip-speedup", action="store_true", help="measure only the shipped campaigns")
    parser.add_argument("--output", default="-", help="markdown file, - for stdout")
    args = parser.parse_args()
    lines = ["# Campaign benchmark", "", f"{os.cpu_count()} cores; load average before: {load_average()}", ""]
    if not args.skip_speedup:
        measure_speedup(args.runs, args.cut_km, lines)
    if args.shipped_runs > 0 or args.reference_runs > 0:
        if args.rows_from is not None and len(args.only or SHIPPED) != 1:
            parser.error("--rows-from: give the one scenario of its campaign with --only")
        measure_shipped(args.shipped_runs, args.reference_runs, args.only or SHIPPED, lines, args.rows_from)
    text = "\n".join(lines)
    if args.output == "-":
        print(text)
    else:
        Path(args.output).write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
