"""Starting and stopping the node processes of one transfer (plant, guidance, controller, recorder).

Each node runs as its own process from the executables the workspace installs
(``lib/<package>/<executable>``), in its own session so that the orchestrator decides the order
of shutdown (nodes first, the recorder last, so the bag gets every message). Output goes to one
log file per node; a node that fails is reported with its name and its last error line.
"""

import os
import signal
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

from ament_index_python.packages import PackageNotFoundError, get_package_prefix

NODES: dict[str, tuple[str, str]] = {
    "plant": ("edt_sim", "plant"),
    "guidance": ("edt_guidance", "guidance"),
    "current_controller": ("edt_guidance", "current_controller"),
    "recorder": ("edt_tools", "recorder"),
}


def executable_path(package: str, executable: str) -> Path:
    """Where ``ros2 run package executable`` would find it."""
    try:
        prefix = Path(get_package_prefix(package))
    except PackageNotFoundError:
        raise RuntimeError(f"package {package} is not installed: run `bash ros2_ws/setup.sh`") from None
    path = prefix / "lib" / package / executable
    if not path.exists():
        raise RuntimeError(f"executable {path} missing: rebuild with `bash ros2_ws/setup.sh --force`")
    return path


def last_error_line(log_path: Path) -> str:
    """The last line of a node's log that looks like an error, else its last line."""
    try:
        lines = [ln.strip() for ln in log_path.read_text(errors="replace").splitlines() if ln.strip()]
    except OSError:
        return "(no log)"
    for line in reversed(lines):
        if any(tag in line for tag in ("ERROR", "FATAL", "Error", "error:")):
            return line
    return lines[-1] if lines else "(empty log)"


@dataclass
class NodeProcess:
    name: str
    process: subprocess.Popen
    log_path: Path

    def alive(self) -> bool:
        return self.process.poll() is None


@dataclass
class Graph:
    """The running node processes of one transfer."""

    log_dir: Path
    namespace: str
    env: dict[str, str]
    nodes: dict[str, NodeProcess] = field(default_factory=dict)

    def start(self, name: str, params_file: Path, log_level: str = "info") -> NodeProcess:
        package, executable = NODES[name]
        cmd = [str(executable_path(package, executable)), "--ros-args", "-r", f"__ns:={self.namespace}",
               "--params-file", str(params_file), "--log-level", log_level]
        log_path = self.log_dir / f"{name}.log"
        with open(log_path, "ab") as log:
            proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                    env=self.env, start_new_session=True)
        node = NodeProcess(name, proc, log_path)
        self.nodes[name] = node
        return node

    def dead(self) -> list[NodeProcess]:
        return [n for n in self.nodes.values() if not n.alive()]

    def stop(self, names: list[str], timeout_s: float = 10.0) -> dict[str, int]:
        """SIGINT the named nodes, wait, escalate to SIGKILL; return their exit codes."""
        for name in names:
            node = self.nodes.get(name)
            if node is not None and node.alive():
                os.killpg(node.process.pid, signal.SIGINT)
        deadline = time.monotonic() + timeout_s
        codes: dict[str, int] = {}
        for name in names:
            node = self.nodes.get(name)
            if node is None:
                continue
            try:
                codes[name] = node.process.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                os.killpg(node.process.pid, signal.SIGKILL)
                codes[name] = node.process.wait()
        return codes

    def stop_all(self) -> dict[str, int]:
        """Stop the nodes, the recorder last."""
        order = [n for n in self.nodes if n != "recorder"]
        codes = self.stop(order)
        codes.update(self.stop(["recorder"], timeout_s=30.0))
        return codes
