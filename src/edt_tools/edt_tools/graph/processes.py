"""Starting and stopping the node processes of one transfer (plant, guidance, controller, recorder).

Each node runs as its own process from the executables the workspace installs
(``lib/<package>/<executable>``), in its own session so that the orchestrator decides the order
of shutdown (the plant first, the recorder last, so the bag gets every message). Output goes to one
log file per node; a node that fails is reported with its name and its last error line.

A node does not outlive the orchestrator: it is started with ``PR_SET_PDEATHSIG`` = SIGTERM
(Linux), so the kernel sends it SIGTERM when the thread that started it ends, however that ends
(``kill -9`` included); a node stops on SIGTERM as on SIGINT, and the recorder closes its bag.

The nodes run with the Fast DDS profile that edt_tools installs
(``share/edt_tools/config/fastdds_profile.xml``, :func:`fast_dds_profile`; the launch file and
docker/compose.yaml select the same file) whose participant lease is 5 s instead of 20 s: a node
killed with ``kill -9`` leaves its readers of the reliable keep-all per-step topics matched until
its lease expires, and while they are, a restarted node's new reader receives nothing from those
writers (measured here: 0 messages in 7 s with the default lease; the first message 0.3 s after
the start with a 2 s lease). Shorter leases risk dropping a live but CPU-starved node (its readers
then miss messages).
"""

import contextlib
import ctypes
import os
import signal
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

from ament_index_python.packages import PackageNotFoundError, get_package_prefix, get_package_share_directory

from edt_tools.inputs.atomic_file import write_text_atomic

NODES: dict[str, tuple[str, str]] = {
    "plant": ("edt_sim", "plant"),
    "guidance": ("edt_guidance", "guidance"),
    "current_controller": ("edt_guidance", "current_controller"),
    "recorder": ("edt_tools", "recorder"),
}
COMPOSED = "composed"
"""The process of a composed graph (``edt_tools/composed``: every node in one process)."""


FAST_DDS_PROFILE_ENV = "FASTDDS_DEFAULT_PROFILES_FILE"
"""The variable Fast DDS (3.x) reads its XML profile file from (the 2.x name FASTRTPS_... is gone)."""
FAST_DDS_PROFILE_FILE = "fastdds_profile.xml"
"""edt_tools' Fast DDS profile (participant lease 5 s, announced every 0.5 s), in share/edt_tools/config."""


def fast_dds_profile() -> Path:
    """The installed Fast DDS profile of the graph's nodes (``share/edt_tools/config``)."""
    try:
        share = Path(get_package_share_directory("edt_tools"))
    except PackageNotFoundError:
        raise RuntimeError("package edt_tools is not installed: run `bash ros2_ws/setup.sh`") from None
    path = share / "config" / FAST_DDS_PROFILE_FILE
    if not path.is_file():
        raise RuntimeError(f"{path} missing: rebuild with `bash ros2_ws/setup.sh --force`")
    return path


def with_fast_dds_profile(env: dict[str, str]) -> dict[str, str]:
    """``env`` with :data:`FAST_DDS_PROFILE_ENV` set to :func:`fast_dds_profile` (a profile the
    user set already wins)."""
    if env.get(FAST_DDS_PROFILE_ENV):
        return dict(env)
    return dict(env, **{FAST_DDS_PROFILE_ENV: str(fast_dds_profile())})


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


def describe_exit(code: int | None) -> str:
    """'exited with code 2' or 'was killed by SIGKILL' for a process's return code."""
    if code is None:
        return "is running"
    if code < 0:
        with contextlib.suppress(ValueError):
            return f"was killed by {signal.Signals(-code).name}"
    return f"exited with code {code}"


PR_SET_PDEATHSIG = 1
"""prctl(2) option: the signal the calling process gets when its parent thread ends."""
_prctl = getattr(ctypes.CDLL(None, use_errno=True), "prctl", None)  # looked up here, not in the child


def die_with_parent(parent_pid: int):
    """A ``preexec_fn`` (it runs in the child, between fork and exec): the child gets SIGTERM when
    its parent ends, and ends at once if the parent ended before the request was made. Nothing
    where there is no prctl (not Linux)."""

    def request() -> None:
        if _prctl is None:
            return
        if _prctl(PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0) != 0:
            os._exit(127)
        if os.getppid() != parent_pid:
            os.kill(os.getpid(), signal.SIGTERM)

    return request


ABORT_GRACE_S = 2.0
"""How long a node that did not stop in time has, after SIGABRT, to write its stacks and end [s]."""


