"""``edt report BAG_DIR [--out DIR]``: plots and a Markdown summary of a recorded transfer.

Reads a bag written by ``edt transfer --bag`` or by ``ros2 bag record`` of the edt topics (same
topics, same messages) and writes to the output folder:

- ``elements.png``: the osculating a, e, i, Omega, omega against time, the target marked and the
  segment starts drawn (the paper's Figs. 3 and 6);
- ``current.png``: the commanded tether current over the whole transfer with its one-orbit
  running mean and the current limit (Fig. 4);
- ``current_closeup.png``: the first two orbits, each control period's held current against the
  law's unclipped value (Fig. 5);
- ``law.png``: the current-law coefficients X1..X5 of every segment (Eq. 11);
- ``summary.md`` (and ``summary.json``): the final errors table (the bag's last elements minus
  the target of the laws), the run's parameters read from the law and elements messages, the laws,
  and the node parameter files of the run when they are found.

Plots are decimated for drawing only (min/max envelope per pixel-sized bin, which keeps every
short-period extreme); every number in the summary comes from the full-resolution messages.
"""

import json
import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from edt_core.guidance.onboard_model import PlantModel
from edt_core.guidance.segments import Target, element_errors
from edt_core.physics.constants import MU_EARTH_KM3_S2
from edt_ros.environment_parameters import ENVIRONMENT_PARAMETERS, model_from_parameters

from edt_tools.bag_io.health import read_health
from edt_tools.bag_io.reader import BagContents, BagError, read_bag
from edt_tools.bag_io.recovery import bag_is_complete, scan_mcap
from edt_tools.bag_io.typestore import edt_typestore
from edt_tools.flight import truth_errors
from edt_tools.flight.result_format import hours_minutes
from edt_tools.inputs import bounded_yaml
from edt_tools.inputs.output_paths import check_directory
from edt_tools.report.bag_files import BagFileError, check_bag_files
from edt_tools.report.health_timeline import health_markdown, plot_health
from edt_tools.report.plot_defaults import DEFAULT_MAX_POINTS

ELEMENT_ROWS = (
    # key, label, unit, format, scale from the message's units
    ("a_km", "a", "km", "{:.4f}", 1.0),
    ("e", "e", "-", "{:.6f}", 1.0),
    ("i_deg", "i", "deg", "{:.5f}", math.degrees(1.0)),
    ("raan_deg", "Ω", "deg", "{:.5f}", math.degrees(1.0)),
    ("argp_deg", "ω", "deg", "{:.4f}", math.degrees(1.0)),
)
OPTIONAL_LAW_FIELDS = ("guidance_mode", "overdrive")
"""CurrentLaw fields shown when the bag's messages have them."""
COEFFICIENTS = ("X1 (DC)", "X2 cos ν", "X3 sin ν", "X4 cos 2u", "X5 sin 2u")


class ReportError(RuntimeError):
    """The bag cannot be reported (no elements, unreadable)."""


@dataclass
class Summary:
    """The numbers of ``summary.md``; angles in degrees, errors final minus target."""

    bag: str
    title: str
    topics: dict[str, str]
    message_counts: dict[str, int]
    frame_id: str
    control_period_s: float | None
    steps: int
    t0_s: float
    flight_time_s: float
    initial: dict[str, float]
    final: dict[str, float]
    target: dict[str, float] | None
    error: dict[str, float] | None
    segments: int
    current_limit_a: float | None
    max_abs_current_a: float
    saturated_steps: int
    steps_without_law: int
    final_index: int = -1
    """Index of the final elements message in the bag (see :func:`final_index`)."""
    steps_after_end: int = 0
    """Control steps recorded after the final state (0 A, no law), not part of the transfer."""
    laws: list[dict] = field(default_factory=list)
    node_parameters: dict[str, dict] = field(default_factory=dict)
    error_kind: str = "osculating"
    """``osculating`` (final - target), or with the run's parameters of a J2 truth ``mean`` (the
    truth's mean elements against the target moved with its J2 drift), as ``edt transfer``."""

    def to_json(self) -> dict:
        return dict(self.__dict__)


