"""What a node process or an ``edt`` command loads when it starts: neither ``scipy.integrate`` nor
``scipy.optimize`` nor ``pyarrow``, which cost every process 0.3 s, 0.3 s and 0.07 s of CPU and
are needed only by the commands that use them (docs/performance.md); and the DOP853 tableau that
the integrator loads from scipy's file is scipy's own."""

import json
import subprocess
import sys

from edt_core.physics import dop853
from numpy.testing import assert_array_equal
from scipy.integrate._ivp import dop853_coefficients as scipy_tableau

NOT_AT_START = ("scipy.integrate", "scipy.optimize", "pyarrow")
ENTRY_MODULES = ("edt_sim.plant_node", "edt_guidance.guidance_node", "edt_guidance.controller_node",
                 "edt_tools.graph.recorder_node", "edt_tools.graph.composed", "edt_tools.cli.main",
                 "edt_tools.cli.transfer_command", "edt_tools.cli.report_command")


def test_no_entry_point_loads_what_only_some_commands_use() -> None:
    """Each entry point's module in a fresh interpreter of its own."""
    code = ("import importlib, json, sys\n"
            "importlib.import_module(sys.argv[1])\n"
            f"print(json.dumps(sorted(m for m in sys.modules if m in {NOT_AT_START!r})))\n")
    loaded = {}
    for module in ENTRY_MODULES:
        proc = subprocess.run([sys.executable, "-c", code, module], capture_output=True, text=True,
                              timeout=120)
        assert proc.returncode == 0, f"{module}: {proc.stderr[-2000:]}"
        loaded[module] = json.loads(proc.stdout)
    assert loaded == {module: [] for module in ENTRY_MODULES}


def test_the_integrators_tableau_is_scipys() -> None:
    n = scipy_tableau.N_STAGES
    assert dop853.dop853_coefficients_n == n
    assert_array_equal(dop853._A, scipy_tableau.A[:n, :n])
    assert_array_equal(dop853._B, scipy_tableau.A[n, :n])
    assert_array_equal(dop853._C, scipy_tableau.C[:n])
    assert_array_equal(dop853._E3, scipy_tableau.E3)
    assert_array_equal(dop853._E5, scipy_tableau.E5)
