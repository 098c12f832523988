"""The campaign's cluster lets no one else in: while a campaign runs, a Dask client without its
temporary TLS credentials is refused on every port it opened, and none of them answers HTTP.
``--scheduler`` at something that is no answering Dask scheduler (an HTTP server, a listener that
never speaks, a scheduler without workers) is one line and exit 2 within its stated timeouts."""

import http.client
import http.server
import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest
import yaml
from campaign_case import edt_command, run_edt, write_case
from dask_processes import DaskProcesses

CONNECT_TIMEOUT_S = 5.0
WORKER_TIMEOUT_S = 20.0
MARGIN_S = 30.0


def _children(pid: int) -> set[int]:
    out = set()
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                fields = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.add(int(entry))
    return out


def _tree(pid: int) -> set[int]:
    found, todo = {pid}, [pid]
    while todo:
        for child in _children(todo.pop()):
            if child not in found:
                found.add(child)
                todo.append(child)
    return found


def listening_ports(pids: set[int]) -> set[tuple[str, int]]:
    """(address, port) of every listening TCP socket of the processes ``pids``."""
    inodes = set()
    for pid in pids:
        try:
            fds = os.listdir(f"/proc/{pid}/fd")
        except OSError:
            continue
        for fd in fds:
            try:
                target = os.readlink(f"/proc/{pid}/fd/{fd}")
            except OSError:
                continue
            if target.startswith("socket:["):
                inodes.add(target[8:-1])
    out = set()
    for line in Path("/proc/net/tcp").read_text().splitlines()[1:]:
        fields = line.split()
        if fields[3] == "0A" and fields[9] in inodes:  # LISTEN
            address, port = fields[1].split(":")
            out.add((socket.inet_ntoa(bytes.fromhex(address)[::-1]), int(port, 16)))
    return out


def _answers_http(port: int) -> bool:
    try:
        urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=3)
    except urllib.error.HTTPError:
        return True  # a status line: an HTTP server
    except (OSError, http.client.HTTPException):
        return False
    return True


CONNECT_PROBE = """
import os, sys
from dask.distributed import Client
try:
    Client(sys.argv[1], timeout=3)
except Exception:
    os._exit(1)
print("connected", flush=True)
os._exit(0)
"""
"""A client without credentials, in its own process: a refused Client left half-made in this one
can deadlock the next one's start in its finaliser (distributed's LoopRunner)."""


def _dask_client_connects(address: str) -> bool:
    try:
        proc = subprocess.run([sys.executable, "-c", CONNECT_PROBE, address], capture_output=True,
                              text=True, timeout=60)
        out = proc.stdout
    except subprocess.TimeoutExpired as err:
        out = err.stdout.decode() if isinstance(err.stdout, bytes) else (err.stdout or "")
    return "connected" in out


def test_no_one_else_connects_and_nothing_answers_http(tmp_path: Path) -> None:
    config = write_case(tmp_path)
    out = tmp_path / "out"
    argv = ["campaign", "--config", str(config), "--runs", "200", "--workers", "2", "--out", str(out)]
    proc = subprocess.Popen(edt_command(*argv), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 240.0
        while not ((out / "parts").is_dir() and any((out / "parts").glob("run_*.parquet"))):
            assert proc.poll() is None and time.monotonic() < deadline, "no finished run"
            time.sleep(0.05)
        ports = listening_ports(_tree(proc.pid))
        assert len(ports) >= 3, ports  # the scheduler, and a worker and its nanny each
        assert {address for address, _ in ports} == {"127.0.0.1"}, ports
        answering = [port for _, port in ports if _answers_http(port)]
        joined = [port for _, port in ports for scheme in ("tcp", "tls")
                  if _dask_client_connects(f"{scheme}://127.0.0.1:{port}")]
        assert proc.poll() is None, "the campaign ended before its ports were tried"
    finally:
        os.killpg(proc.pid, signal.SIGINT)
        proc.communicate(timeout=60)
    assert answering == [], f"HTTP answers on {answering}"
    assert joined == [], f"a client without the credentials connected to {joined}"


class _Silent:
    """A TCP listener that accepts and never says a word."""

    def __init__(self) -> None:
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(8)
        self.port = self.sock.getsockname()[1]
        self.held: list[socket.socket] = []
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self) -> None:
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            self.held.append(conn)