# -- numbers -------------------------------------------------------------------------------------
def _elements_deg(el: np.ndarray) -> dict[str, float]:
    return {key: float(el[k]) * scale for k, (key, _l, _u, _f, scale) in enumerate(ELEMENT_ROWS)}


def _stamp_s(t) -> float:
    return t.sec + t.nanosec * 1e-9


def final_index(bag: BagContents) -> int:
    """Index of the transfer's final elements message: the state after the last command of an
    active law. Normally the bag's last elements message; when the controller timed out waiting
    for the end-of-transfer law and commanded 0 A, the plant flew extra steps after the end, which
    this excludes."""
    last = len(bag.elements) - 1
    if not len(bag.current_step) or not np.any(bag.law_active):
        return last
    after = bag.current_step[bag.law_active][-1] + 1
    match = np.nonzero(bag.elements_step == after)[0]
    return int(match[-1]) if len(match) else last


def true_elements(bag: BagContents, k: int, bag_path: str) -> tuple[np.ndarray, np.ndarray]:
    """The truth's (elements, inertial state) at the step of elements message ``k``: that message,
    or with a navigation sensor (``elements`` the measurement) the ``elements_truth`` message of
    its step."""
    if not len(bag.truth_elements):
        return bag.elements[k], bag.elements_state[k]
    match = np.nonzero(bag.truth_step == bag.elements_step[k])[0]
    if not len(match):
        raise ReportError(f"{bag_path}: elements_truth has no message of step {int(bag.elements_step[k])}")
    return bag.truth_elements[match[-1]], bag.truth_state[match[-1]]


def truth_of(node_parameters: dict[str, dict]) -> tuple[PlantModel, bool] | None:
    """The truth's model and whether its gravity has J2, from the run's plant parameters (None
    without them: the errors are then the osculating ones)."""
    p = node_parameters.get("plant")
    if not p or any(spec.name not in p for spec in ENVIRONMENT_PARAMETERS):
        return None
    return model_from_parameters(p), p["env_gravity"] == "j2"


def summarize(bag: BagContents, bag_path: str, title: str = "",
              node_parameters: dict[str, dict] | None = None) -> Summary:
    if len(bag.elements) == 0:
        raise ReportError(f"{bag_path}: no elements messages")
    active = [law for law in bag.laws if law.active]
    t0 = _stamp_s(active[0].segment_start) if active else float(bag.elements_t_s[0])
    first_k = int(np.searchsorted(bag.elements_t_s, t0 - 1e-9))
    first_k = min(first_k, len(bag.elements) - 1)
    final_k = final_index(bag)
    final, final_state = true_elements(bag, final_k, bag_path)
    target = error = None
    kind = truth_errors.OSCULATING
    if active:
        last = active[-1]
        tgt = np.array([last.target_a_km, last.target_e, last.target_inclination_rad,
                        last.target_raan_rad, last.target_argp_rad])
        truth = truth_of(node_parameters or {})
        if truth is None:
            err = element_errors(final, Target(tgt))
        else:  # the rule of edt simulate and edt transfer (mean elements on a J2 truth)
            kind, err = truth_errors.errors_on(*truth, tgt, t0, final, final_state,
                                               float(bag.elements_t_s[final_k]))
        target = _elements_deg(tgt)
        error = _elements_deg(err)
    laws = []
    for law in active:
        entry = {"segment": int(law.segment_index) + 1, "t_start_s": _stamp_s(law.segment_start) - t0,
                 "duration_s": float(law.segment_duration_s), "tof_s": float(law.tof_s),
                 "X_A": [float(x) for x in law.x_a]}
        for name in OPTIONAL_LAW_FIELDS:  # fields newer bags carry
            if hasattr(law, name):
                value = getattr(law, name)
                entry[name] = value if isinstance(value, str) else float(value)
        laws.append(entry)
    periods = np.unique(bag.control_period_s) if len(bag.control_period_s) else np.zeros(0)
    counts = {topic: (len(bag.elements) if kind == "OrbitalElements" else
                      len(bag.current_a) if kind == "TetherCurrent" else len(bag.laws))
              for kind, topic in bag.topics.items()}
    return Summary(
        bag=str(bag_path), title=title, topics=dict(bag.topics), message_counts=counts,
        frame_id=bag.frame_id, control_period_s=float(periods[0]) if len(periods) == 1 else None,
        steps=int(bag.elements_step[final_k] - bag.elements_step[first_k]), t0_s=t0,
        flight_time_s=float(bag.elements_t_s[final_k]) - t0,
        steps_after_end=int(np.count_nonzero(bag.current_step >= bag.elements_step[final_k])),
        final_index=final_k,
        initial=_elements_deg(true_elements(bag, first_k, bag_path)[0]), final=_elements_deg(final),
        error_kind=kind,
        target=target,
        error=error, segments=int(active[-1].segment_count) if active else 0,
        current_limit_a=float(active[-1].current_limit_a) if active else None,
        max_abs_current_a=float(np.max(np.abs(bag.current_a))) if len(bag.current_a) else 0.0,
        saturated_steps=int(np.count_nonzero(bag.saturated)),
        steps_without_law=int(np.count_nonzero(~bag.law_active)),
        laws=laws, node_parameters=node_parameters or {})


