"""Where a campaign writes: ``--out`` checked before any cluster starts, a default that a
scenario's name cannot steer (``out/campaign_<safe name>``), and ``--json`` kept out of it."""

from pathlib import Path

from edt_tools.campaign.store import LOCK, MANIFEST, RUNS
from edt_tools.inputs.output_names import safe_component
from edt_tools.inputs.output_paths import OutputPathError, check_directory

DEFAULT_ROOT = "out"
REPORT_FILES = ("summary.md", "errors.png", "tof.png")


def campaign_out(given: str | None, scenario_name: str) -> Path:
    """The absolute results folder of ``--out`` (or the default), checked writable."""
    default = Path(DEFAULT_ROOT) / f"campaign_{safe_component(scenario_name)}"
    path = given if given is not None else str(default)
    return check_directory("--out", path)


def check_json_outside(json_path: str | None, out: Path) -> None:
    """Refuse a ``--json`` file that is the results folder or a file the campaign writes in it."""
    if json_path is None or json_path == "-":
        return
    target = Path(json_path).absolute()
    if target == out:
        raise OutputPathError(f"--json: {target} is the --out folder")
    if target.parent == out and target.name in (MANIFEST, RUNS, LOCK, *REPORT_FILES):
        raise OutputPathError(f"--json: {target} is a file the campaign writes in --out")
    if out in target.parents and target.parent != out:
        raise OutputPathError(f"--json: {target} is inside the campaign's folders in --out")
