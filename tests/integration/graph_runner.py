"""Running ``edt transfer`` as a user does, each run in its own ROS domain and namespace."""

import json
import math
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from edt_tools.bag_io.typestore import edt_typestore
from edt_tools.graph.dds_network import with_discovery_range
from rosbags.highlevel import AnyReader
from support.ros_domains import unique_domain

ROOT = Path(__file__).resolve().parents[2]



@dataclass
class GraphRun:
    returncode: int
    stdout: str
    stderr: str
    result: dict | None
    bag: Path | None
    run_dir: Path


def namespace_of(domain: int) -> str:
    """The graph's namespace of a test run in ``domain``."""
    return f"/edt_test_{os.getpid()}_{domain}"


def run_transfer(tmp: Path, scenario: str | Path, segments: int, control_period_s: float,
                 bag: bool = True, extra: list[str] | None = None, timeout_s: float = 900.0,
                 domain: int | None = None) -> GraphRun:
    """``edt transfer`` in a subprocess (the real executables; separate processes unless ``extra``
    has ``--compose``), in ``domain`` (default: a new one) and :func:`namespace_of` it; ``scenario``
    is a shipped scenario's name or the path of a scenario file."""
    domain = unique_domain() if domain is None else domain
    tmp.mkdir(parents=True, exist_ok=True)
    bag_dir = tmp / "bag" if bag else None
    json_path = tmp / "result.json"
    source = ["--config", str(scenario)] if isinstance(scenario, Path) else ["--scenario", scenario]
    cmd = [sys.executable, "-m", "edt_tools", "transfer", *source, "--segments",
           str(segments), "--control-period", str(control_period_s), "--json", str(json_path),
           "--run-dir", str(tmp / "run"), "--namespace", namespace_of(domain), "--quiet"]
    if bag_dir is not None:
        cmd += ["--bag", str(bag_dir)]
    cmd += extra or []
    env = with_discovery_range(dict(os.environ, ROS_DOMAIN_ID=str(domain)))
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=timeout_s, cwd=ROOT)
    result = json.loads(json_path.read_text()) if json_path.exists() else None
    return GraphRun(proc.returncode, proc.stdout, proc.stderr, result, bag_dir, tmp / "run")


def tether_currents(bag_path: Path) -> list:
    """Every ``TetherCurrent`` of the bag, deserialised by rosbags, in order."""
    with AnyReader([bag_path], default_typestore=edt_typestore()) as reader:
        conns = [c for c in reader.connections if c.msgtype == "edt_msgs/msg/TetherCurrent"]
        return [reader.deserialize(data, conn.msgtype)
                for conn, _t, data in reader.messages(connections=conns)]


def step_commands(bag_path: Path) -> list:
    """The ``TetherCurrent`` of each step, in step order. A step the plant re-published (its
    command timeout: a stalled process) is answered again; the answer must be the same command."""
    by_step: dict[int, list] = {}
    for msg in tether_currents(bag_path):
        by_step.setdefault(int(msg.step), []).append(msg)
    for step, answers in by_step.items():
        assert all(m.current_a == answers[0].current_a and m.power_w == answers[0].power_w
                   for m in answers), f"step {step} answered with different commands"
    return [by_step[step][0] for step in sorted(by_step)]


def assert_flies_as_in_process(result: dict, reference) -> None:
    """A graph run's result (``edt transfer --json``) against the in-process ``FlightResult``: the
    same steps, the final elements to 1e-6 km in a and 1e-9 in e and the angles (rad)."""
    assert result["steps"] == reference.steps
    final = result["final"]
    assert abs(final["a_km"] - reference.final[0]) <= 1e-6, (final["a_km"], reference.final[0])
    assert abs(final["e"] - reference.final[1]) <= 1e-9, (final["e"], reference.final[1])
    for index, key in enumerate(("i_deg", "raan_deg", "argp_deg", "nu_deg"), start=2):
        assert abs(math.radians(final[key]) - reference.final[index]) <= 1e-9, key
