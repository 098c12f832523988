"""The plots of a transfer report (the paper's Figs. 3-6), decimated for drawing only: a min/max
envelope per pixel-sized bin keeps every short-period extreme."""

import math
from pathlib import Path

import numpy as np
from edt_core.physics.constants import MU_EARTH_KM3_S2
from edt_core.physics.elements import keplerian_period_s

from edt_tools.bag_io.reader import BagContents
from edt_tools.report.plot_defaults import DEFAULT_MAX_POINTS
from edt_tools.report.transfer_summary import COEFFICIENTS, ELEMENT_ROWS, Summary


def envelope(t: np.ndarray, y: np.ndarray, max_points: int = DEFAULT_MAX_POINTS
             ) -> tuple[np.ndarray, np.ndarray]:
    """At most about ``max_points`` points that draw like the full series: per bin its minimum
    and maximum in time order (so every short-period extreme stays), plus the first and last
    points. For plotting only."""
    n = len(y)
    if n <= max_points:
        return t, y
    bins = max(1, (max_points - 2) // 2)
    k = math.ceil(n / bins)
    pad = bins * k - n
    yp = np.concatenate([y, np.full(pad, y[-1])]).reshape(bins, k)
    tp = np.concatenate([t, np.full(pad, t[-1])]).reshape(bins, k)
    imin, imax = yp.argmin(axis=1), yp.argmax(axis=1)
    lo, hi = np.minimum(imin, imax), np.maximum(imin, imax)
    rows = np.arange(bins)
    tt = np.column_stack([tp[rows, lo], tp[rows, hi]]).ravel()
    yy = np.column_stack([yp[rows, lo], yp[rows, hi]]).ravel()
    return np.concatenate([[t[0]], tt, [t[-1]]]), np.concatenate([[y[0]], yy, [y[-1]]])


def running_mean(y: np.ndarray, window: int) -> tuple[slice, np.ndarray]:
    """Centered moving average over ``window`` samples where the whole window exists: the slice
    of ``y`` it covers and the averages."""
    n = len(y)
    if window <= 1 or n < window:
        return slice(0, n), y.copy()
    c = np.concatenate([[0.0], np.cumsum(y)])
    means = (c[window:] - c[:-window]) / window
    start = window // 2
    return slice(start, start + len(means)), means


def _figure(width: float, height: float):
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), dpi=110, layout="constrained")


def _segment_lines(ax, s: Summary, scale: float) -> None:
    for law in s.laws[1:]:
        ax.axvline(law["t_start_s"] / scale, color="0.6", lw=0.8, ls=":", zorder=1)


def plot_elements(bag: BagContents, s: Summary, path: Path, max_points: int) -> None:
    t_h = (bag.elements_t_s - s.t0_s) / 3600.0
    fig = _figure(10.0, 11.0)
    axes = fig.subplots(5, 1, sharex=True)
    series = [bag.elements[:, 0], bag.elements[:, 1], np.degrees(bag.elements[:, 2]),
              np.degrees(np.unwrap(bag.elements[:, 3])), np.degrees(np.unwrap(bag.elements[:, 4]))]
    rows = zip(axes, series, ELEMENT_ROWS, strict=True)
    for k, (ax, y, (key, label, unit, _fmt, _scale)) in enumerate(rows):
        tt, yy = envelope(t_h, y, max_points)
        ax.plot(tt, yy, color="C0", lw=0.6, label="osculating")
        if s.target is not None:
            target = s.target[key]
            f = s.final_index
            if k >= 3:  # the target on the unwrapped branch of the flown angle
                target += 360.0 * round((y[f] - target) / 360.0)
            ax.axhline(target, color="C3", ls="--", lw=1.2, label="target")
            ax.plot([t_h[f]], [y[f]], "o", color="C3", ms=4, label="final")
        _segment_lines(ax, s, 3600.0)
        ax.set_ylabel(f"{label} [{unit}]")
        ax.grid(True, lw=0.3, alpha=0.6)
        ax.ticklabel_format(axis="y", useOffset=False)
    axes[0].legend(loc="upper left", fontsize=8, ncols=3)
    axes[-1].set_xlabel("time [h]")
    title = "Osculating elements" + (f": {s.title}" if s.title else "")
    if s.error is not None:
        title += (f"\nfinal − target: a {s.error['a_km']:+.3f} km, e {s.error['e']:+.2e}, "
                  f"i {s.error['i_deg']:+.4f}°, Ω {s.error['raan_deg']:+.4f}°, ω {s.error['argp_deg']:+.3f}°")
    fig.suptitle(title, fontsize=11)
    fig.savefig(path)


