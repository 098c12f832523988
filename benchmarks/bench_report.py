"""How long ``edt report`` takes on a 300,000-step bag (Landsat at 10 s is 302,804 steps).

Prints the wall time of reading the bag and writing the plots and summary.md (the test
tests/report/test_report.py checks the numbers of the same report, not its time).

Run: ``python benchmarks/bench_report.py [STEPS]`` in a ROS shell (``source ros2_ws/env.sh``).
"""

import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "report"))

from edt_tools.report.transfer_report import write_report  # noqa: E402
from synthetic_bag import write_synthetic_bag  # noqa: E402


def main() -> None:
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 300_000
    with tempfile.TemporaryDirectory() as tmp:
        info = write_synthetic_bag(Path(tmp) / "bag", steps)
        t0 = time.perf_counter()
        summary, _ = write_report(Path(tmp) / "bag", Path(tmp) / "report")
        wall = time.perf_counter() - t0
    print(f"edt report of {info['steps']} steps ({summary.steps} read): {wall:.1f} s "
          f"(load average {os.getloadavg()[0]:.1f})")


if __name__ == "__main__":
    main()