def _num(fmt: str, value: float | None) -> str:
    return "n/a" if value is None else fmt.format(value)


def summary_markdown(s: Summary, images: list[str]) -> str:
    lines = [f"# Transfer report{': ' + s.title if s.title else ''}", ""]
    lines += [f"Bag `{s.bag}`, written by `edt report`. Times are simulation time from the start of "
              "the first segment; angles in degrees, in the frame of the elements "
              f"(`{s.frame_id or 'n/a'}`). Errors are final minus target, angles wrapped to "
              "(-180, 180].", ""]
    lines += ["## Final errors", ""]
    if s.error_kind == truth_errors.MEAN:
        lines += ["The errors are the truth's mean elements against the target moved with its J2 drift "
                  "to the end (as `edt transfer`); the elements columns are osculating.", ""]
    lines += ["| element | unit | initial | target | final | error (final − target) |",
              "|---|---|---:|---:|---:|---:|"]
    for key, label, unit, fmt, _scale in ELEMENT_ROWS:
        tgt = s.target[key] if s.target else None
        err = s.error[key] if s.error else None
        err_text = "n/a" if err is None else ("+" if err >= 0 else "") + fmt.format(err)
        lines.append(f"| {label} | {unit} | {fmt.format(s.initial[key])} | {_num(fmt, tgt)} | "
                     f"{fmt.format(s.final[key])} | {err_text} |")
    lines += ["", f"Flight time {hours_minutes(s.flight_time_s)} ({s.flight_time_s:.1f} s), "
              f"{s.steps} control steps. *Final* is the state after the last command of an active law"
              + (f"; the bag holds {s.steps_after_end} more step(s) at 0 A after it (not counted)."
                 if s.steps_after_end else " (the bag's last elements message)."), ""]
    lines += ["## Run parameters", "", "| parameter | value | from |", "|---|---|---|"]
    rows = [
        ("guidance segments N", str(s.segments), "CurrentLaw.segment_count"),
        ("current limit [A]", _num("{:g}", s.current_limit_a), "CurrentLaw.current_limit_a"),
        ("control period [s]", _num("{:g}", s.control_period_s), "OrbitalElements.control_period_s"),
        ("control steps", str(s.steps), "OrbitalElements.step"),
        ("max commanded abs(I) [A]", f"{s.max_abs_current_a:.4f}", "TetherCurrent.current_a"),
        ("saturated steps", f"{s.saturated_steps} ({100.0 * s.saturated_steps / max(s.steps, 1):.1f} %)",
         "TetherCurrent.saturated"),
        ("steps without a law (0 A)", str(s.steps_without_law), "TetherCurrent.law_active"),
        ("planned TOF of the first law", hours_minutes(s.laws[0]["tof_s"]) if s.laws else "n/a",
         "CurrentLaw.tof_s"),
    ]
    for name in OPTIONAL_LAW_FIELDS:
        values = sorted({str(law[name]) or "(not set)" for law in s.laws if name in law})
        if values:
            rows.append((name.replace("_", " "), ", ".join(values), f"CurrentLaw.{name}"))
    rows += [(f"topic {kind}", f"`{topic}` ({s.message_counts.get(topic, 0)} messages)", "bag")
             for kind, topic in s.topics.items()]
    lines += [f"| {a} | {b} | {c} |" for a, b, c in rows]
    lines += ["", "## Current law per segment (Eq. 11)", "",
              "I = X1 + X2 cos ν + X3 sin ν + X4 cos 2u + X5 sin 2u, u = ν + ω; coefficients in A.", "",
              "| segment | start [h] | planned duration [h] | TOF of the solution [h] | "
              + " | ".join(c.split()[0] for c in COEFFICIENTS) + " |",
              "|---:|---:|---:|---:|" + "---:|" * len(COEFFICIENTS)]
    for law in s.laws:
        lines.append(f"| {law['segment']} | {law['t_start_s'] / 3600:.3f} | {law['duration_s'] / 3600:.3f} | "
                     f"{law['tof_s'] / 3600:.3f} | " + " | ".join(f"{x:+.4f}" for x in law["X_A"]) + " |")
    if s.node_parameters:
        lines += ["", "## Node parameters of the run", ""]
        for node, values in s.node_parameters.items():
            lines += [f"### {node}", ""]
            if values:
                lines += ["| parameter | value |", "|---|---|"]
                lines += [f"| {k} | {v} |" for k, v in values.items()]
            else:
                lines.append("(no parameters set: the node's defaults)")
            lines.append("")
    if images:
        lines += ["", "## Plots", ""]
        lines += [f"![{Path(img).stem}]({img})" for img in images]
    return "\n".join(lines).rstrip() + "\n"