def _limit_lines(ax, s: Summary) -> None:
    if s.current_limit_a is not None:
        for sign in (1, -1):
            ax.axhline(sign * s.current_limit_a, color="C3", ls="--", lw=1.0,
                       label="current limit" if sign > 0 else None)


def plot_current(bag: BagContents, s: Summary, path: Path, max_points: int) -> None:
    t_h = (bag.current_t_s - s.t0_s) / 3600.0
    fig = _figure(10.0, 4.2)
    ax = fig.subplots()
    if len(t_h):
        tt, yy = envelope(t_h, bag.current_a, max_points)
        ax.plot(tt, yy, color="C0", lw=0.4, label="commanded current")
        period = keplerian_period_s(s.initial["a_km"], MU_EARTH_KM3_S2)
        window = int(round(period / s.control_period_s)) if s.control_period_s else 1
        covered, mean = running_mean(bag.current_a, window)
        tm, ym = envelope(t_h[covered], mean, max_points)
        ax.plot(tm, ym, color="k", lw=1.4, label="one-orbit running mean")
    _limit_lines(ax, s)
    _segment_lines(ax, s, 3600.0)
    ax.set_xlabel("time [h]")
    ax.set_ylabel("tether current I [A]")
    ax.grid(True, lw=0.3, alpha=0.6)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), frameon=False, fontsize=8, ncols=3)
    ax.set_title("Tether current" + (f": {s.title}" if s.title else ""), fontsize=11)
    fig.savefig(path)


def plot_current_closeup(bag: BagContents, s: Summary, path: Path, orbits: float = 2.0) -> None:
    period = keplerian_period_s(s.initial["a_km"], MU_EARTH_KM3_S2)
    t = bag.current_t_s - s.t0_s
    keep = (t >= 0.0) & (t <= orbits * period)
    t_min = t[keep] / 60.0
    fig = _figure(10.0, 4.2)
    ax = fig.subplots()
    if len(t_min):
        dt_min = (s.control_period_s or 0.0) / 60.0
        # each command holds from its step's time for one control period
        tt = np.append(t_min, t_min[-1] + dt_min)
        ax.step(tt, np.append(bag.current_a[keep], bag.current_a[keep][-1]), where="post", color="C0",
                lw=1.0, label="commanded (held one control period)")
        ax.plot(t_min + dt_min / 2.0, bag.unclipped_current_a[keep], color="C1", lw=0.8, ls="--",
                label="law at mid-period, unclipped")
        sat = bag.saturated[keep]
        if np.any(sat):
            ax.plot(t_min[sat] + dt_min / 2.0, bag.current_a[keep][sat], ".", color="C3", ms=2,
                    label="saturated")
    _limit_lines(ax, s)
    ax.set_xlim(0.0, orbits * period / 60.0)
    ax.set_xlabel("time [min]")
    ax.set_ylabel("tether current I [A]")
    ax.grid(True, lw=0.3, alpha=0.6)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), frameon=False, fontsize=8, ncols=4)
    ax.set_title(f"Tether current, first {orbits:g} orbits (period {period / 60:.1f} min)"
                 + (f": {s.title}" if s.title else ""), fontsize=11)
    fig.savefig(path)


def plot_law(s: Summary, path: Path) -> None:
    fig = _figure(10.0, 4.6)
    ax = fig.subplots()
    n = len(s.laws)
    if n:
        x = np.arange(n)
        width = 0.8 / len(COEFFICIENTS)
        for c, name in enumerate(COEFFICIENTS):
            values = [law["X_A"][c] for law in s.laws]
            bars = ax.bar(x + (c - 2) * width, values, width, label=name, color=f"C{c}")
            if n <= 8:
                ax.bar_label(bars, labels=[f"{v:+.2f}" for v in values], fontsize=7, padding=2,
                             rotation=90)
        ax.set_xticks(x, [f"segment {law['segment']}\nfrom {law['t_start_s'] / 3600:.1f} h"
                          for law in s.laws])
    ax.axhline(0.0, color="k", lw=0.6)
    if s.current_limit_a is not None:
        ax.set_ylim(-1.15 * s.current_limit_a, 1.15 * s.current_limit_a)
    ax.set_ylabel("coefficient [A]")
    ax.grid(True, axis="y", lw=0.3, alpha=0.6)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), frameon=False, fontsize=8, ncols=5)
    ax.set_title("Current-law coefficients per segment (Eq. 11)" + (f": {s.title}" if s.title else ""),
                 fontsize=11)
    fig.savefig(path)
