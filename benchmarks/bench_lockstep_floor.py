"""The lockstep ceiling of rclpy + Fast DDS here, without any edt computation (issue: graph).

Two processes play the plant and the controller with the graph's own message types and QoS:
"plant" publishes an ``OrbitalElements`` with the step number and waits for the
``TetherCurrent`` that answers it; "controller" answers each one at once. Both spin the events
executor, as the real plant and controller do. Variants add what the real graph has besides:
a recorder-like process that takes both topics raw by polling, and a third reader (the
guidance's). The printed round trips per second are the most the edt graph could reach with
no physics, no law and no integration at all.

Every process runs on this machine's loopback only (edt_tools.graph.dds_network), in a domain
of its own.
Run: ``python benchmarks/bench_lockstep_floor.py [--steps N] [--repeats K]`` in a shell that
sourced ros2_ws/env.sh.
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

ROLE_CODE = r'''
import signal, sys, time, rclpy
signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
from edt_msgs.msg import OrbitalElements, TetherCurrent
from edt_ros.ros_common import (CURRENT_TOPIC, ELEMENTS_TOPIC, STEP_QOS, PolledGroup, fast_executor,
                                polled_callback, take_all)
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
role, steps, readers = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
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
    while pub.get_subscription_count() < readers:
        executor.spin_once(timeout_sec=0.05)
    time.sleep(0.5)
    pub.publish(OrbitalElements(step=0))
    while state["step"] <= steps:
        executor.spin_once(timeout_sec=1.0)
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


def run_variant(extra: list[str], steps: int, domain: int) -> float:
    env = with_discovery_range(dict(os.environ, ROS_DOMAIN_ID=str(domain)))
    readers = 1 + len(extra)
    others = [subprocess.Popen([sys.executable, "-c", ROLE_CODE, role, str(steps), str(readers)], env=env)
              for role in ["controller", *extra]]
    try:
        plant = subprocess.run([sys.executable, "-c", ROLE_CODE, "plant", str(steps), str(readers)],
                               env=env, capture_output=True, text=True, timeout=600)
        if plant.returncode != 0:
            raise RuntimeError(plant.stderr[-1000:])
        return float(plant.stdout.split()[-1])
    finally:
        for proc in others:
            proc.terminate()
        for proc in others:
            proc.wait(timeout=20)


def print_table(steps: int, repeats: int) -> dict[str, list[float]]:
    """Run every variant ``repeats`` times, print the table; the round trips/s of each run."""
    print(f"{steps} lockstep round trips per run, {repeats} runs; load average "
          f"{os.getloadavg()[0]:.1f} at the start")
    print(f"{'variant':<36}{'round trips/s (each run)':>40}")
    table = {}
    for name, extra in VARIANTS.items():
        rates = [run_variant(extra, steps, ros_domains.unique_domain()) for _ in range(repeats)]
        table[name] = rates
        print(f"{name:<36}{', '.join(f'{r:,.0f}' for r in rates):>40}")
        time.sleep(0.5)
    print(f"load average {os.getloadavg()[0]:.1f} at the end")
    return table


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print_table(args.steps, args.repeats)


if __name__ == "__main__":
    main()
