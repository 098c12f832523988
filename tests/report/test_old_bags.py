"""Bags recorded before a message bump stay readable: ``CurrentLaw`` version 1 (before the costate
law appended ``law_kind``, ``costates`` and ``costate_nodal`` at its end) is read by the bag reader
and reported by ``edt report``, with its laws as Eq. 11 laws."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
from edt_tools.bag_io.reader import read_bag
from edt_tools.bag_io.typestore import EDT_TYPES, _msg_dir
from graph_runner import ROOT
from numpy.testing import assert_allclose
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from synthetic_bag import write_synthetic_bag

VERSION_2_MARK = "# Version 2: "
"""The comment line that starts the fields version 2 of CurrentLaw.msg appended."""


def version_1_typestore():
    """The typestore of the interfaces with CurrentLaw as it was before version 2."""
    store = get_typestore(Stores.ROS2_KILTED)
    types: dict = {}
    for name in EDT_TYPES:
        text = (_msg_dir() / f"{name}.msg").read_text()
        if name == "CurrentLaw":
            assert VERSION_2_MARK in text  # the bump is documented where its fields start
            text = text.split(VERSION_2_MARK, 1)[0]
        types.update(get_types_from_msg(text, f"edt_msgs/msg/{name}"))
    store.register(types)
    return store


def test_a_version_1_bag_is_read_and_reported(tmp_path: Path) -> None:
    store = version_1_typestore()
    assert "law_kind" not in dict(store.fielddefs["edt_msgs/msg/CurrentLaw"][1])
    info = write_synthetic_bag(tmp_path / "bag", 200, store=store)
    bag = read_bag(tmp_path / "bag")
    assert len(bag.current_a) == info["steps"]
    assert_allclose(bag.elements[-1], info["final"], rtol=0, atol=0)
    active = [law for law in bag.laws if law.active]
    assert len(active) == 1 and len(bag.laws) == 2
    assert_allclose(active[0].x_a, [1.65, -0.04, -0.02, -3.31, 0.0], rtol=0, atol=0)
    out = tmp_path / "report"
    proc = subprocess.run([sys.executable, "-m", "edt_tools", "report", str(tmp_path / "bag"), "--out",
                           str(out)], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert proc.returncode == 0, proc.stderr
    laws = json.loads((out / "summary.json").read_text())["laws"]
    assert [law["X_A"] for law in laws] == [list(np.asarray(active[0].x_a))]
