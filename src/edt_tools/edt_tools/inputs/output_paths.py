"""Output paths checked before any work: a flight's result is never lost to a path that cannot
be written, and a refused command creates nothing.

Each check raises :class:`OutputPathError` whose message starts with the option (``--json: ...``).
Writability is probed by creating and removing a temporary file in the directory that will hold
the output (``os.access`` says yes to root on a read-only place such as ``/proc``).
"""

import os
import tempfile
from pathlib import Path


class OutputPathError(ValueError):
    """An output path that cannot be written; the message names the option."""


def _nearest_existing(path: Path) -> Path:
    for candidate in (path, *path.parents):
        if candidate.exists():
            return candidate
    return Path("/")


def _probe_directory(option: str, folder: Path) -> None:
    if not folder.is_dir():
        raise OutputPathError(f"{option}: {folder} is not a directory")
    try:
        fd, probe = tempfile.mkstemp(prefix=".edt_write_probe_", dir=folder)
    except OSError as err:
        raise OutputPathError(f"{option}: cannot write in {folder}: {err.strerror}") from None
    os.close(fd)
    os.unlink(probe)


NAME_MAX_BYTES = 255
PATH_MAX_BYTES = 4095


def check_lengths(option: str, path: str | os.PathLike) -> None:
    """OutputPathError (or, for an input, the same one line) for a path the system cannot name:
    a component over :data:`NAME_MAX_BYTES` bytes or the whole over :data:`PATH_MAX_BYTES`."""
    raw = os.fsencode(path)
    longest = max((len(part) for part in raw.split(b"/")), default=0)
    if longest > NAME_MAX_BYTES:
        raise OutputPathError(f"{option}: a file name of {longest} bytes (at most {NAME_MAX_BYTES})")
    if len(raw) > PATH_MAX_BYTES:
        raise OutputPathError(f"{option}: a path of {len(raw)} bytes (at most {PATH_MAX_BYTES})")


def _nonempty(option: str, path: str | os.PathLike) -> Path:
    if str(path) == "":
        raise OutputPathError(f"{option}: empty path")
    check_lengths(option, path)
    return Path(path).absolute()


def check_file(option: str, path: str | os.PathLike) -> None:
    """A file to be written (``-``: stdout): a regular file that can be opened for writing, or a
    new file in an existing directory that can be written."""
    if str(path) == "-":
        return
    target = _nonempty(option, path)
    if target.is_dir():
        raise OutputPathError(f"{option}: {target} is a directory")
    if target.exists():
        if not target.is_file():
            raise OutputPathError(f"{option}: {target} is not a regular file (use - for stdout)")
        try:
            with target.open("ab"):
                pass
        except OSError as err:
            raise OutputPathError(f"{option}: cannot write {target}: {err.strerror}") from None
        return
    if not target.parent.exists():
        raise OutputPathError(f"{option}: directory {target.parent} does not exist")
    _probe_directory(option, target.parent)


def check_directory(option: str, path: str | os.PathLike, new: bool = False) -> Path:
    """A directory to be written in (created with its parents if missing); ``new``: it must not
    exist yet. Returns the absolute path."""
    target = _nonempty(option, path)
    if target.exists() or target.is_symlink():
        if new:
            raise OutputPathError(f"{option}: {target} exists already (it is never overwritten)")
        _probe_directory(option, target)
        return target
    _probe_directory(option, _nearest_existing(target))
    return target
