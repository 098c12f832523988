"""Static checks of the container, launch and parameter files need the built workspace."""

import os

import pytest


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if "EDT_ROS2_WS" not in os.environ:
        raise pytest.UsageError("tests/static check against the built ROS 2 workspace: run them with "
                                "`make test` (or source ros2_ws/env.sh first)")
