"""``python -m edt_tools.report.libration_plot RESULT_JSON [OUT_PNG]``: the librating tether of a flight.

The one drawing of a librating tether (docs/libration.md): against time, pitch and roll with the
envelope as dashed lines, the currents, and where it is known the share of the law's current
withheld so far. ``edt report`` draws a graph's bag with it (``libration_figures``); the command
line draws the ``libration`` block of a result written by ``edt simulate --json`` (the truth's
pitch and roll, the law's current against the shaped one).
"""

import json
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


@dataclass
class LibrationDrawing:
    """What :func:`draw_libration` draws; times in hours, angles in degrees."""

    t_h: np.ndarray
    pitch_deg: np.ndarray
    roll_deg: np.ndarray
    envelope_deg: tuple[float, float] | None
    """(pitch, roll) limits [deg]; None: no envelope drawn."""
    title: str
    currents: list[tuple[str, np.ndarray, np.ndarray, str]] = field(default_factory=list)
    """(label, t [h], current [A], colour) of each current drawn."""
    withheld: tuple[np.ndarray, np.ndarray] | None = None
    """(t [h], share of the law's current withheld so far [-]); None: no panel."""
    attitude_label: str = ""
    """What the pitch and roll are (the truth's, a measurement), in the angles' axis labels."""


def draw_libration(d: LibrationDrawing, path: Path) -> None:
    """Pitch and roll against the envelope, the currents and the share withheld, into ``path``."""
    from matplotlib.figure import Figure

    rows = 4 if d.withheld is not None else 3
    fig = Figure(figsize=(8.0, 2.0 + 1.7 * rows), dpi=90, layout="constrained")
    axes = fig.subplots(rows, 1, sharex=True)
    suffix = f" ({d.attitude_label})" if d.attitude_label else ""
    limits = d.envelope_deg or (None, None)
    for ax, values, label, limit in ((axes[0], d.pitch_deg, "pitch [deg]", limits[0]),
                                     (axes[1], d.roll_deg, "roll [deg]", limits[1])):
        ax.plot(d.t_h, values, lw=0.6, label=label.split()[0] + suffix)
        if limit:
            for sign in (-1, 1):
                ax.axhline(sign * limit, color="tab:red", linestyle="--", lw=0.8,
                           label="envelope" if sign > 0 else None)
        ax.set_ylabel(label)
        ax.legend(loc="upper right", fontsize=7)
    for label, t_h, current_a, colour in d.currents:
        axes[2].plot(t_h, current_a, lw=0.5, color=colour, label=label)
    axes[2].set_ylabel("current [A]")
    axes[2].legend(loc="upper right", fontsize=8)
    if d.withheld is not None:
        axes[3].plot(d.withheld[0], 100.0 * np.asarray(d.withheld[1]), lw=0.8, color="tab:orange")
        axes[3].set_ylabel("withheld so far [%]")
    axes[-1].set_xlabel("time [h]")
    axes[0].set_title(d.title, fontsize=9)
    fig.savefig(path)


def result_drawing(figures: dict) -> LibrationDrawing:
    """The drawing of the ``libration`` block of ``edt simulate --json``."""
    series = figures["series"]
    t_h = np.asarray(series["t_s"], dtype=float) / 3600.0
    envelope = figures.get("envelope_deg")
    return LibrationDrawing(
        t_h=t_h, pitch_deg=np.asarray(series["pitch_deg"]), roll_deg=np.asarray(series["roll_deg"]),
        envelope_deg=tuple(envelope) if envelope else None, attitude_label="truth",
        title=(f"max |pitch| {figures['max_abs_pitch_deg']:.2f} deg, max |roll| "
               f"{figures['max_abs_roll_deg']:.2f} deg; current withheld "
               f"{100.0 * figures['withheld_share']:.1f} %"),
        currents=[("law (nominal)", t_h, np.asarray(series["nominal_A"]), "0.6"),
                  ("shaped (flown)", t_h, np.asarray(series["shaped_A"]), "tab:blue")])


def plot_libration(figures: dict, path: Path) -> None:
    """The ``libration`` block of ``edt simulate --json`` drawn into ``path``."""
    draw_libration(result_drawing(figures), path)


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if not 1 <= len(args) <= 2:
        print(__doc__.splitlines()[0], file=sys.stderr)
        return 2
    data = json.loads(Path(args[0]).read_text())
    figures = data.get("libration")
    if not figures:
        print(f"{args[0]}: no libration block (the flight's truth does not librate)", file=sys.stderr)
        return 2
    out = Path(args[1]) if len(args) == 2 else Path(args[0]).with_suffix(".libration.png")
    plot_libration(figures, out)
    print(out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
