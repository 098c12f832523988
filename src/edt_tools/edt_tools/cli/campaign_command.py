"""``edt campaign``: N dispersed flights of a scenario on Dask distributed, one Parquet row per run.

The engine is an embedded ``LocalCluster`` on 127.0.0.1 (W worker processes, one thread each, no
dashboard) or an existing cluster by ``--scheduler ADDRESS``. Each run is
:func:`edt_tools.campaign.run.run_row` (``fly`` of run K's scenario); the client writes each
finished run as its own Parquet part (``edt_tools.campaign.store``), so a rerun into the same ``--out``
flies only the runs not yet on disk. At the end the parts are merged into ``runs.parquet`` and
``summary.md``, ``errors.png``, ``tof.png`` and the JSON are written (``campaign_report``).
"""

import argparse
import math
import shlex
import sys
import time
from pathlib import Path

from edt_tools.campaign import store as campaign_store
from edt_tools.campaign.cluster import (
    SCHEMES,
    close_client,
    dashboard_address,
    open_client,
    scheduler_security,
)
from edt_tools.campaign.flying import Campaign, FlownRuns, fly_runs
from edt_tools.campaign.lock import CampaignLock
from edt_tools.campaign.parts import read_parts, set_aside_line, verify_parts
from edt_tools.campaign.paths import campaign_out, check_json_outside
from edt_tools.campaign.worker_limits import MAX_WORKERS, check_worker_count
from edt_tools.cli.single_run import int_arg
from edt_tools.flight import result_format
from edt_tools.inputs.atomic_file import write_text_atomic
from edt_tools.inputs.dispersions import check_runs, check_seed
from edt_tools.inputs.limits import printable
from edt_tools.inputs.scenario import ScenarioError, load_scenario_data, scenario_from_dict
from edt_tools.report import campaign_report


class IncompleteCampaignError(RuntimeError):
    """Runs left unfinished by failures outside the flight (exit 1; a rerun flies them)."""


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


def _scheduler(text: str) -> str:
    if not text.startswith(SCHEMES):
        scheme = text.split("://", 1)[0] + "://" if "://" in text else "no scheme"
        raise argparse.ArgumentTypeError(f"must be tcp://HOST:PORT or tls://HOST:PORT, got {scheme}")
    return text


