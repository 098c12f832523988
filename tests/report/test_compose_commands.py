"""The compose file's service commands, run on this machine without Docker.

Each node service's command line from docker/compose.yaml runs as it is, with three changes that a
container makes unnecessary: ``ros2 run PKG EXE`` becomes the installed executable it starts,
``/ws/install`` the local install base (in the arguments and the environment: the Fast DDS
profile), and the namespace a per-test one. ``ros2 bag record`` is
not installable here; the project's own recorder (what ``edt transfer`` uses) stands in for it,
so the plant still waits for three elements subscribers. A shorter flight than ``docker compose
up`` (one segment, 60 s control period) keeps the test fast. The goal sender must exit 0 with the
transfer complete, and the bag must hold every step. The nodes are stopped as compose stops them:
the lifecycle manager first (it depends on them: it shuts them down in reverse), then the nodes;
the bag's transition events show the bring-up order and the reverse shutdown.
"""

import os
import signal
import subprocess
from pathlib import Path

import numpy as np
import yaml
from edt_tools.bag_io.health import read_health
from edt_tools.bag_io.reader import read_bag
from edt_tools.graph.dds_network import with_discovery_range
from edt_tools.graph.lifecycle_manager import BRING_UP_ORDER
from graph_runner import ROOT
from support.ros_domains import unique_domain

COMPOSE = ROOT / "docker" / "compose.yaml"
INSTALL = ROOT / "ros2_ws" / "install"
FAST = {"plant": ["-p", "control_period_s:=60.0"], "goal": ["-p", "segments:=1"]}


def local_command(service: dict, namespace: str) -> list[str]:
    entrypoint, command = service["entrypoint"], service["command"]
    assert entrypoint[:3] == ["/entrypoint.sh", "ros2", "run"], entrypoint
    package, exe = entrypoint[3:]
    out = [str(INSTALL / package / "lib" / package / exe)]
    for arg in command:
        arg = arg.replace("/ws/install/", f"{INSTALL}/")
        out.append(f"__ns:={namespace}" if arg == "__ns:=/edt" else arg)
    return out


def test_compose_services_fly_a_transfer_with_the_shipped_files(tmp_path: Path) -> None:
    services = yaml.safe_load(COMPOSE.read_text())["services"]
    domain = unique_domain()
    namespace = f"/edt_compose_{os.getpid()}_{domain}"
    env = with_discovery_range(dict(os.environ, ROS_DOMAIN_ID=str(domain)))
    env.update({k: str(v).replace("/ws/install/", f"{INSTALL}/")  # the Fast DDS profile file
                for k, v in services["plant"]["environment"].items() if k != "ROS_DOMAIN_ID"})
    bag = tmp_path / "bag"
    commands = {name: local_command(services[name], namespace) + FAST.get(name, [])
                for name in ("plant", "guidance", "current_controller", "lifecycle_manager", "goal")}
    commands["recorder"] = [str(INSTALL / "edt_tools" / "lib" / "edt_tools" / "recorder"), "--ros-args",
                            "-r", f"__ns:={namespace}", "-p", f"bag_path:={bag}"]
    procs: dict[str, subprocess.Popen] = {}
    logs = {}
    try:
        for name in ("recorder", "plant", "guidance", "current_controller", "lifecycle_manager", "goal"):
            logs[name] = tmp_path / f"{name}.log"
            with open(logs[name], "wb") as log:
                procs[name] = subprocess.Popen(commands[name], stdout=log, stderr=subprocess.STDOUT, env=env,
                                               stdin=subprocess.DEVNULL, start_new_session=True)
        code = procs["goal"].wait(timeout=240)
    finally:
        for name in ("lifecycle_manager", "plant", "guidance", "current_controller", "goal", "recorder"):
            proc = procs.get(name)
            if proc is not None and proc.poll() is None:
                os.killpg(proc.pid, signal.SIGINT)
                try:
                    proc.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    os.killpg(proc.pid, signal.SIGKILL)
                    proc.wait()
    goal_log = logs["goal"].read_text()
    plant_log = logs["plant"].read_text()
    assert code == 0, f"send_goal exited {code}:\n{goal_log[-3000:]}\nplant:\n{plant_log[-2000:]}"
    assert "result 0 (transfer complete)" in goal_log, goal_log[-2000:]
    assert all(procs[n].returncode == 0 for n in ("plant", "guidance", "current_controller", "recorder",
                                                  "lifecycle_manager")), \
        {n: p.returncode for n, p in procs.items()}
    done = {"configuring": "configure", "activating": "activate", "deactivating": "deactivate",
            "shuttingdown": "shutdown"}
    seen = [(t.node.rsplit("/", 1)[-1], done[t.start]) for t in read_health(bag).transitions
            if t.start in done and t.goal in ("inactive", "active", "finalized")]
    order = list(BRING_UP_ORDER)
    up = [(n, "configure") for n in order] + [(n, "activate") for n in order]
    down = [(n, "deactivate") for n in reversed(order)] + [(n, "shutdown") for n in reversed(order)]
    assert seen == up + down
    contents = read_bag(bag, raw=False)
    steps = len(contents.current_step)
    assert steps > 3000 and np.array_equal(contents.elements_step, np.arange(steps + 1))
    assert np.all(contents.control_period_s == 60.0)
    active = [law for law in contents.laws if law.active]
    assert len(active) == 1 and active[0].segment_count == 1 and not contents.laws[-1].active
    assert active[0].target_a_km == 7078.0  # orbit_raising, from the shipped send_goal.yaml
