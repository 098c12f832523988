"""The graph against its transport ceiling, in one run (issue: composed nodes).

Prints, in this order: the ceiling benchmark's table (``bench_lockstep_floor.py``: the graph's
messages, QoS and DDS set-up, no physics; ``--ceiling-dds default`` runs it on Fast DDS's default
transports instead, as it ran before it took the graph's), then for each case the separated graph
(four processes) and the composed graph (one process, ``edt transfer --compose``), both with the
bag recorded: steps, wall time of the flight, lockstep steps per second, the ratio to the ceiling
with the same readers (plant + controller + recorder + guidance-like reader), and the load
average when each figure was taken (other work on the machine slows every figure down).

The lockstep rate of this 2-vCPU VM drifts by 10-20 % from one minute to the next, so each
separated flight is bracketed: the ceiling with the graph's readers is run just before and just
after it, and the flight's ratio is to the mean of those two (``--pairs`` flights of each case;
the median ratio is printed last). Every process runs with the discovery range of
edt_tools.graph.dds_network in a domain no test session holds (tests/ros_domains.py).

Run: ``python benchmarks/bench_composed.py [--cases orbit_raising,landsat] [--control-period S]
[--ceiling-steps N] [--repeats K] [--pairs P] [--modes separated,composed] [--ceiling-dds D]``
in a shell that sourced ros2_ws/env.sh (``make bench-composed``). Landsat at 10 s is the
302,804-step transfer of the goals (composed: at least 6,000 steps/s and 55 s; separated: at
least 0.9 of the ceiling).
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


def bracketed_ceiling(steps: int, dds: str) -> float:
    """One run of the ceiling with the graph's readers [round trips/s]."""
    extra = bench_lockstep_floor.VARIANTS[CEILING_VARIANT]
    return bench_lockstep_floor.run_variant(extra, steps, ros_domains.unique_domain(), dds)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", default="orbit_raising,landsat")
    parser.add_argument("--segments", type=int, default=5)
    parser.add_argument("--control-period", type=float, default=10.0)
    parser.add_argument("--ceiling-steps", type=int, default=20000)
    parser.add_argument("--repeats", type=int, default=3, help="runs of each ceiling variant")
    parser.add_argument("--pairs", type=int, default=3, help="bracketed separated flights of each case")
    parser.add_argument("--modes", default="separated,composed")
    parser.add_argument("--ceiling-dds", choices=bench_lockstep_floor.DDS_SETUPS, default="graph",
                        help="the ceiling on the graph's DDS set-up (default) or on Fast DDS's "
                        "default transports (shared memory, which the graph does not use)")
    args = parser.parse_args()
    table = bench_lockstep_floor.print_table(args.ceiling_steps, args.repeats, args.ceiling_dds)
    ceiling = statistics.median(table[CEILING_VARIANT])
    print(f"\nceiling with the graph's readers ({CEILING_VARIANT}): median {ceiling:,.0f} round trips/s")
    print(f"control period {args.control_period:g} s, {args.segments} segments, bag recorded; a separated "
          f"flight's ceiling is the mean of the runs just before and after it")
    print(f"{'case':<16}{'mode':<11}{'steps':>9}{'wall s':>9}{'steps/s':>9}{'ceiling':>9}{'x ceiling':>11}"
          f"{'load 1 min':>12}")
    ratios: dict[str, list[float]] = {}
    for case in args.cases.split(","):
        for mode in args.modes.split(","):
            separated = mode == "separated"
            for _ in range(args.pairs if separated else 1):
                before = bracketed_ceiling(args.ceiling_steps, args.ceiling_dds) if separated else ceiling
                data = fly(case, args.segments, args.control_period, mode)
                after = bracketed_ceiling(args.ceiling_steps, args.ceiling_dds) if separated else ceiling
                here = (before + after) / 2
                rate = data["steps_per_s"]
                ratios.setdefault(f"{case} {mode}", []).append(rate / here)
                print(f"{case:<16}{mode:<11}{data['steps']:>9}{data['wall_s']:>9.1f}{rate:>9,.0f}"
                      f"{here:>9,.0f}{rate / here:>11.2f}{os.getloadavg()[0]:>12.1f}", flush=True)
    print("\nmedian ratio to the ceiling: " + ", ".join(
        f"{name} {statistics.median(values):.2f} ({len(values)} flights)" for name, values in ratios.items()))


if __name__ == "__main__":
    main()
