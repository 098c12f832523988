"""``edt campaign``: N dispersed flights of a scenario on Dask distributed, one Parquet row per run.

The engine is an embedded ``LocalCluster`` on 127.0.0.1 (W worker processes, one thread each, no
dashboard) or an existing cluster by ``--scheduler ADDRESS``. Each run is
:func:`edt_tools.campaign.run.run_row` (``fly`` of run K's scenario); the client writes each
finished run as its own Parquet part (``edt_tools.campaign.store``), so a rerun into the same ``--out``
flies only the runs not yet on disk. At the end the parts are merged into ``runs.parquet`` and
``summary.md``, ``errors.png``, ``tof.png`` and the JSON are written (``campaign_report``).
"""

import argparse
import logging
import math
import os
import shlex
import sys
import time
from pathlib import Path

from edt_tools.campaign import store as campaign_store
from edt_tools.campaign.run import run_row
from edt_tools.cli.single_run import int_arg
from edt_tools.flight import result_format
from edt_tools.inputs.dispersions import check_runs, check_seed
from edt_tools.inputs.scenario import ScenarioError, load_scenario_data, scenario_from_dict
from edt_tools.report import campaign_report

CONNECT_TIMEOUT_S = 5.0
MAX_WORKERS = 256


class CampaignProgress:
    """Finished runs against the total, with an ETA: a bar on a terminal, plain lines otherwise."""

    def __init__(self, total: int, done: int, stream=sys.stderr, line_period_s: float = 10.0) -> None:
        self.total, self.done, self.start_done = total, done, done
        self.stream, self.tty = stream, stream.isatty()
        self.line_period_s = line_period_s
        self.t0 = time.monotonic()
        self.last = -1e9

    def advance(self) -> None:
        self.done += 1
        now = time.monotonic()
        if self.done < self.total and now - self.last < (0.2 if self.tty else self.line_period_s):
            return
        self.last = now
        flown = self.done - self.start_done
        eta = (now - self.t0) / flown * (self.total - self.done)
        text = f"{self.done}/{self.total} runs  ETA {eta:6.1f} s"
        if self.tty:
            filled = int(30 * self.done / self.total)
            self.stream.write(f"\r[{'#' * filled}{'.' * (30 - filled)}] {text}")
            if self.done == self.total:
                self.stream.write("\n")
        else:
            self.stream.write(f"campaign: {text}\n")
        self.stream.flush()


def _workers(value: int, where: str) -> int:
    if not 1 <= value <= MAX_WORKERS:
        raise ValueError(f"{where}: must be in [1, {MAX_WORKERS}], got {value}")
    return value


def add_campaign_parser(sub: argparse._SubParsersAction) -> None:
    from edt_tools.cli.arguments import _positive_float, add_scenario_arguments

    p = sub.add_parser("campaign", help="a Monte Carlo campaign of dispersed flights on Dask")
    add_scenario_arguments(p)
    p.add_argument("--runs", type=int_arg(check_runs), metavar="N",
                   help="number of runs (default: the dispersions block's)")
    p.add_argument("--seed", type=int_arg(check_seed), metavar="S",
                   help="campaign seed (default: the dispersions block's)")
    engine = p.add_mutually_exclusive_group()
    engine.add_argument("--workers", type=int_arg(_workers), metavar="W",
                        help="local worker processes (default: the number of cores)")
    engine.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--out", metavar="DIR", help="results folder (default: campaign_<scenario>); "
                   "a rerun into it flies only the unfinished runs")
    p.add_argument("--control-period", type=_positive_float, metavar="S",
                   help="sampled current held for S seconds (default: continuous)")
    p.set_defaults(func=cmd_campaign)


def _client(args: argparse.Namespace):
    """(a Dask client, its worker count) of ``--scheduler`` or of a new loopback LocalCluster."""
    from dask.distributed import Client, LocalCluster

    if args.scheduler is not None:
        try:
            client = Client(args.scheduler, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError, ValueError) as err:
            raise ScenarioError(f"--scheduler: cannot connect to {args.scheduler}: "
                                f"{type(err).__name__} {err}".strip()) from None
        return client, len(client.scheduler_info().get("workers", {}))
    workers = args.workers or os.cpu_count() or 1
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address=None, silence_logs=logging.ERROR)
    return Client(cluster), workers


