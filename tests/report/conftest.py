"""Report tests fly short transfers through the graph: they need the built workspace."""

import os
import sys
from pathlib import Path

import pytest

# graph_runner (edt transfer in a subprocess, in a domain of its own) is shared with tests/integration
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "integration"))


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if "EDT_ROS2_WS" not in os.environ:
        raise pytest.UsageError("tests/report need the ROS 2 workspace: run them with `make test` "
                                "(or source ros2_ws/env.sh first)")
