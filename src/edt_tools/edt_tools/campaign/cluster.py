"""The Dask client of a campaign: an existing scheduler (``--scheduler``) or an embedded
``LocalCluster`` of worker processes on 127.0.0.1.

The LocalCluster speaks TLS with credentials made for it alone (``Security.temporary()``): a
process without them cannot connect. Its nodes' HTTP servers are stopped once it runs (Dask
starts one in the scheduler and in every worker whatever ``dashboard_address`` says), unless
``--dashboard`` asks for the scheduler's, which then listens on loopback only. ``--scheduler``
takes ``tcp://`` or ``tls://`` (with ``--scheduler-security``, a Dask configuration file holding
``distributed.comm.tls``); a scheduler that does not answer within :data:`CONNECT_TIMEOUT_S`, or
has no worker within :data:`WORKER_TIMEOUT_S`, is one line and exit 2.
"""

import asyncio
import contextlib
import logging
import os
import signal

from edt_tools.campaign.worker_limits import check_worker_count
from edt_tools.inputs.scenario import ScenarioError

CONNECT_TIMEOUT_S = 5.0
WORKER_TIMEOUT_S = 20.0
SCHEMES = ("tcp://", "tls://")
LOOPBACK_HOSTS = ("127.0.0.1", "localhost")
WORKER_CONFIG = {"distributed.worker.profile.enabled": False}
"""The Dask configuration of a campaign's workers: no statistical profiler. It samples each worker
thread every 10 ms and keeps up to ``distributed.admin.low-level-log-length`` one-second call
trees, which a worker flying runs for tens of minutes carries as resident memory. A cluster
started apart from edt sets it in its workers' environment
(``DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False``, docs/campaigns.md)."""


def _quiet_distributed() -> None:
    """Silence the client's own Dask loggers: a failure is reported as one line by the campaign."""
    for name in list(logging.root.manager.loggerDict):
        if name == "distributed" or name.startswith("distributed."):
            logging.getLogger(name).setLevel(logging.CRITICAL + 1)


def dashboard_address(text: str) -> str:
    """``--dashboard``: ``PORT`` or ``HOST:PORT`` on loopback, as ``127.0.0.1:PORT``."""
    host, _, port = text.rpartition(":")
    host = host or "127.0.0.1"
    if host not in LOOPBACK_HOSTS:
        raise ValueError(f"must be on loopback (127.0.0.1:PORT), got host {host!r}")
    if not port.isdigit() or not 0 <= int(port) <= 65535:
        raise ValueError(f"must be PORT or 127.0.0.1:PORT, got {text!r}")
    return f"127.0.0.1:{int(port)}"


def scheduler_security(address: str, security_file: str | None):
    """The Security of ``--scheduler`` (one of :data:`SCHEMES`; None for tcp://)."""
    if address.startswith("tcp://"):
        if security_file is not None:
            raise ScenarioError("--scheduler-security: only with a tls:// scheduler")
        return None
    if security_file is None:
        raise ScenarioError("--scheduler: tls:// needs --scheduler-security FILE (a Dask configuration "
                            "with distributed.comm.tls)")
    import dask.config
    from distributed.security import Security

    from edt_tools.inputs import bounded_yaml

    try:
        loaded = bounded_yaml.load_file(security_file, "--scheduler-security")
        with dask.config.set(_dotted(loaded) if isinstance(loaded, dict) else {}):
            security = Security()
        security.get_connection_args("client")
    except bounded_yaml.YamlInputError as err:
        raise ScenarioError(str(err)) from None
    except (OSError, ValueError, TypeError) as err:
        raise ScenarioError(f"--scheduler-security: {security_file}: {err}") from None
    if not security.tls_client_cert and not security.tls_ca_file:
        raise ScenarioError(f"--scheduler-security: {security_file}: no distributed.comm.tls certificates")
    return security


def _dotted(tree: dict, prefix: str = "") -> dict:
    """A nested Dask configuration as dotted keys (so that setting it keeps every other default)."""
    out = {}
    for key, value in tree.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(_dotted(value, name + "."))
        else:
            out[name] = value
    return out


async def _identity(address: str, security) -> dict:
    from distributed.comm import connect

    kwargs = security.get_connection_args("client") if security is not None else {}
    comm = await connect(address, timeout=CONNECT_TIMEOUT_S, **kwargs)
    try:
        await comm.write({"op": "identity", "reply": True})
        return await comm.read()
    finally:
        comm.abort()