def reproduce_command(args: argparse.Namespace, run: int, seed: int) -> str:
    """The ``edt simulate`` command that flies run ``run`` alone."""
    source = (["--scenario", args.scenario] if args.scenario is not None
              else ["--config", str(Path(args.config).absolute())])
    period = [] if args.control_period is None else ["--control-period", f"{args.control_period:g}"]
    return shlex.join(["./edt", "simulate", *source, "--run", str(run), "--seed", str(seed), *period])


def _fly_pending(args, data, stem, seed, runs, out: Path) -> tuple[int, int]:
    """Fly the runs not yet on disk; return (the worker count, the runs flown)."""
    from dask.distributed import as_completed

    ident = campaign_store.identity(data, seed, args.control_period)
    campaign_store.check_store(out, ident)
    pending = sorted(set(range(runs)) - campaign_store.finished_runs(out))
    if not pending:
        return 0, 0
    client, workers = _client(args)
    try:
        campaign_store.open_store(out, ident)
        progress = CampaignProgress(runs, runs - len(pending))
        futures = [client.submit(run_row, data, stem, seed, k, args.control_period, key=f"run-{seed}-{k}",
                                 pure=False) for k in pending]
        for future in as_completed(futures):
            try:
                row = future.result()
            except Exception as err:  # a worker lost with the run: the run failed, the campaign goes on
                row = _lost_row(future, seed, err)
            campaign_store.write_part(out, row)
            progress.advance()
            future.release()
    finally:
        cluster = getattr(client, "cluster", None)
        client.close()
        if cluster is not None:
            cluster.close()
    return workers, len(pending)


def _lost_row(future, seed: int, err: Exception) -> dict:
    from edt_tools.campaign.run import empty_row
    from edt_tools.inputs.limits import printable

    row = empty_row(int(str(future.key).rsplit("-", 1)[1]), seed)
    row["error"] = printable(f"{type(err).__name__}: {err}")
    return row


NAVIGATION_CONTROL_PERIOD_S: float = 10.0
"""Control period of a campaign whose scenario has a ``navigation:`` block and no
``--control-period`` (the graph's default) [s]."""


def cmd_campaign(args: argparse.Namespace) -> int:
    data, stem = load_scenario_data(name=args.scenario, path=args.config)
    scenario = scenario_from_dict(data, default_name=stem)
    disp = scenario.dispersions
    if disp is None:
        raise ScenarioError("dispersions: missing (a campaign needs the scenario's dispersions block)")
    if args.control_period is None and scenario.navigation is not None:
        args.control_period = NAVIGATION_CONTROL_PERIOD_S  # the sensor feeds the sampled controller
    if args.control_period is not None:
        from edt_tools.cli.arguments import check_flight

        check_flight(scenario, scenario.segments, args.control_period)
    from edt_tools.cli.arguments import check_json

    check_json(args)
    runs = args.runs if args.runs is not None else disp.runs
    seed = args.seed if args.seed is not None else disp.seed
    out = Path(args.out if args.out is not None else f"campaign_{scenario.name}")
    wall0 = time.perf_counter()
    workers, flown = _fly_pending(args, data, stem, seed, runs, out)
    wall_s = time.perf_counter() - wall0
    rows = campaign_report.columns(campaign_store.merge(out, runs))
    summary = campaign_report.summary_json(rows, scenario.name, scenario.free)
    summary.update({"workers": workers, "wall_s": wall_s, "runs_per_s": flown / wall_s if wall_s > 0 else 0.0,
                    "out": str(out.absolute())})
    worst = campaign_report.worst_runs(rows, disp.goals, scenario.free)
    reproduce = {run: reproduce_command(args, run, seed) for run, _ in worst}
    summary["worst"] = [{"run": run, "score": score if math.isfinite(score) else None,
                         "command": reproduce[run]} for run, score in worst]
    plots = campaign_report.write_plots(rows, disp.goals, scenario.free, out)
    text = campaign_report.summary_markdown(summary, worst, reproduce, disp.goals, plots)
    (out / "summary.md").write_text(text)
    if args.json:
        result_format.write_json(summary, args.json)
    if args.json != "-":
        print(text)
    return 0
