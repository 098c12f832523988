"""One flight of the compose services through docker/local/fly.sh, and what the tests read of it."""

import json
import os
import signal
import subprocess
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from graph_runner import ROOT
from support.ros_domains import unique_domain

FLY = ROOT / "docker" / "local" / "fly.sh"
CONTAINERS_CONF = ROOT / "docker" / "local" / "containers.conf"
PODMAN_ENV = dict(os.environ, CONTAINERS_CONF=str(CONTAINERS_CONF))


@dataclass
class Flight:
    returncode: int
    log: str
    project: str
    wall_s: float
    """fly.sh's wall time: compose up, the flight, stop and removal."""


def write_measured(name: str, figures: dict) -> None:
    """Figures of a case into out/container/measured.json, for docs/container.md."""
    path = ROOT / "out" / "container" / "measured.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    old = json.loads(path.read_text()) if path.exists() else {}
    old[name] = figures
    path.write_text(json.dumps(old, indent=2) + "\n")


def podman(*args: str, timeout: float = 60) -> str:
    proc = subprocess.run(["podman", *args], capture_output=True, text=True, env=PODMAN_ENV,
                          timeout=timeout, check=True)
    return proc.stdout


def containers(project: str, service: str | None = None) -> list[str]:
    """Names of the project's containers (of one service), running or not."""
    filters = ["--filter", f"label=com.docker.compose.project={project}"]
    if service:
        filters += ["--filter", f"label=com.docker.compose.service={service}"]
    return podman("ps", "-a", *filters, "--format", "{{.Names}}").split()


def fly(tmp_path: Path, bag: Path, during: Callable[[str, subprocess.Popen], None] | None = None,
        timeout_s: float = 600) -> Flight:
    """Fly the compose services with the bag at ``bag``; ``during(project, proc)`` runs while they fly."""
    project = f"edt_test_{os.getpid()}_{time.monotonic_ns() % 100000}"
    env = dict(os.environ, ROS_DOMAIN_ID=str(unique_domain()), EDT_COMPOSE_PROJECT=project)
    log_path = tmp_path / f"{project}.log"
    start = time.monotonic()
    with open(log_path, "wb") as log:
        proc = subprocess.Popen(["bash", str(FLY), str(bag)], stdout=log, stderr=subprocess.STDOUT, env=env,
                                stdin=subprocess.DEVNULL, start_new_session=True)
        try:
            if during is not None:
                during(project, proc)
            code = proc.wait(timeout=timeout_s)
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGINT)
                proc.wait(timeout=120)
    return Flight(code, log_path.read_text(), project, time.monotonic() - start)
