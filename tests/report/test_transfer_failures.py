"""A node that fails is reported by ``edt transfer`` with its name and its last
error (not a Python traceback), and ``--log-level`` reaches the nodes."""

import os
import subprocess
import sys
from pathlib import Path

import yaml
from edt_tools.graph.dds_network import with_discovery_range
from graph_runner import ROOT
from support.ros_domains import unique_domain

BAD_PLANT = {  # valid as a scenario (0 <= e < 1), but the plant's initial_e range is [0, 0.5]
    "name": "bad_plant", "vehicle": {"mass_kg": 1000, "tether_length_km": 15, "current_limit_A": 5},
    "initial": {"a_km": 20000, "e": 0.6, "i_deg": 30, "raan_deg": 0, "argp_deg": 30},
    "change": {"a_km": -20}, "guidance": {"segments": 1},
}


def test_a_node_that_refuses_its_parameters_is_named_with_its_error(tmp_path: Path) -> None:
    config = tmp_path / "bad_plant.yaml"
    config.write_text(yaml.safe_dump(BAD_PLANT))
    domain = unique_domain()
    cmd = [sys.executable, "-m", "edt_tools", "transfer", "--config", str(config), "--control-period", "60",
           "--run-dir", str(tmp_path / "run"), "--namespace", f"/edt_fail_{os.getpid()}_{domain}",
           "--quiet", "--log-level", "debug", "--timeout", "120"]
    env = with_discovery_range(dict(os.environ, ROS_DOMAIN_ID=str(domain)))
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=180, cwd=ROOT)
    assert proc.returncode == 1, proc.stderr
    assert "edt transfer: error: node plant exited with code 2" in proc.stderr, proc.stderr
    assert "initial_e" in proc.stderr and "0.6" in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stderr, proc.stderr
    assert str(tmp_path / "run") in proc.stderr  # where the logs are
    # --log-level debug reached the node that started (rcl's own debug lines; the others may still
    # be importing when the plant's refusal stops the graph)
    logs = {p.stem: p.read_text() for p in (tmp_path / "run").glob("*.log")}
    assert "[FATAL]" in logs["plant"] or "refusing" in logs["plant"], logs["plant"][-500:]
    assert "[DEBUG] " in logs["plant"] and "[rcl]: Initializing node 'plant'" in logs["plant"], \
        logs["plant"][:500]
