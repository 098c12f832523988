"""The graph against its transport ceiling, in one run (issue: composed nodes).

Prints, in this order: the ceiling benchmark's table (``bench_lockstep_floor.py``: the graph's
messages and QoS, no physics), then for each case the separated graph (four processes) and the
composed graph (one process, ``edt transfer --compose``), both with the bag recorded: steps,
wall time of the flight, lockstep steps per second, the ratio to the ceiling with the same
readers (plant + controller + recorder + guidance-like reader), and the load average when each
figure was taken (other work on the machine slows every figure down). Every process runs with
the discovery range of edt_tools.graph.dds_network in a domain no test session holds (tests/ros_domains.py).

Run: ``python benchmarks/bench_composed.py [--cases orbit_raising,landsat] [--control-period S]
[--ceiling-steps N] [--repeats K] [--modes separated,composed]`` in a shell that sourced
ros2_ws/env.sh. Landsat at 10 s is the 302,804-step transfer of the goals (composed: at least
6,000 steps/s and 55 s; separated: at least 0.9 of the ceiling).
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import bench_lockstep_floor
import ros_domains  # tests/ros_domains.py, on the path through bench_lockstep_floor
from edt_tools.graph.dds_network import with_discovery_range

CEILING_VARIANT = "+ recorder + guidance-like reader"
"""The ceiling row with the graph's readers: the one the separated graph is compared with."""
MODES = {"separated": [], "composed": ["--compose"]}


def fly(case: str, segments: int, period_s: float, mode: str) -> dict:
    """``edt transfer`` of ``case`` in ``mode`` with a bag; the JSON result."""
    with tempfile.TemporaryDirectory(prefix="edt_bench_") as tmp:
        out = Path(tmp) / "result.json"
        cmd = [sys.executable, "-m", "edt_tools", "transfer", "--scenario", case, "--segments",
               str(segments), "--control-period", str(period_s), "--json", str(out), "--run-dir",
               str(Path(tmp) / "run"), "--bag", str(Path(tmp) / "bag"), "--quiet", *MODES[mode]]
        env = with_discovery_range(dict(os.environ, ROS_DOMAIN_ID=str(ros_domains.unique_domain())))
        proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(f"{case} {mode}: edt transfer exited {proc.returncode}: "
                               f"{proc.stderr.strip()[-500:]}")
        return json.loads(out.read_text())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", default="orbit_raising,landsat")
    parser.add_argument("--segments", type=int, default=5)
    parser.add_argument("--control-period", type=float, default=10.0)
    parser.add_argument("--ceiling-steps", type=int, default=20000)
    parser.add_argument("--repeats", type=int, default=3, help="runs of each ceiling variant")
    parser.add_argument("--modes", default="separated,composed")
    args = parser.parse_args()
    table = bench_lockstep_floor.print_table(args.ceiling_steps, args.repeats)
    ceiling = statistics.median(table[CEILING_VARIANT])
    print(f"\nceiling with the graph's readers ({CEILING_VARIANT}): median {ceiling:,.0f} round trips/s")
    print(f"control period {args.control_period:g} s, {args.segments} segments, bag recorded")
    print(f"{'case':<16}{'mode':<11}{'steps':>9}{'wall s':>9}{'steps/s':>9}{'x ceiling':>11}"
          f"{'load 1 min':>12}")
    for case in args.cases.split(","):
        for mode in args.modes.split(","):
            data = fly(case, args.segments, args.control_period, mode)
            rate = data["steps_per_s"]
            print(f"{case:<16}{mode:<11}{data['steps']:>9}{data['wall_s']:>9.1f}{rate:>9,.0f}"
                  f"{rate / ceiling:>11.2f}{os.getloadavg()[0]:>12.1f}", flush=True)


if __name__ == "__main__":
    main()