def _dashboard(text: str) -> str:
    try:
        return dashboard_address(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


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
    engine.add_argument("--scheduler", type=_scheduler, metavar="ADDRESS",
                        help="an existing Dask scheduler, tcp://HOST:PORT or tls://HOST:PORT")
    p.add_argument("--scheduler-security", metavar="FILE",
                   help="a Dask configuration file with distributed.comm.tls (for a tls:// scheduler)")
    p.add_argument("--dashboard", type=_dashboard, metavar="[127.0.0.1:]PORT",
                   help="serve the LocalCluster's Dask dashboard there (default: no HTTP server)")
    p.add_argument("--out", metavar="DIR", help="results folder (default: out/campaign_<scenario>); "
                   "a rerun into it flies only the unfinished runs")
    p.add_argument("--control-period", type=_positive_float, metavar="S",
                   help="sampled current held for S seconds (default: continuous)")
    p.set_defaults(func=cmd_campaign)


def reproduce_command(args: argparse.Namespace, run: int, seed: int) -> str:
    """The ``edt simulate`` command that flies run ``run`` alone."""
    source = (["--scenario", args.scenario] if args.scenario is not None
              else ["--config", str(Path(args.config).absolute())])
    period = [] if args.control_period is None else ["--control-period", f"{args.control_period:g}"]
    return shlex.join(["./edt", "simulate", *source, "--run", str(run), "--seed", str(seed), *period])


class InterruptedCampaignError(Exception):
    """SIGINT during a campaign; the message says what is stored."""


def _fly_pending(args, campaign: Campaign, runs: int) -> tuple[int, FlownRuns]:
    """Fly the runs not yet on disk (their parts verified first); (the worker count, what flew)."""
    out = campaign.out
    on_disk = verify_parts(out, campaign.ident)
    if on_disk.set_aside:
        print(f"edt campaign: {printable(set_aside_line(out, on_disk))}", file=sys.stderr)
    pending = sorted(set(range(runs)) - on_disk.finished)
    if not pending:
        return 0, FlownRuns()
    client, workers = open_client(args.scheduler, args.workers, args.scheduler_security, args.dashboard)
    progress = CampaignProgress(runs, runs - len(pending))
    interrupted = False
    try:
        campaign_store.open_store(out, campaign.ident)
        flown = fly_runs(client, workers, campaign, pending, progress.advance)
    except KeyboardInterrupt:
        interrupted = True
        raise
    finally:
        close_client(client, interrupted)
    return workers, flown


def _unfinished_line(flown: FlownRuns, runs: int) -> str:
    first = sorted(flown.unfinished)[:5]
    why = flown.unfinished[first[0]]
    return (f"{len(flown.unfinished)} of {runs} runs unfinished, failed outside the flight (run "
            f"{first[0]}: {why}); nothing stored for them: the same command flies them")


NAVIGATION_CONTROL_PERIOD_S: float = 10.0
"""Control period of a campaign whose scenario has a ``navigation:`` block and no
``--control-period`` (the graph's default) [s]."""


def cmd_campaign(args: argparse.Namespace) -> int:
    """The campaign; one line and exit 1 if runs are left unfinished, 130 at SIGINT."""
    try:
        return _campaign(args)
    except IncompleteCampaignError as err:
        print(f"edt campaign: error: {printable(str(err))}", file=sys.stderr)
        return 1
    except InterruptedCampaignError as err:
        print(f"edt campaign: {printable(str(err))}", file=sys.stderr)
        return 130


def _campaign(args: argparse.Namespace) -> int:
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
    if args.scheduler is not None:
        scheduler_security(args.scheduler, args.scheduler_security)  # refused before anything is made
        if args.dashboard is not None:
            raise ScenarioError("--dashboard: only for the embedded LocalCluster (not with --scheduler)")
    else:
        if args.scheduler_security is not None:
            raise ScenarioError("--scheduler-security: only with a tls:// --scheduler")
        args.workers = check_worker_count(args.workers)
    out = campaign_out(args.out, scenario.name)
    check_json_outside(args.json, out)
    ident = campaign_store.identity(data, seed, args.control_period)
    campaign_store.check_store(out, ident)
    campaign = Campaign(data, stem, seed, args.control_period, ident, out)
    wall0 = time.perf_counter()
    with CampaignLock(out):
        try:
            workers, flown = _fly_pending(args, campaign, runs)
        except KeyboardInterrupt:
            stored = len(verify_parts(out, ident).finished & set(range(runs)))
            raise InterruptedCampaignError(f"interrupted: {stored} of {runs} runs stored in {out} "
                                           "(the same command flies the rest)") from None
        wall_s = time.perf_counter() - wall0
        if flown.unfinished:
            raise IncompleteCampaignError(_unfinished_line(flown, runs))
        table = read_parts(out, list(range(runs)))
        campaign_store.write_runs(out, table)
        rows = campaign_report.columns(table)
        summary = campaign_report.summary_json(rows, scenario.name, scenario.free)
        summary.update({"workers": workers, "wall_s": wall_s,
                        "runs_per_s": flown.stored / wall_s if wall_s > 0 else 0.0, "out": str(out)})
        worst = campaign_report.worst_runs(rows, disp.goals, scenario.free)
        reproduce = {run: reproduce_command(args, run, seed) for run, _ in worst}
        summary["worst"] = [{"run": run, "score": score if math.isfinite(score) else None,
                             "command": reproduce[run]} for run, score in worst]
        plots = campaign_report.write_plots(rows, disp.goals, scenario.free, out)
        text = campaign_report.summary_markdown(summary, worst, reproduce, disp.goals, plots)
        write_text_atomic(out / "summary.md", text)
    if args.json:
        result_format.write_json(summary, args.json)
    if args.json != "-":
        print(text)
    if summary["runs"] and summary["failed"] == summary["runs"]:
        print(f"edt campaign: error: every run failed ({printable(campaign_report.failure_text(summary))}); "
              f"see {out / 'summary.md'}", file=sys.stderr)
        return 1
    return 0