# -- decimation ----------------------------------------------------------------------------------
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


# -- plots ---------------------------------------------------------------------------------------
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


def _orbit_period_s(a_km: float) -> float:
    return 2.0 * math.pi * math.sqrt(a_km**3 / MU_EARTH_KM3_S2)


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
        period = _orbit_period_s(s.initial["a_km"])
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
    period = _orbit_period_s(s.initial["a_km"])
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


# -- the report ----------------------------------------------------------------------------------
def find_run_parameters(run_dir: Path | None) -> dict[str, dict]:
    """The node parameter files ``edt transfer`` wrote (``<node>.params.yaml``) in ``run_dir``."""
    from edt_tools.graph.parameters import load_parameter_file

    out: dict[str, dict] = {}
    if run_dir is None or not run_dir.is_dir():
        return out
    for path in sorted(run_dir.glob("*.params.yaml")):
        node = path.name[: -len(".params.yaml")]
        try:
            out[node] = load_parameter_file(path, node)
        except (ValueError, OSError):
            continue
    return out


def default_out(bag_path: Path) -> Path:
    return bag_path.parent / f"{bag_path.name}_report"


def metadata_counts(bag_path: Path) -> dict[str, int]:
    """Messages per topic that the bag's ``metadata.yaml`` lists (read with the bounded loader;
    empty without the file: a killed recorder's bag)."""
    path = bag_path / "metadata.yaml"
    if not path.exists():
        return {}
    where = f"{bag_path}: metadata.yaml"
    try:
        info = bounded_yaml.load_file(path, where, prefix_fields=True)["rosbag2_bagfile_information"]
        return {str(t["topic_metadata"]["name"]): int(t["message_count"])
                for t in info.get("topics_with_message_count") or []}
    except bounded_yaml.YamlInputError as err:
        raise ReportError(str(err)) from None
    except (KeyError, TypeError, ValueError, AttributeError):
        raise ReportError(f"{where}: not rosbag2 metadata (no topics_with_message_count)") from None


