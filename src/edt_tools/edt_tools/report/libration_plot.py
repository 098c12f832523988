"""``python -m edt_tools.report.libration_plot RESULT_JSON [OUT_PNG]``: the librating tether of a flight.

Reads the ``libration`` block of a result written by ``edt simulate --json`` (a librating truth,
``docs/libration.md``) and draws, against time, the truth's pitch and roll with the envelope as
dashed lines, and the law's current against the shaped one with the share withheld in the title.
"""

import json
import sys
from pathlib import Path

import numpy as np


def plot_libration(figures: dict, path: Path) -> None:
    """Pitch and roll against the envelope, and the nominal and shaped current, into ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    series = figures["series"]
    t_h = np.asarray(series["t_s"], dtype=float) / 3600.0
    fig, axes = plt.subplots(3, 1, figsize=(8.0, 7.0), sharex=True)
    envelope = figures.get("envelope_deg")
    for ax, key, label, limit in ((axes[0], "pitch_deg", "pitch [deg]", envelope and envelope[0]),
                                  (axes[1], "roll_deg", "roll [deg]", envelope and envelope[1])):
        ax.plot(t_h, series[key], lw=0.6)
        if limit:
            for sign in (-1, 1):
                ax.axhline(sign * limit, color="tab:red", linestyle="--", lw=0.8)
        ax.set_ylabel(label)
    axes[2].plot(t_h, series["nominal_A"], lw=0.5, color="0.6", label="law (nominal)")
    axes[2].plot(t_h, series["shaped_A"], lw=0.5, color="tab:blue", label="shaped (flown)")
    axes[2].set_ylabel("current [A]")
    axes[2].set_xlabel("time [h]")
    axes[2].legend(loc="upper right", fontsize=8)
    axes[0].set_title(f"max |pitch| {figures['max_abs_pitch_deg']:.2f} deg, max |roll| "
                      f"{figures['max_abs_roll_deg']:.2f} deg; current withheld "
                      f"{100.0 * figures['withheld_share']:.1f} %", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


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
