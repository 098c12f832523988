"""Progress of a long flight: a bar on a terminal, plain periodic lines otherwise."""

import sys
import time
from typing import TextIO


class Progress:
    """Sim time against the planned TOF, with an ETA from the wall-clock rate so far."""

    def __init__(self, quiet: bool = False, stream: TextIO = sys.stderr, line_period_s: float = 10.0) -> None:
        self.quiet = quiet
        self.stream = stream
        self.tty = stream.isatty()
        self.line_period_s = line_period_s
        self.t0 = time.monotonic()
        self.last_print = -1e9

    def update(self, elapsed_sim_s: float, planned_total_s: float, segment: int, segments: int) -> None:
        if self.quiet or planned_total_s <= 0.0:
            return
        now = time.monotonic()
        if now - self.last_print < (0.2 if self.tty else self.line_period_s):
            return
        self.last_print = now
        frac = min(1.0, max(0.0, elapsed_sim_s / planned_total_s))
        wall = now - self.t0
        eta = wall * (1.0 - frac) / frac if frac > 0 else float("nan")
        text = (f"sim {elapsed_sim_s / 3600.0:8.2f} h of {planned_total_s / 3600.0:.2f} h "
                f"({100 * frac:5.1f} %)  segment {segment + 1}/{segments}  ETA {eta:5.1f} s")
        if self.tty:
            width = 30
            filled = int(width * frac)
            self.stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {text}")
        else:
            self.stream.write(text + "\n")
        self.stream.flush()

    def close(self) -> None:
        if self.tty and not self.quiet and self.last_print > 0:
            self.stream.write("\n")
            self.stream.flush()
