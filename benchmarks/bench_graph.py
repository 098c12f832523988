"""Benchmark of the node graph (issue: graph): full transfers through ``edt transfer``.

For each paper case (5 segments, control period 10 s by default) it flies the transfer through
the graph (plant, guidance, controller and recorder in separate processes, bag recorded) and
in-process with ``edt simulate``'s sampled mode, and prints wall times and lockstep steps per
second. Every process runs on this machine's loopback only (edt_tools.graph.dds_network), in
its own domain.

Run: ``make bench-graph`` or, in a shell that sourced ros2_ws/env.sh,
``python benchmarks/bench_graph.py [--control-period S] [--cases a,b] [--no-bag]``.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from edt_tools.flight.engine import fly
from edt_tools.graph.dds_network import with_discovery_range
from edt_tools.inputs.scenario import load_scenario

CASES = ("orbit_raising", "inclination_change", "landsat")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--control-period", type=float, default=10.0)
    parser.add_argument("--cases", default=",".join(CASES))
    parser.add_argument("--segments", type=int, default=5)
    parser.add_argument("--no-bag", action="store_true")
    args = parser.parse_args()
    print(f"control period {args.control_period:g} s, {args.segments} segments, "
          f"{'no bag' if args.no_bag else 'bag recorded'}")
    print(f"{'case':<20}{'steps':>9}{'graph wall s':>14}{'steps/s':>10}{'simulate s':>12}"
          f"{'sim steps/s':>13}{'|da| km':>10}")
    for k, name in enumerate(args.cases.split(",")):
        t0 = time.perf_counter()
        ref = fly(load_scenario(name), segments=args.segments, control_period_s=args.control_period)
        sim_wall = time.perf_counter() - t0
        with tempfile.TemporaryDirectory(prefix="edt_bench_") as tmp:
            out = Path(tmp) / "result.json"
            cmd = [sys.executable, "-m", "edt_tools", "transfer", "--scenario", name, "--segments",
                   str(args.segments), "--control-period", str(args.control_period), "--json", str(out),
                   "--run-dir", str(Path(tmp) / "run"), "--quiet"]
            if not args.no_bag:
                cmd += ["--bag", str(Path(tmp) / "bag")]
            env = with_discovery_range(dict(os.environ, ROS_DOMAIN_ID=str(60 + k)))
            proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
            if proc.returncode != 0:
                print(f"{name}: edt transfer failed: {proc.stderr.strip()[-500:]}")
                continue
            data = json.loads(out.read_text())
        print(f"{name:<20}{data['steps']:>9}{data['wall_s']:>14.1f}{data['steps_per_s']:>10.0f}"
              f"{sim_wall:>12.2f}{ref.steps / sim_wall:>13.0f}"
              f"{abs(data['final']['a_km'] - ref.final[0]):>10.1e}")


if __name__ == "__main__":
    main()
