"""``python -m edt_tools ARGS`` as a process forked from a server that imported the command line once.

What ``./edt`` runs after its set-up, in a process of its own (its exit code, its stdout and stderr
on its file descriptors 1 and 2, its working directory and environment), without an interpreter's
start-up and the imports of numpy and numba (0.8 s of CPU a call here). The server is
multiprocessing's ``forkserver``: single-threaded when it forks, unlike a pytest worker.
"""

import importlib.util
import io
import multiprocessing
import os
import sys
import tempfile
from pathlib import Path

PRELOAD = ["forked_cli", "edt_tools.cli.main", "edt_tools.cli.transfer_command",
           "edt_tools.cli.report_command", "edt_tools.cli.campaign_command", "edt_tools.cli.bound_command"]


def _edt(argv: list[str], cwd: str, env: dict[str, str], out: str, err: str) -> None:
    """The forked child: the command's working directory, environment and standard streams, then
    what ``edt_tools/__main__.py`` does."""
    os.chdir(cwd)
    os.environ.clear()
    os.environ.update(env)
    tempfile.tempdir = None  # read TMPDIR again
    for fd, path in ((1, out), (2, err)):
        opened = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        os.dup2(opened, fd)
        os.close(opened)
    sys.stdout = io.TextIOWrapper(io.FileIO(1, "w", closefd=False), encoding="utf-8")
    sys.stderr = io.TextIOWrapper(io.FileIO(2, "w", closefd=False), encoding="utf-8",
                                  errors="backslashreplace", line_buffering=True)
    from edt_tools.cli.main import main

    sys.argv = [importlib.util.find_spec("edt_tools.__main__").origin, *argv]  # as ``python -m`` sets it

    sys.exit(main(argv))


def run_edt(argv: list[str], cwd: Path, env: dict[str, str], streams: Path, timeout_s: float = 120.0
            ) -> tuple[int, bytes, bytes]:
    """(exit code, stdout, stderr) of ``edt ARGV`` run in ``cwd`` with ``env``; its two streams are
    written to ``streams``.out and .err (outside ``cwd``)."""
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(PRELOAD)
    out, err = streams.with_suffix(".out"), streams.with_suffix(".err")
    process = context.Process(target=_edt, args=(argv, str(cwd), env, str(out), str(err)))
    process.start()
    process.join(timeout_s)
    if process.exitcode is None:
        process.kill()
        process.join()
        raise AssertionError(f"edt {' '.join(argv)}: still running after {timeout_s:g} s")
    return process.exitcode, out.read_bytes(), err.read_bytes()
