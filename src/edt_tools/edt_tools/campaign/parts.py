"""A campaign's parts: one Parquet file per finished run, written atomically, each carrying the
campaign it belongs to (scenario hash, seed, control period) in its schema metadata.

On resume every entry of ``parts/`` is verified: a part counts as finished only if it reads back
whole, holds one row of the expected schema (the columns of :func:`edt_tools.campaign.run.empty_row`),
is the run its name says and belongs to this campaign. Anything else (cut, emptied or foreign
bytes, another seed, period or scenario, a stray name, a directory) is moved to ``set_aside/`` and
its run flown again; the leftovers of a write cut short (hidden temporary files) are removed.
"""

import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from edt_tools.inputs.atomic_file import atomic_write

PARTS = "parts"
SET_ASIDE = "set_aside"
METADATA_KEY = b"edt.campaign"
PART_NAME = re.compile(r"run_(\d{6})\.parquet")
TEMPORARY_NAME = re.compile(r"\.run_\d{6}\.parquet\..+")

if TYPE_CHECKING:
    import pyarrow as pa


def part_path(out: Path, run: int) -> Path:
    return out / PARTS / f"run_{run:06d}.parquet"


def row_schema() -> "pa.Schema":
    """The schema every part has: that of a row with every measured value missing."""
    import pyarrow as pa

    from edt_tools.campaign.run import empty_row

    return pa.Table.from_pylist([empty_row(0, 0)]).schema


def write_part(out: Path, row: dict, ident: dict) -> None:
    """Run ``row['run']``'s row as its own Parquet file (atomically), tagged with ``ident``."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    schema = row_schema()
    if set(row) != set(schema.names):
        differ = sorted(set(row) ^ set(schema.names))
        raise ValueError(f"campaign row: columns {differ} differ from empty_row's")
    schema = schema.with_metadata({METADATA_KEY: json.dumps(ident, sort_keys=True).encode()})
    table = pa.Table.from_pylist([row], schema=schema)
    atomic_write(part_path(out, row["run"]), lambda tmp: pq.write_table(table, tmp))


@dataclass
class PartsOnDisk:
    """The verified state of ``parts/``."""

    finished: set[int] = field(default_factory=set)
    set_aside: list[tuple[str, str]] = field(default_factory=list)
    """(entry name, why) of each entry moved to ``set_aside/``."""


def _why_not(path: Path, run: int, ident: dict, schema: "pa.Schema") -> str | None:
    """Why the entry ``path`` (named as run ``run``'s part) is no finished run of ``ident``; None if it is."""
    import pyarrow.parquet as pq

    if path.is_symlink() or not path.is_file():
        return "not a regular file"
    try:
        table = pq.read_table(path)
    except Exception:  # noqa: BLE001 - any reader error: the part does not read back
        return "does not read back"
    if not table.schema.equals(schema, check_metadata=False):
        return "another schema"
    tag = (table.schema.metadata or {}).get(METADATA_KEY)
    try:
        owner = json.loads(tag) if tag is not None else None
    except ValueError:
        owner = None
    if table.num_rows != 1 or table.column("run")[0].as_py() != run:
        return "not that run's row"
    if not isinstance(owner, dict):
        return "no campaign tag"
    for key, what in (("seed", "another seed"), ("control_period_s", "another control period"),
                      ("scenario_sha256", "another scenario")):
        if owner.get(key) != ident.get(key):
            return what
    if table.column("seed")[0].as_py() != ident.get("seed"):
        return "another seed"
    return None


def _move_aside(out: Path, entry: Path) -> None:
    folder = out / SET_ASIDE
    folder.mkdir(exist_ok=True)
    target = folder / entry.name
    n = 1
    while target.exists() or target.is_symlink():
        target = folder / f"{entry.name}.{n}"
        n += 1
    entry.rename(target)


def verify_parts(out: Path, ident: dict) -> PartsOnDisk:
    """Check every entry of ``out/parts`` against the campaign ``ident``, moving aside what fails."""
    state = PartsOnDisk()
    folder = out / PARTS
    if not folder.is_dir():
        return state
    schema = row_schema()
    for entry in sorted(folder.iterdir()):
        if TEMPORARY_NAME.fullmatch(entry.name) and entry.is_file() and not entry.is_symlink():
            entry.unlink()
            continue
        match = PART_NAME.fullmatch(entry.name)
        why = "not a part's name" if match is None else _why_not(entry, int(match.group(1)), ident, schema)
        if why is None:
            state.finished.add(int(match.group(1)))
        else:
            _move_aside(out, entry)
            state.set_aside.append((entry.name, why))
    return state


def set_aside_line(out: Path, state: PartsOnDisk) -> str:
    """One line saying which entries were moved aside and why (to fly those runs again)."""
    by_why: dict[str, list[str]] = {}
    for name, why in state.set_aside:
        by_why.setdefault(why, []).append(name)
    reasons = "; ".join(f"{why}: {', '.join(names[:3])}{' ...' if len(names) > 3 else ''}"
                        for why, names in by_why.items())
    return (f"--out: {len(state.set_aside)} entries of {out / PARTS} moved to {out / SET_ASIDE} and their "
            f"runs flown again ({reasons})")


def read_parts(out: Path, runs: list[int]) -> "pa.Table":
    """The rows of the parts of ``runs`` (verified), in that order."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    tables = [pq.read_table(part_path(out, k)).replace_schema_metadata(None) for k in runs]
    return pa.concat_tables(tables) if tables else row_schema().empty_table()
