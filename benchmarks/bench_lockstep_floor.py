"""The lockstep ceiling of rclpy + Fast DDS here, without any edt computation (issue: graph).

Two processes play the plant and the controller with the graph's own message types and QoS:
"plant" publishes an ``OrbitalElements`` with the step number and waits for the
``TetherCurrent`` that answers it; "controller" answers each one at once. Both spin the events
executor, as the real plant and controller do. Variants add what the real graph has besides:
a recorder-like process that takes both topics raw by polling, and a third reader (the
guidance's). The printed round trips per second are the most the edt graph could reach with
no physics, no law and no integration at all.

Every process runs on this machine's loopback only (edt_tools.graph.dds_network), in a domain
of its own, with the DDS set-up the graph's nodes get from ``edt transfer`` (its Fast DDS profile
and transports: ``transfer.graph_environment``, ``processes.with_fast_dds_profile``), so that the
ceiling is that of the graph's own transport. A run that stalls (a lost first message before the
match settled) re-sends its pending step every ``STALL_S``, as the real plant does, and a run is
ended after ``RUN_TIMEOUT_S`` with an error that says so.
Run: ``python benchmarks/bench_lockstep_floor.py [--steps N] [--repeats K] [--dds graph|default]``
in a shell that sourced ros2_ws/env.sh.
"""

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import ros_domains  # noqa: E402  (tests/ros_domains.py: a domain no test session holds)
from edt_tools.graph.dds_network import with_discovery_range  # noqa: E402
from edt_tools.graph.processes import with_fast_dds_profile  # noqa: E402
from edt_tools.graph.transfer import graph_environment  # noqa: E402

STALL_S = 1.0
"""Wall time without an answer after which the plant role sends its pending step again [s]."""
RUN_TIMEOUT_S = 300.0
"""Longest a role process may run [s]; the plant role ends itself then (exit 1, naming its step)."""

ROLE_CODE = r'''
import signal, sys, time, rclpy
signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
from edt_msgs.msg import OrbitalElements, TetherCurrent
from edt_ros.ros_common import (CURRENT_TOPIC, ELEMENTS_TOPIC, STEP_QOS, PolledGroup, fast_executor,
                                polled_callback, take_all)
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
role, steps, readers = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
stall_s, deadline = float(sys.argv[4]), time.monotonic() + float(sys.argv[5])
rclpy.init(signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
node = Node(role)
if role == "plant":
    pub = node.create_publisher(OrbitalElements, ELEMENTS_TOPIC, STEP_QOS)
    state = {"step": 0, "t0": 0.0}
    def on_current(msg):
        if msg.step != state["step"]:
            return
        state["step"] += 1
        if state["step"] == 1:
            state["t0"] = time.perf_counter()
        if state["step"] <= steps:
            pub.publish(OrbitalElements(step=state["step"]))
    node.create_subscription(TetherCurrent, CURRENT_TOPIC, on_current, STEP_QOS)
    executor = fast_executor()
    executor.add_node(node)
    while pub.get_subscription_count() < readers and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    time.sleep(0.5)
    pub.publish(OrbitalElements(step=0))
    seen = (0, time.monotonic())
    while state["step"] <= steps:
        executor.spin_once(timeout_sec=stall_s)
        now = time.monotonic()
        if now > deadline:
            sys.exit(f"plant: stalled at step {state['step']} of {steps}")
        if state["step"] != seen[0]:
            seen = (state["step"], now)
        elif now - seen[1] > stall_s:  # no answer: send the pending step again
            pub.publish(OrbitalElements(step=state["step"]))
            seen = (state["step"], now)
    print(f"{(steps - 1) / (time.perf_counter() - state['t0']):.0f}", flush=True)
elif role == "controller":
    pub = node.create_publisher(TetherCurrent, CURRENT_TOPIC, STEP_QOS)
    def on_elements(msg):
        pub.publish(TetherCurrent(step=msg.step, current_a=1.0))
    node.create_subscription(OrbitalElements, ELEMENTS_TOPIC, on_elements, STEP_QOS)
    executor = fast_executor()
    executor.add_node(node)
    while True:
        executor.spin_once(timeout_sec=1.0)
else:  # a polled reader of both topics, raw, like the recorder (role "recorder") or the guidance
    group = PolledGroup()
    subs = [node.create_subscription(t, n, polled_callback, STEP_QOS, raw=True, callback_group=group)
            for t, n in ((OrbitalElements, ELEMENTS_TOPIC), (TetherCurrent, CURRENT_TOPIC))]
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    while True:
        executor.spin_once(timeout_sec=0.01)
        for sub in subs:
            take_all(sub)
'''

