"""The plasma's shortfall in a graph's bag (``edt report``; docs/plasma.md): per control step the
current the controller commanded against the current the plant delivered, the density the truth
used, the shares short, and the section of ``summary.md``.

Step k's command is its ``TetherCurrent.current_a``; what the plant delivered over that period is
``OrbitalElements.current_a`` of step k + 1 (the truth's supply within its current and power limits
and the plasma's cap), and ``OrbitalElements.electron_density_m3`` of step k + 1 the truth's density at
the period's start (0 without an ionosphere: a bag whose densities are all 0 has no plasma).
"""

from dataclasses import dataclass

import numpy as np

from edt_tools.bag_io.reader import BagContents
from edt_tools.bag_io.steps import first_of_each_step

SHORT_TOLERANCE_A = 1e-9
"""A step is short when |delivered| < |commanded| - this [A]: an uncapped step delivers its command."""
DAY_S = 86400.0


@dataclass
class PlasmaSteps:
    """One entry per commanded period whose end the bag holds, in step order."""

    t_s: np.ndarray
    """Start of the period (the command's stamp) [s of sim time]."""
    period_s: np.ndarray
    commanded_a: np.ndarray
    delivered_a: np.ndarray
    density_m3: np.ndarray

    def short(self) -> np.ndarray:
        return np.abs(self.delivered_a) < np.abs(self.commanded_a) - SHORT_TOLERANCE_A


def plasma_steps(bag: BagContents) -> PlasmaSteps | None:
    """The bag's commanded and delivered currents per step (None without plasma in the bag, or without
    a commanded period whose end it holds)."""
    density = bag.electron_density_m3
    if not len(density) or not np.any(density > 0.0):
        return None
    cmd = first_of_each_step(bag.current_step)
    el = first_of_each_step(bag.elements_step)
    # the densities are read from elements_truth with a navigation sensor, from elements without
    density_steps = bag.truth_step if len(bag.truth_step) else bag.elements_step
    dens = first_of_each_step(density_steps)
    ends = np.intersect1d(bag.elements_step[el], density_steps[dens])
    steps = np.intersect1d(bag.current_step[cmd], ends - 1)
    if not len(steps):
        return None
    at_cmd = cmd[np.searchsorted(bag.current_step[cmd], steps)]
    at_end = el[np.searchsorted(bag.elements_step[el], steps + 1)]
    at_dens = dens[np.searchsorted(density_steps[dens], steps + 1)]
    return PlasmaSteps(t_s=bag.current_t_s[at_cmd], period_s=bag.control_period_s[at_end],
                       commanded_a=bag.current_a[at_cmd], delivered_a=bag.elements_current_a[at_end],
                       density_m3=density[at_dens])


@dataclass
class PlasmaFigures:
    steps: int
    short_steps: int
    short_share: float
    """Share of the steps that delivered less than commanded [-]."""
    commanded_charge_a_s: float
    """Sum of |commanded| times the period [A s]."""
    delivered_charge_a_s: float
    undelivered_share: float
    """1 - delivered / commanded charge: the share of the commanded charge not delivered [-]."""
    density_min_m3: float
    density_median_m3: float
    density_max_m3: float
    day_start_h: float
    day_end_h: float
    """The day drawn, in hours from the first segment's start (the whole flight when shorter)."""

    def to_json(self) -> dict:
        return dict(self.__dict__)


def drawn_day(p: PlasmaSteps, t0_s: float) -> np.ndarray:
    """The steps of the day drawn: the flight's first 24 h from ``t0_s`` (all of a shorter flight)."""
    return (p.t_s >= t0_s - 1e-9) & (p.t_s < t0_s + DAY_S)


def plasma_figures(p: PlasmaSteps, t0_s: float) -> PlasmaFigures:
    short = p.short()
    asked = float(np.sum(np.abs(p.commanded_a) * p.period_s))
    given = float(np.sum(np.abs(p.delivered_a) * p.period_s))
    day = drawn_day(p, t0_s)
    if not np.any(day):
        day = np.ones(len(short), dtype=bool)
    start_s, end_s = p.t_s[day][0], p.t_s[day][-1] + p.period_s[day][-1]
    return PlasmaFigures(
        steps=len(short), short_steps=int(np.count_nonzero(short)),
        short_share=float(np.mean(short)) if len(short) else 0.0,
        commanded_charge_a_s=asked, delivered_charge_a_s=given,
        undelivered_share=1.0 - given / asked if asked > 0.0 else 0.0,
        density_min_m3=float(np.min(p.density_m3)), density_median_m3=float(np.median(p.density_m3)),
        density_max_m3=float(np.max(p.density_m3)),
        day_start_h=(float(start_s) - t0_s) / 3600.0, day_end_h=(float(end_s) - t0_s) / 3600.0)


def day_caption(f: PlasmaFigures) -> str:
    span = f.day_end_h - f.day_start_h
    which = ("the flight's first day" if span >= DAY_S / 3600.0 - 1e-6
             else f"the whole flight ({span:.1f} h, shorter than a day)")
    return f"{which}: {f.day_start_h:.1f}-{f.day_end_h:.1f} h from the first segment's start"


def plasma_markdown(f: PlasmaFigures, image: str) -> str:
    """The ``Plasma`` section of ``summary.md``."""
    lines = ["", "## Plasma: the current commanded and delivered", "",
             "Per control step, the controller's command (`TetherCurrent.current_a`) against the current "
             "the plant delivered over that period (`OrbitalElements.current_a` of the next step) and the "
             "truth's electron density at its start (`OrbitalElements.electron_density_m3`). A step is "
             f"short when abs(delivered) < abs(commanded) - {SHORT_TOLERANCE_A:g} A.", "",
             "| figure | value |", "|---|---:|",
             f"| steps | {f.steps} |",
             f"| steps short (delivered < commanded) | {f.short_steps} |",
             f"| share of the steps short | {f.short_share:.4f} |",
             f"| commanded charge sum abs(I) dt [A s] | {f.commanded_charge_a_s:.1f} |",
             f"| delivered charge [A s] | {f.delivered_charge_a_s:.1f} |",
             f"| share of the commanded charge not delivered | {f.undelivered_share:.4f} |",
             f"| electron density min / median / max [m^-3] | {f.density_min_m3:.3g} / "
             f"{f.density_median_m3:.3g} / {f.density_max_m3:.3g} |",
             "", f"Drawn: {day_caption(f)}.", "", f"![plasma]({image})"]
    return "\n".join(lines) + "\n"
