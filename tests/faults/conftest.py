"""Fault-injection tests need the built workspace (``make test`` builds it first).

They stop the processes they start with SIGINT, as a user's Ctrl-C would. A shell that starts the
tests in the background (``make test &``, a CI step run that way) has SIGINT ignored, and every
child inherits that: ``edt transfer`` and the tests' helper nodes would then not stop on SIGINT.
So this session takes Python's default SIGINT handling back before it starts any process.
"""

import os
import signal

import pytest


def pytest_configure(config: pytest.Config) -> None:
    if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if "EDT_ROS2_WS" not in os.environ and any("tests/faults" in str(i.fspath) for i in items):
        raise pytest.UsageError("fault tests need the ROS 2 workspace: run them with `make test` "
                                "(or source ros2_ws/env.sh first)")
