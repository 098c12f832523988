"""``edt transfer`` as a user starts it (a subprocess of its own), watched through /proc and its files.

For the tests of what ends a transfer (signals) and of transfers side by side: the orchestrator's
process tree is read from /proc while it runs (the nodes are its children), and what it leaves
behind is checked after it ends: no process of the run (by its run directory in their command
lines), and a bag that its recorder closed.
"""

import json
import os
import signal
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import process_tree
import yaml
from edt_ros.diagnostics import DIAGNOSTICS_TOPIC
from edt_tools.bag_io.reader import BagContents, read_bag
from edt_tools.graph.dds_network import with_discovery_range
from edt_tools.graph.parameters import MANAGED_NODES

ROOT = Path(__file__).resolve().parents[2]
PERIOD_S = 60.0


def transfer_env(domain: int | None) -> dict[str, str]:
    """The environment of a transfer: ``ROS_DOMAIN_ID`` = ``domain``, or none (it picks one)."""
    env = {k: v for k, v in os.environ.items() if k != "ROS_DOMAIN_ID"}
    env = with_discovery_range(env)
    if domain is not None:
        env["ROS_DOMAIN_ID"] = str(domain)
    return env


@dataclass
class TransferRun:
    """One ``edt transfer`` process and the processes seen below it."""

    tmp: Path
    proc: subprocess.Popen
    seen: set = field(default_factory=set)

    @property
    def bag(self) -> Path:
        return self.tmp / "bag"

    @property
    def run_dir(self) -> Path:
        return self.tmp / "run"

    def look(self) -> set:
        """The processes below the orchestrator now (remembered for :meth:`survivors`)."""
        now = process_tree.descendants(self.proc.pid)
        self.seen |= now
        return now

    def node_pid(self, name: str) -> int | None:
        path = self.run_dir / f"{name}.pid"
        return int(path.read_text()) if path.exists() else None

    def finish(self, timeout_s: float = 120.0) -> tuple[int, str]:
        """Wait for the exit; (return code, stderr). Kills the process group on a timeout."""
        try:
            _, stderr = self.proc.communicate(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            os.killpg(self.proc.pid, signal.SIGKILL)
            _, stderr = self.proc.communicate()
            raise
        return self.proc.returncode, stderr

    def survivors(self) -> list[int]:
        """Processes of the run still there: any seen below the orchestrator, or any whose
        command line names the run directory (a node that was reparented)."""
        alive = {pid for pid, start in self.seen if process_tree.running((pid, start))}
        return sorted(alive | set(process_tree.mentioning(str(self.run_dir))))

    def result(self) -> dict | None:
        path = self.tmp / "result.json"
        return json.loads(path.read_text()) if path.exists() else None


def start_transfer(tmp: Path, scenario: list[str], domain: int | None = None,
                   extra: list[str] | None = None) -> TransferRun:
    """``python -m edt_tools transfer`` with a bag, a run directory and a JSON result in ``tmp``;
    ``scenario`` is e.g. ``["--scenario", "orbit_raising", "--segments", "1"]``."""
    tmp.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, "-m", "edt_tools", "transfer", *scenario, "--control-period", str(PERIOD_S),
           "--bag", str(tmp / "bag"), "--run-dir", str(tmp / "run"), "--json", str(tmp / "result.json"),
           "--quiet", *(extra or [])]
    proc = subprocess.Popen(cmd, cwd=ROOT, env=transfer_env(domain), stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    return TransferRun(tmp, proc)


def scenario_file(tmp: Path, content: dict) -> list[str]:
    """The scenario ``content`` written to ``tmp``; its ``--config`` arguments."""
    path = tmp / f"{content['name']}.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(content))
    return ["--config", str(path)]


def closed_bag(path: Path) -> BagContents:
    """The bag at ``path``, asserted closed by its recorder and consistent: ``metadata.yaml``
    with as many messages as the bag holds, the edt topics and the nodes' health only, and each step
    once, in order."""
    meta_path = path / "metadata.yaml"
    assert meta_path.is_file(), f"{path}: no metadata.yaml (the recorder did not close the bag)"
    meta = yaml.safe_load(meta_path.read_text())["rosbag2_bagfile_information"]
    bag = read_bag(path)
    counted = sum(len(msgs) for msgs in bag.raw.values())
    assert meta["message_count"] == counted, f"{path}: metadata {meta['message_count']}, bag {counted}"
    namespace = bag.topics["OrbitalElements"].rsplit("/", 1)[0]
    health = {DIAGNOSTICS_TOPIC, *(f"{namespace}/{node}/transition_event" for node in MANAGED_NODES)}
    assert set(bag.raw) <= set(bag.topics.values()) | health, f"{path}: foreign topics {sorted(bag.raw)}"
    n = len(bag.elements_step)
    assert np.array_equal(bag.elements_step, np.arange(n)), f"{path}: elements steps not 0..{n - 1} once"
    m = len(bag.current_step)
    assert np.array_equal(bag.current_step, np.arange(m)), f"{path}: command steps not 0..{m - 1} once"
    assert m in (n - 1, n), f"{path}: {n} elements, {m} commands"
    return bag
