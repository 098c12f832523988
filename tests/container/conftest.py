"""Container tests (`make test-container`): the local image must be built (`make container`)."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

# graph_runner (run_transfer, ROOT) is shared with tests/integration
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "integration"))


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if "EDT_ROS2_WS" not in os.environ:
        raise pytest.UsageError("tests/container need the ROS 2 workspace: run them with "
                                "`make test-container`")
    image = subprocess.run(["podman", "image", "exists", "localhost/edt:local"], check=False) \
        if shutil.which("podman") else None
    if image is None or image.returncode != 0:
        raise pytest.UsageError("tests/container need the image localhost/edt:local: `make test-container` "
                                "builds it")
