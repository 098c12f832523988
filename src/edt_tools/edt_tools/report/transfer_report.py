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
  and the node parameter files of the run when they are found;
- with a plasma in the bag (electron densities above 0): ``plasma.png``, the commanded and the
  delivered current over a day and the density, and the shortfall's shares (``plasma_shortfall``);
- with a ``LibrationState`` topic: ``libration.png``, pitch and roll against the envelope and the
  current withheld, and their figures (``libration_figures``);
- with ``/diagnostics``: ``health.png`` and every change of a node's level.

Plots are decimated for drawing only (min/max envelope per pixel-sized bin, which keeps every
short-period extreme); every number in the summary comes from the full-resolution messages.
"""

import json
import shutil
from pathlib import Path

from edt_tools.bag_io.complete_bag import IncompleteBagError, read_complete_bag
from edt_tools.bag_io.health import Health, read_health
from edt_tools.bag_io.reader import BagContents
from edt_tools.inputs.output_paths import check_directory
from edt_tools.report.health_timeline import health_markdown, plot_health
from edt_tools.report.libration_figures import (
    libration_drawing,
    libration_figures,
    libration_markdown,
    libration_rows,
)
from edt_tools.report.libration_plot import draw_libration
from edt_tools.report.plasma_plot import plot_plasma
from edt_tools.report.plasma_shortfall import plasma_figures, plasma_markdown, plasma_steps
from edt_tools.report.plot_defaults import DEFAULT_MAX_POINTS
from edt_tools.report.summary_markdown import errors_table, summary_markdown
from edt_tools.report.transfer_plots import plot_current, plot_current_closeup, plot_elements, plot_law
from edt_tools.report.transfer_summary import ReportError, Summary, summarize

__all__ = ["ReportError", "errors_table", "write_report"]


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


def plasma_section(bag: BagContents, _health: Health, s: Summary, image: Path,
                   max_points: int) -> tuple[str, dict] | None:
    """With a plasma in the bag: ``image`` drawn, the section of summary.md and the json block."""
    steps = plasma_steps(bag)
    if steps is None:
        return None
    figures = plasma_figures(steps, s.t0_s)
    plot_plasma(steps, figures, s.t0_s, image, s.title, max_points)
    return plasma_markdown(figures, image.name), figures.to_json()


def libration_section(bag: BagContents, health: Health, s: Summary, image: Path,
                      _max_points: int) -> tuple[str, dict] | None:
    """With a LibrationState topic: ``image`` drawn, the section of summary.md and the json block."""
    rows = libration_rows(bag, health)
    if rows is None:
        return None
    figures = libration_figures(bag, rows, s.node_parameters)
    draw_libration(libration_drawing(bag, rows, figures, s.t0_s), image)
    return libration_markdown(figures, image.name), figures.to_json()


def default_out(bag_path: Path) -> Path:
    return bag_path.parent / f"{bag_path.name}_report"


def write_report(bag_path: str | Path, out: str | Path | None = None, run_dir: str | Path | None = None,
                 title: str = "", namespace: str | None = None,
                 max_points: int = DEFAULT_MAX_POINTS) -> tuple[Summary, dict[str, Path]]:
    """Read the bag, write the plots and the summary; return the summary and the files. Bad input
    (ReportError, OutputPathError) is refused before the output folder is created."""
    import matplotlib

    matplotlib.use("Agg")
    bag_path = Path(bag_path)
    out = check_directory("--out", out if out is not None else default_out(bag_path))
    try:
        bag = read_complete_bag(bag_path, namespace)
    except IncompleteBagError as err:
        raise ReportError(str(err)) from None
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
        text, data = summary_markdown(s, images), s.to_json()
        for key, section in (("plasma", plasma_section), ("libration", libration_section)):
            found = section(bag, health, s, out / f"{key}.png", max_points)
            if found is not None:
                files[key] = out / f"{key}.png"
                text += found[0]
                data[key] = found[1]
        if health.statuses:  # the nodes' /diagnostics: a timeline and every change
            files["health"] = out / "health.png"
            plot_health(health, files["health"])
            text += health_markdown(health, files["health"].name)
        files["summary"].write_text(text)
        files["json"].write_text(json.dumps(data, indent=2) + "\n")
    except BaseException:
        if created:  # nothing half-written left behind
            shutil.rmtree(out, ignore_errors=True)
        raise
    return s, files
