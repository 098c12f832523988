"""Fault-injection tests need the built workspace (``make test`` builds it first)."""

import os

import pytest


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if "EDT_ROS2_WS" not in os.environ and any("tests/faults" in str(i.fspath) for i in items):
        raise pytest.UsageError("fault tests need the ROS 2 workspace: run them with `make test` "
                                "(or source ros2_ws/env.sh first)")
