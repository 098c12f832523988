"""The process tree as /proc shows it: who is alive, whose children, whose session.

The signal tests assert that no process of a run survives it. A process is named by its pid and
its start time (field 22 of ``/proc/<pid>/stat``), so that a pid the kernel has given to a new
process since is not taken for a survivor.
"""

import os
from pathlib import Path

Process = tuple[int, int]
"""(pid, start time in clock ticks since boot)."""


def _stat_fields(pid: int) -> list[str] | None:
    """The fields of ``/proc/<pid>/stat`` after the command name (state first), None if gone."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return None


def process(pid: int) -> Process | None:
    """``pid`` with its start time, None if there is no such process."""
    fields = _stat_fields(pid)
    return None if fields is None else (pid, int(fields[19]))


def running(proc: Process) -> bool:
    """The same process (pid and start time) exists and is not a zombie."""
    fields = _stat_fields(proc[0])
    return fields is not None and int(fields[19]) == proc[1] and fields[0] != "Z"


def children(pid: int) -> list[int]:
    """Direct children of ``pid`` (every thread's ``children`` list)."""
    out: list[int] = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            out += [int(c) for c in (task / "children").read_text().split()]
        except OSError:
            continue
    return out


def descendants(pid: int) -> set[Process]:
    """Every process below ``pid`` in the tree now."""
    found: set[Process] = set()
    todo = children(pid)
    while todo:
        child = todo.pop()
        proc = process(child)
        if proc is not None and proc not in found:
            found.add(proc)
            todo += children(child)
    return found


def all_pids() -> list[int]:
    return [int(p.name) for p in Path("/proc").iterdir() if p.name.isdigit()]


def in_session(sid: int) -> list[int]:
    """Live (non-zombie) processes of session ``sid``."""
    out = []
    for pid in all_pids():
        fields = _stat_fields(pid)
        if fields is not None and int(fields[3]) == sid and fields[0] != "Z":
            out.append(pid)
    return out


def mentioning(text: str) -> list[int]:
    """Live processes (but this one) whose command line contains ``text`` (a run directory, say)."""
    out = []
    for pid in all_pids():
        try:
            cmdline = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        proc = process(pid)
        if text in cmdline and pid != os.getpid() and proc is not None and running(proc):
            out.append(pid)
    return out


def describe(pids: list[int]) -> str:
    """``pid state command line`` of each, for a failure message."""
    lines = []
    for pid in pids:
        fields = _stat_fields(pid)
        try:
            cmdline = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            cmdline = "(gone)"
        lines.append(f"{pid} {fields[0] if fields else '?'} {cmdline[:300]}")
    return "; ".join(lines)
