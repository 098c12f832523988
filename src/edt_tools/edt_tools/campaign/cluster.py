"""The Dask client of a campaign: an existing scheduler (``--scheduler``) or an embedded
``LocalCluster`` of worker processes on 127.0.0.1."""

import logging
import os
import signal

from edt_tools.inputs.scenario import ScenarioError

CONNECT_TIMEOUT_S = 5.0


def _quiet_distributed() -> None:
    """Silence the client's own Dask loggers: a failure is reported as one line by the campaign."""
    for name in list(logging.root.manager.loggerDict):
        if name == "distributed" or name.startswith("distributed."):
            logging.getLogger(name).setLevel(logging.CRITICAL + 1)


def open_client(scheduler: str | None, workers: int | None):
    """(a Dask client, its worker count)."""
    from dask.distributed import Client, LocalCluster

    _quiet_distributed()

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError, ValueError) as err:
            raise ScenarioError(f"--scheduler: cannot connect to {scheduler}: "
                                f"{type(err).__name__} {err}".strip()) from None
        return client, len(client.scheduler_info().get("workers", {}))
    count = workers or os.cpu_count() or 1
    # the worker processes start with SIGINT ignored (inherited through exec), so a Ctrl-C to the
    # process group stops the campaign through its client alone, with no worker traceback
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        cluster = LocalCluster(n_workers=count, threads_per_worker=1, processes=True, host="127.0.0.1",
                               dashboard_address=None, silence_logs=logging.ERROR)
    finally:
        signal.signal(signal.SIGINT, previous)
    return Client(cluster), count


def close_client(client) -> None:
    """Close the client and, if it made one, its LocalCluster."""
    cluster = getattr(client, "cluster", None)
    client.close()
    if cluster is not None:
        cluster.close()
