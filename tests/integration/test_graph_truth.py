"""The graph never flies a truth weaker than the scenario's.

A scenario with a truth key the plant node cannot model is refused by ``edt transfer`` (both the
separate processes and ``--compose``) and by the launch file's parameters before any process
starts: exit 2, one line naming the key, no bag, no node log.
"""

from pathlib import Path

import pytest
from edt_tools.graph.parameters import launch_overlays
from edt_tools.inputs.scenario import ScenarioError
from graph_runner import run_transfer

BAD_INPUT_EXIT = 2


def _error_lines(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if line.startswith("edt transfer: error: ")]


@pytest.mark.parametrize("extra", [[], ["--compose"]], ids=["processes", "composed"])
def test_transfer_refuses_the_librating_truth(tmp_path: Path, extra: list[str]) -> None:
    run = run_transfer(tmp_path, "landsat_libration", 1, 10.0, extra=extra, timeout_s=300.0)
    assert run.returncode == BAD_INPUT_EXIT, run.stderr[-2000:]
    lines = _error_lines(run.stderr)
    assert len(lines) == 1, run.stderr[-2000:]
    assert lines[0].startswith("edt transfer: error: environment.libration: "), lines[0]
    assert run.result is None and not run.bag.exists()
    assert not run.run_dir.exists() or not any(run.run_dir.iterdir())  # no process started


def test_launch_parameters_refuse_the_librating_truth() -> None:
    with pytest.raises(ScenarioError, match=r"^environment\.libration: "):
        launch_overlays("landsat_libration", "", 10.0, 0, record=False)