def probe_scheduler(address: str, security) -> None:
    """A scheduler's identity within :data:`CONNECT_TIMEOUT_S`, whatever listens there."""
    try:
        reply = asyncio.run(asyncio.wait_for(_identity(address, security), CONNECT_TIMEOUT_S))
    except TimeoutError:
        raise ScenarioError(f"--scheduler: {address} gave no Dask answer within "
                            f"{CONNECT_TIMEOUT_S:g} s") from None
    except Exception as err:  # noqa: BLE001 - any failure to talk to it: one line
        text = str(err).split("\n", 1)[0]
        raise ScenarioError(f"--scheduler: cannot connect to {address}: "
                            f"{type(err).__name__} {text}".strip()) from None
    if not isinstance(reply, dict) or reply.get("type") != "Scheduler":
        raise ScenarioError(f"--scheduler: {address} is not a Dask scheduler")


def _stop_http(dask_scheduler=None, dask_worker=None) -> None:
    server = dask_scheduler if dask_scheduler is not None else dask_worker
    if getattr(server, "http_server", None) is not None:
        server.http_server.stop()


def _existing(address: str, security_file: str | None):
    from dask.distributed import Client

    security = scheduler_security(address, security_file)
    probe_scheduler(address, security)
    try:
        client = Client(address, timeout=CONNECT_TIMEOUT_S, security=security)
    except (OSError, TimeoutError, ValueError) as err:
        raise ScenarioError(f"--scheduler: cannot connect to {address}: "
                            f"{type(err).__name__} {err}".strip()) from None
    try:
        client.wait_for_workers(1, timeout=WORKER_TIMEOUT_S)
    except TimeoutError:
        client.close()
        raise ScenarioError(f"--scheduler: {address} has no worker after {WORKER_TIMEOUT_S:g} s") from None
    return client, len(client.scheduler_info().get("workers", {}))


def _http_address(dashboard: str | None) -> dict:
    """Without a dashboard the scheduler's HTTP server (stopped once the cluster runs) takes a free
    loopback port, never Dask's default 8787, which another campaign may hold."""
    return {} if dashboard is not None else {"dashboard_address": "127.0.0.1:0"}


def local_cluster(workers: int, **kwargs):
    """A LocalCluster of ``workers`` campaign worker processes on 127.0.0.1, one thread each, with
    :data:`WORKER_CONFIG` (the nanny hands its configuration to each worker process)."""
    import dask
    from dask.distributed import LocalCluster

    with dask.config.set(WORKER_CONFIG):
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                            **kwargs)


def _local(workers: int | None, dashboard: str | None):
    from dask.distributed import Client
    from distributed.security import Security

    count = check_worker_count(workers)
    # the worker processes start with SIGINT ignored (inherited through exec), so a Ctrl-C to the
    # process group stops the campaign through its client alone, with no worker traceback
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        cluster = local_cluster(count, security=Security.temporary(), dashboard_address=dashboard,
                                scheduler_kwargs=_http_address(dashboard), silence_logs=logging.CRITICAL)
    finally:
        signal.signal(signal.SIGINT, previous)
    client = Client(cluster)
    client.run(_stop_http)
    if dashboard is None:
        client.run_on_scheduler(_stop_http)
    return client, count


def open_client(scheduler: str | None, workers: int | None, security_file: str | None = None,
                dashboard: str | None = None):
    """(a Dask client, its worker count)."""
    import dask.distributed  # noqa: F401 - its loggers exist once imported

    _quiet_distributed()
    if scheduler is not None:
        return _existing(scheduler, security_file)
    return _local(workers, dashboard)


def _kill_local_workers(cluster) -> None:
    """SIGKILL the LocalCluster's worker processes (their runs are unfinished: nothing is lost)."""
    for nanny in list(getattr(cluster, "workers", {}).values()):
        pid = getattr(getattr(getattr(nanny, "process", None), "process", None), "pid", None)
        if pid:
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)


def close_client(client, interrupted: bool = False) -> None:
    """Close the client and, if it made one, its LocalCluster (at once when ``interrupted``)."""
    cluster = getattr(client, "cluster", None)
    if interrupted and cluster is not None:
        _kill_local_workers(cluster)
    client.close(timeout=CONNECT_TIMEOUT_S if interrupted else None)
    if cluster is not None:
        cluster.close(timeout=CONNECT_TIMEOUT_S if interrupted else None)