def read_complete_bag(bag_path: Path, namespace: str | None) -> BagContents:
    """The bag's edt messages; ReportError if it cannot be read or holds fewer messages than its
    ``metadata.yaml`` lists (an MCAP file cut short after the recorder finished)."""
    if not bag_path.exists():
        raise ReportError(f"{bag_path}: not a rosbag2 bag (no such file or folder)")
    try:
        check_bag_files(bag_path, set(edt_typestore().fielddefs))
    except BagFileError as err:
        raise ReportError(str(err)) from None
    if bag_path.is_dir() and not (bag_path / "metadata.yaml").exists() and not any(bag_path.glob("*.mcap")):
        raise ReportError(f"{bag_path}: not a rosbag2 bag (no metadata.yaml, no .mcap file)")
    listed = metadata_counts(bag_path) if bag_path.is_dir() else {}
    try:
        if listed and not bag_is_complete(bag_path):
            readable = len(scan_mcap(bag_path)[1])
            raise ReportError(f"{bag_path}: truncated: metadata.yaml lists {sum(listed.values())} messages, "
                              f"the MCAP file ends early ({readable} readable); not reported as a flight")
        bag = read_bag(bag_path, raw=False, namespace=namespace)
    except ReportError:
        raise
    except Exception as err:  # noqa: BLE001 - a damaged file: any reader error is one line
        text = str(err)[:200] if isinstance(err, (BagError, OSError, ValueError)) else \
            f"cannot read the bag ({type(err).__name__}: {str(err)[:200]})"
        raise ReportError(text if text.startswith(str(bag_path)) else f"{bag_path}: {text}") from None
    held = {bag.topics[k]: n for k, n in (("OrbitalElements", len(bag.elements)),
                                          ("TetherCurrent", len(bag.current_a)),
                                          ("CurrentLaw", len(bag.laws))) if k in bag.topics}
    for topic, count in held.items():
        if listed.get(topic, count) != count:
            raise ReportError(f"{bag_path}: truncated or damaged: metadata.yaml lists {listed[topic]} "
                              f"messages on {topic}, the MCAP file holds {count}")
    return bag


def write_report(bag_path: str | Path, out: str | Path | None = None, run_dir: str | Path | None = None,
                 title: str = "", namespace: str | None = None,
                 max_points: int = DEFAULT_MAX_POINTS) -> tuple[Summary, dict[str, Path]]:
    """Read the bag, write the plots and the summary; return the summary and the files. Bad input
    (ReportError, OutputPathError) is refused before the output folder is created."""
    import matplotlib

    matplotlib.use("Agg")
    bag_path = Path(bag_path)
    out = check_directory("--out", out if out is not None else default_out(bag_path))
    bag = read_complete_bag(bag_path, namespace)
    if run_dir is None and (bag_path.parent / "run").is_dir():
        run_dir = bag_path.parent / "run"  # the layout of `edt transfer --report`
    s = summarize(bag, str(bag_path), title, find_run_parameters(Path(run_dir) if run_dir else None))
    created = not out.exists()
    out.mkdir(parents=True, exist_ok=True)
    files = {"elements": out / "elements.png", "current": out / "current.png",
             "current_closeup": out / "current_closeup.png", "law": out / "law.png",
             "summary": out / "summary.md", "json": out / "summary.json"}
    try:
        plot_elements(bag, s, files["elements"], max_points)
        plot_current(bag, s, files["current"], max_points)
        plot_current_closeup(bag, s, files["current_closeup"])
        plot_law(s, files["law"])
        images = [p.name for p in files.values() if p.suffix == ".png"]
        health = read_health(bag_path)
        if health.statuses:  # the nodes' /diagnostics: a timeline and every change
            files["health"] = out / "health.png"
            plot_health(health, files["health"])
        files["summary"].write_text(summary_markdown(s, images) + (
            health_markdown(health, files["health"].name) if health.statuses else ""))
        files["json"].write_text(json.dumps(s.to_json(), indent=2) + "\n")
    except BaseException:
        if created:  # nothing half-written left behind
            shutil.rmtree(out, ignore_errors=True)
        raise
    return s, files


def errors_table(s: Summary) -> str:
    lines = [f"{'element':<10}{'initial':>14}{'target':>14}{'final':>14}{'error':>14}"]
    for key, _label, _unit, fmt, _scale in ELEMENT_ROWS:
        cells = [s.initial[key], s.target[key] if s.target else None, s.final[key],
                 s.error[key] if s.error else None]
        lines.append(f"{key:<10}" + "".join(f"{_num(fmt, v):>14}" for v in cells))
    return "\n".join(lines)


# -- command line --------------------------------------------------------------------------------