def _http_server() -> http.server.ThreadingHTTPServer:
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), http.server.SimpleHTTPRequestHandler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server


@pytest.mark.parametrize("kind", ["http server", "silent listener"])
def test_a_scheduler_address_that_is_no_scheduler_is_one_line_in_seconds(tmp_path: Path, kind: str) -> None:
    config = write_case(tmp_path)
    if kind == "http server":
        server = _http_server()
        port = server.server_address[1]
    else:
        silent = _Silent()
        port = silent.port
    t0 = time.monotonic()
    proc = run_edt("campaign", "--config", str(config), "--runs", "2", "--scheduler", f"tcp://127.0.0.1:{port}",
                   "--out", str(tmp_path / "out"), timeout_s=120)
    wall = time.monotonic() - t0
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("edt campaign: error: --scheduler:"), proc.stderr
    assert wall < CONNECT_TIMEOUT_S + MARGIN_S, f"{wall:.1f} s"
    assert not (tmp_path / "out").exists()


def test_a_scheduler_without_workers_is_one_line_after_the_stated_wait(tmp_path: Path) -> None:
    config = write_case(tmp_path)
    with DaskProcesses(tmp_path, workers=0) as dask:
        t0 = time.monotonic()
        proc = run_edt("campaign", "--config", str(config), "--runs", "2", "--scheduler", dask.address,
                       "--out", str(tmp_path / "out"), timeout_s=120)
        wall = time.monotonic() - t0
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.splitlines()
    expected = f"edt campaign: error: --scheduler: {dask.address} has no worker after 20 s"
    assert lines == [expected], proc.stderr
    assert WORKER_TIMEOUT_S <= wall < WORKER_TIMEOUT_S + MARGIN_S, f"{wall:.1f} s"


def _credentials(folder: Path) -> list[str]:
    """PEM files of a fresh certificate (Dask's temporary kind) and the processes' TLS options."""
    from distributed.security import Security

    made = Security.temporary()
    folder.mkdir()
    for name, text in (("ca.pem", made.tls_ca_file), ("cert.pem", made.tls_client_cert),
                       ("key.pem", made.tls_client_key)):
        (folder / name).write_text(text)
    return ["--tls-ca-file", str(folder / "ca.pem"), "--tls-cert", str(folder / "cert.pem"),
            "--tls-key", str(folder / "key.pem")]


def _security_file(path: Path, credentials: Path) -> Path:
    path.write_text(yaml.safe_dump({"distributed": {"comm": {"require-encryption": True, "tls": {
        "ca-file": str(credentials / "ca.pem"),
        "client": {"cert": str(credentials / "cert.pem"), "key": str(credentials / "key.pem")}}}}}))
    return path


def test_a_tls_scheduler_takes_its_security_file_and_refuses_other_credentials(tmp_path: Path) -> None:
    config = write_case(tmp_path)
    tls = _credentials(tmp_path / "ours")
    _credentials(tmp_path / "theirs")
    ours = _security_file(tmp_path / "ours.yaml", tmp_path / "ours")
    theirs = _security_file(tmp_path / "theirs.yaml", tmp_path / "theirs")
    with DaskProcesses(tmp_path, tls=tls) as dask:
        assert dask.address.startswith("tls://")
        refused = run_edt("campaign", "--config", str(config), "--runs", "2", "--scheduler", dask.address,
                          "--scheduler-security", str(theirs), "--out", str(tmp_path / "refused"))
        flown = run_edt("campaign", "--config", str(config), "--runs", "2", "--scheduler", dask.address,
                        "--scheduler-security", str(ours), "--out", str(tmp_path / "flown"), "--json", "-")
    assert refused.returncode == 2, refused.stderr
    lines = refused.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("edt campaign: error: --scheduler:"), refused.stderr
    assert flown.returncode == 0, flown.stderr
    assert json.loads(flown.stdout)["runs"] == 2