VARIANTS = {
    "plant + controller": [],
    "+ recorder (polled, raw)": ["recorder"],
    "+ recorder + guidance-like reader": ["recorder", "guidance"],
}


DDS_SETUPS = ("graph", "default")
"""``graph``: the environment ``edt transfer`` gives its nodes (its Fast DDS profile: UDPv4 on
127.0.0.1 only); ``default``: Fast DDS's own transports (shared memory and UDPv4), which the graph
does not use: what this benchmark ran on before it took the graph's (for comparison)."""


def dds_environment(dds: str, domain: int) -> dict[str, str]:
    """The role processes' environment for DDS set-up ``dds`` (:data:`DDS_SETUPS`) in ``domain``."""
    if dds == "graph":
        return with_fast_dds_profile(graph_environment() | {"ROS_DOMAIN_ID": str(domain)})
    if dds == "default":
        env = with_discovery_range(dict(os.environ, ROS_DOMAIN_ID=str(domain)))
        for name in ("FASTDDS_DEFAULT_PROFILES_FILE", "FASTDDS_BUILTIN_TRANSPORTS"):
            env.pop(name, None)
        return env
    raise ValueError(f"dds: must be one of {', '.join(DDS_SETUPS)}, got {dds!r}")


def run_variant(extra: list[str], steps: int, domain: int, dds: str = "graph") -> float:
    env = dds_environment(dds, domain)
    args = [str(steps), str(1 + len(extra)), str(STALL_S), str(RUN_TIMEOUT_S)]
    others = [subprocess.Popen([sys.executable, "-c", ROLE_CODE, role, *args], env=env)
              for role in ["controller", *extra]]
    try:
        try:
            plant = subprocess.run([sys.executable, "-c", ROLE_CODE, "plant", *args], env=env,
                                   capture_output=True, text=True, timeout=RUN_TIMEOUT_S + 30)
        except subprocess.TimeoutExpired:
            raise RuntimeError(f"ceiling run {extra}: the plant role did not end in "
                               f"{RUN_TIMEOUT_S + 30:.0f} s") from None
        if plant.returncode != 0:
            raise RuntimeError(f"ceiling run {extra}: plant role exited {plant.returncode}: "
                               f"{plant.stderr.strip()[-1000:]}")
        return float(plant.stdout.split()[-1])
    finally:
        for proc in others:
            proc.terminate()
        for proc in others:
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()


def print_table(steps: int, repeats: int, dds: str = "graph") -> dict[str, list[float]]:
    """Run every variant ``repeats`` times, print the table; the round trips/s of each run."""
    print(f"{steps} lockstep round trips per run, {repeats} runs, DDS set-up {dds!r}; load average "
          f"{os.getloadavg()[0]:.1f} at the start")
    print(f"{'variant':<36}{'round trips/s (each run)':>40}")
    table = {}
    for name, extra in VARIANTS.items():
        rates = [run_variant(extra, steps, ros_domains.unique_domain(), dds) for _ in range(repeats)]
        table[name] = rates
        print(f"{name:<36}{', '.join(f'{r:,.0f}' for r in rates):>40}")
        time.sleep(0.5)
    print(f"load average {os.getloadavg()[0]:.1f} at the end")
    return table


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--dds", choices=DDS_SETUPS, default="graph",
                        help="the graph's DDS set-up (default) or Fast DDS's default transports")
    args = parser.parse_args()
    print_table(args.steps, args.repeats, args.dds)


if __name__ == "__main__":
    main()