def _wait_escalating(process: subprocess.Popen, timeout_s: float) -> int:
    """``process``'s exit code: waited for ``timeout_s``, then SIGABRT to its process group and
    :data:`ABORT_GRACE_S` more, then SIGKILL."""
    for signum, next_wait_s in ((signal.SIGABRT, ABORT_GRACE_S), (signal.SIGKILL, None)):
        try:
            return process.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(process.pid, signum)
        timeout_s = next_wait_s
    return process.wait()


@dataclass
class NodeProcess:
    name: str
    process: subprocess.Popen
    log_path: Path
    command: list[str] = field(default_factory=list)
    starts: int = 1

    def alive(self) -> bool:
        return self.process.poll() is None


@dataclass
class Graph:
    """The running node processes of one transfer."""

    log_dir: Path
    namespace: str
    env: dict[str, str]
    nodes: dict[str, NodeProcess] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.env = with_fast_dds_profile(self.env)

    def start(self, name: str, params_file: Path, log_level: str = "info",
              extra_args: list[str] | None = None, command: list[str] | None = None) -> NodeProcess:
        """Start node ``name`` (its installed executable, or ``command``) in the graph's namespace.

        ``extra_args`` are appended to the ROS arguments (e.g. ``-r topic:=other`` remaps). The
        process id is written to ``<log_dir>/<name>.pid``; output is appended to ``<name>.log``.
        """
        if command is None:
            package, executable = NODES[name]
            command = [str(executable_path(package, executable))]
        cmd = [*command, "--ros-args", "-r", f"__ns:={self.namespace}",
               "--params-file", str(params_file), "--log-level", log_level, *(extra_args or [])]
        return self._launch(name, cmd, starts=1)

    def start_composed(self, names: list[str], params_files: list[Path], log_level: str = "info",
                       executor: str = "events") -> NodeProcess:
        """Start the nodes ``names`` in one process (``edt_tools/composed``), named
        :data:`COMPOSED`, each reading its section of ``params_files``."""
        package, executable = "edt_tools", COMPOSED
        cmd = [str(executable_path(package, executable)), "--nodes", ",".join(names),
               "--executor", executor, "--ros-args", "-r", f"__ns:={self.namespace}",
               *(arg for path in params_files for arg in ("--params-file", str(path))),
               "--log-level", log_level]
        return self._launch(COMPOSED, cmd, starts=1)

    def _launch(self, name: str, cmd: list[str], starts: int) -> NodeProcess:
        log_path = self.log_dir / f"{name}.log"
        with open(log_path, "ab") as log:
            proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                    env=self.env, start_new_session=True,
                                    preexec_fn=die_with_parent(os.getpid()))
        write_text_atomic(self.log_dir / f"{name}.pid", f"{proc.pid}\n")
        node = NodeProcess(name, proc, log_path, cmd, starts)
        self.nodes[name] = node
        return node

    def restart(self, name: str) -> NodeProcess:
        """Start a node that has exited again, with the same command line."""
        old = self.nodes[name]
        if old.alive():
            raise RuntimeError(f"node {name} is still running (pid {old.process.pid})")
        return self._launch(name, old.command, starts=old.starts + 1)

    def dead(self) -> list[NodeProcess]:
        return [n for n in self.nodes.values() if not n.alive()]

    def stop(self, names: list[str], timeout_s: float = 10.0) -> dict[str, int]:
        """SIGINT the named nodes, wait, escalate; return their exit codes.

        A node still running after ``timeout_s`` gets SIGABRT, whose faulthandler writes every
        thread's Python stack to its log (``edt_ros.ros_common.stop_on_signals``), and SIGKILL
        :data:`ABORT_GRACE_S` later if it is still there."""
        for name in names:
            node = self.nodes.get(name)
            if node is not None and node.alive():
                with contextlib.suppress(ProcessLookupError):  # it has just exited
                    os.killpg(node.process.pid, signal.SIGINT)
        deadline = time.monotonic() + timeout_s
        codes: dict[str, int] = {}
        for name in names:
            node = self.nodes.get(name)
            if node is None:
                continue
            codes[name] = _wait_escalating(node.process, max(0.1, deadline - time.monotonic()))
        return codes

    def stop_all(self) -> dict[str, int]:
        """Stop the plant first, then the other nodes, the recorder last.

        The plant owns sim time: once it has exited no step advances, while the nodes that
        answered its last steps are still running and can repair their messages to the recorder
        (a reliable writer that exits takes its unacknowledged samples with it)."""
        last = ("recorder", COMPOSED)  # a composed process drains its recorder before it exits
        codes = self.stop([n for n in self.nodes if n == "plant"])
        codes.update(self.stop([n for n in self.nodes if n not in ("plant", *last)]))
        codes.update(self.stop(list(last), timeout_s=30.0))
        return codes
