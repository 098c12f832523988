"""The Markdown of ``summary.md`` and the terminal's errors table, from a report's ``Summary``."""

from pathlib import Path

from edt_tools.flight import truth_errors
from edt_tools.flight.result_format import hours_minutes
from edt_tools.report.transfer_summary import COEFFICIENTS, ELEMENT_ROWS, OPTIONAL_LAW_FIELDS, Summary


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


def errors_table(s: Summary) -> str:
    lines = [f"{'element':<10}{'initial':>14}{'target':>14}{'final':>14}{'error':>14}"]
    for key, _label, _unit, fmt, _scale in ELEMENT_ROWS:
        cells = [s.initial[key], s.target[key] if s.target else None, s.final[key],
                 s.error[key] if s.error else None]
        lines.append(f"{key:<10}" + "".join(f"{_num(fmt, v):>14}" for v in cells))
    return "\n".join(lines)
