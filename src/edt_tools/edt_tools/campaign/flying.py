"""Flying a campaign's pending runs on a Dask client, a bounded window of them at a time.

A run's row comes back from :func:`edt_tools.campaign.run.run_row`, which never raises: a flight
that failed on its own is a row whose ``error`` says why, and is stored. Anything the future
itself raises (a lost scheduler or worker, a cancelled future, a task graph the scheduler cannot
deserialise) happened outside the flight: that run is left unfinished (no part), so a rerun flies
it. Once the client has lost its scheduler nothing more is submitted.
"""

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from edt_tools.campaign.parts import write_part
from edt_tools.campaign.run import run_row
from edt_tools.flight.result_format import OutputError
from edt_tools.inputs.limits import printable

RUNS_IN_FLIGHT_PER_WORKER = 2
"""Runs submitted ahead per worker: enough to keep every worker busy, few to cancel at a stop."""


@dataclass
class FlownRuns:
    """What the flying did: the runs stored, and those left unfinished with the reason."""

    stored: int = 0
    unfinished: dict[int, str] = field(default_factory=dict)


@dataclass(frozen=True)
class Campaign:
    """What every run of a campaign shares."""

    data: dict
    stem: str
    seed: int
    control_period_s: float | None
    ident: dict
    out: Path


def _store(campaign: Campaign, row: dict) -> None:
    try:
        write_part(campaign.out, row, campaign.ident)
    except OSError as err:
        raise OutputError(f"--out: cannot write run {row['run']}'s part in {campaign.out}: "
                          f"{err.strerror or err}") from None


def fly_runs(client, workers: int, campaign: Campaign, pending: list[int],
             on_stored: Callable[[], None]) -> FlownRuns:
    """Fly ``pending`` on ``client``, storing each finished row as its part as it arrives."""
    from dask.distributed import as_completed

    def submit(run: int):
        return client.submit(run_row, campaign.data, campaign.stem, campaign.seed, run,
                             campaign.control_period_s, key=f"run-{campaign.seed}-{run}", pure=False)

    result = FlownRuns()
    queue = iter(pending)
    window = max(1, workers) * RUNS_IN_FLIGHT_PER_WORKER
    started = {}
    for run in queue:
        started[run] = submit(run)
        if len(started) >= window:
            break
    key_run = {future.key: run for run, future in started.items()}
    flying = as_completed(list(started.values()))
    for future in flying:
        run = key_run.pop(future.key)
        try:
            row = future.result()
        except BaseException as err:  # noqa: BLE001 - outside the flight: left for a rerun
            if isinstance(err, KeyboardInterrupt):
                raise
            first_line = str(err).strip().split("\n", 1)[0]
            result.unfinished[run] = printable(f"{type(err).__name__}: {first_line}".strip())
        else:
            _store(campaign, row)
            result.stored += 1
            on_stored()
        future.release()
        if client.status != "running":
            continue
        following = next(queue, None)
        if following is not None:
            new = submit(following)
            key_run[new.key] = following
            flying.add(new)
    lost = "not submitted: the client lost its scheduler"
    for run in queue:
        result.unfinished[run] = lost
    return result
