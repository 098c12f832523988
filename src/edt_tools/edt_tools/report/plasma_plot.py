"""The report's plasma plot (``edt report``, docs/plasma.md): over the day drawn, the current the
controller commanded against the one the plant delivered, and the truth's electron density."""

from pathlib import Path

import numpy as np

from edt_tools.report.plasma_shortfall import PlasmaFigures, PlasmaSteps, day_caption, drawn_day
from edt_tools.report.plot_defaults import DEFAULT_MAX_POINTS
from edt_tools.report.transfer_plots import envelope


def plot_plasma(p: PlasmaSteps, f: PlasmaFigures, t0_s: float, path: Path, title: str = "",
                max_points: int = DEFAULT_MAX_POINTS) -> None:
    from matplotlib.figure import Figure

    day = drawn_day(p, t0_s)
    if not np.any(day):
        day = np.ones(len(p.t_s), dtype=bool)
    t_h = (p.t_s[day] - t0_s) / 3600.0
    fig = Figure(figsize=(10.0, 6.4), dpi=110, layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(3, 2))
    for values, colour, lw, label in ((p.commanded_a[day], "0.55", 0.9, "commanded (TetherCurrent)"),
                                      (p.delivered_a[day], "C0", 0.6, "delivered (OrbitalElements)")):
        tt, yy = envelope(t_h, values, max_points)
        top.plot(tt, yy, color=colour, lw=lw, label=label)
    short = p.short()[day]
    if np.any(short):
        top.plot(t_h[short], p.delivered_a[day][short], ".", color="C3", ms=2, label="short steps")
    top.set_ylabel("tether current I [A]")
    top.grid(True, lw=0.3, alpha=0.6)
    top.legend(loc="upper right", fontsize=8, ncols=3)
    tt, yy = envelope(t_h, p.density_m3[day], max_points)
    bottom.semilogy(tt, yy, color="C2", lw=0.7)
    bottom.set_ylabel("electron density [m^-3]")
    bottom.set_xlabel("time from the first segment's start [h]")
    bottom.grid(True, which="both", lw=0.3, alpha=0.6)
    fig.suptitle(f"Current commanded and delivered{': ' + title if title else ''}\n{day_caption(f)}\n"
                 f"whole flight: {100.0 * f.short_share:.1f} % of the steps short, "
                 f"{100.0 * f.undelivered_share:.1f} % of the commanded charge not delivered", fontsize=10)
    fig.savefig(path)
