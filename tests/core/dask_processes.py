"""A Dask scheduler and worker started as separate processes on loopback (``python -m
distributed.cli.dask_scheduler`` / ``dask_worker``), each in its own session, for the tests of
``edt campaign --scheduler``."""

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "src"
PROJECT_PATHS = [str(SRC / name) for name in ("edt_core", "edt_ros", "edt_sim", "edt_guidance", "edt_tools")]


def _env(with_project: bool) -> dict:
    env = dict(os.environ)
    paths = [p for p in env.get("PYTHONPATH", "").split(os.pathsep)
             if p and not p.startswith(str(ROOT) + os.sep)]
    env["PYTHONPATH"] = os.pathsep.join((PROJECT_PATHS if with_project else []) + paths)
    return env


def _accepts(port: int) -> bool:
    try:
        with socket.create_connection(("127.0.0.1", port), timeout=0.5):
            return True
    except OSError:
        return False


class DaskProcesses:
    """``with DaskProcesses(log_dir) as d:`` a scheduler at ``d.address`` and its workers; every
    process group is killed on exit."""

    def __init__(self, log_dir: Path, scheduler_has_project: bool = True, workers: int = 1,
                 tls: list[str] | None = None) -> None:
        self.log_dir = log_dir
        self.workers = workers
        self.tls = tls or []
        self.scheduler_has_project = scheduler_has_project
        self.scheduler_file = log_dir / "scheduler.json"
        self.address = ""
        """The scheduler's own address, from its scheduler file (a port it chose, so that no other
        test's scheduler can hold it)."""
        self.procs: list[subprocess.Popen] = []

    @property
    def port(self) -> int:
        return int(self.address.rsplit(":", 1)[1])

    def _start(self, module: str, args: list[str], with_project: bool, log: str) -> subprocess.Popen:
        out = (self.log_dir / log).open("w")
        proc = subprocess.Popen([sys.executable, "-m", module, *args], stdout=out, stderr=subprocess.STDOUT,
                                env=_env(with_project), start_new_session=True)
        self.procs.append(proc)
        return proc

    def __enter__(self) -> "DaskProcesses":
        self.scheduler_file.unlink(missing_ok=True)
        self.scheduler = self._start("distributed.cli.dask_scheduler",
                                     ["--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                      "--scheduler-file", str(self.scheduler_file),
                                      *(["--protocol", "tls", *self.tls] if self.tls else [])],
                                     self.scheduler_has_project, "scheduler.log")
        deadline = time.monotonic() + 60.0
        while not (self.address and _accepts(self.port)):
            assert self.scheduler.poll() is None, (self.log_dir / "scheduler.log").read_text()
            assert time.monotonic() < deadline, "the scheduler did not listen within 60 s"
            if not self.address and self.scheduler_file.is_file():
                try:
                    self.address = json.loads(self.scheduler_file.read_text())["address"]
                except (ValueError, KeyError):
                    pass  # being written
            time.sleep(0.1)
        if self.workers:
            self.start_worker(self.workers)
        return self

    def start_worker(self, nworkers: int = 1, log: str = "worker.log") -> subprocess.Popen:
        """One more ``dask worker`` process (with its nanny, ``nworkers`` worker processes)."""
        return self._start("distributed.cli.dask_worker",
                           [self.address, "--nthreads", "1", "--nworkers", str(nworkers), "--no-dashboard",
                            "--host", "127.0.0.1", *self.tls], True, log)

    def kill_group(self, proc: subprocess.Popen) -> None:
        """SIGKILL one of the processes started here with its whole group (a worker and its nanny)."""
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)

    def kill_scheduler(self) -> None:
        self.kill_group(self.scheduler)

    def __exit__(self, *_exc) -> None:
        for proc in self.procs:
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            proc.wait(timeout=30)
