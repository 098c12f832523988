"""A campaign's results on disk: one small Parquet part per finished run, written atomically, so a
campaign killed at any moment resumes without losing or repeating a run; merged at the end.

Layout of ``--out DIR``: ``campaign.json`` (what the campaign is: a rerun of another campaign into
the same folder is refused), ``parts/run_<K>.parquet``, ``runs.parquet`` (the merge), and the report.
"""

import hashlib
import json
from pathlib import Path
from typing import TYPE_CHECKING

from edt_tools.inputs.atomic_file import atomic_write, write_text_atomic

MANIFEST = "campaign.json"
PARTS = "parts"
RUNS = "runs.parquet"

if TYPE_CHECKING:
    import pyarrow as pa


class StoreError(ValueError):
    """An output folder that holds another campaign; the message names ``--out``."""


def identity(data: dict, seed: int, control_period_s: float | None) -> dict:
    """What makes two campaigns the same: the scenario mapping, the seed and the control period."""
    text = json.dumps(data, sort_keys=True, default=str)
    return {"scenario_sha256": hashlib.sha256(text.encode()).hexdigest(), "seed": seed,
            "control_period_s": control_period_s}


def check_store(out: Path, ident: dict) -> None:
    """Refuse (creating nothing) an ``out`` that is no folder or holds another campaign."""
    if out.exists() and not out.is_dir():
        raise StoreError(f"--out: {out} is not a directory")
    manifest = out / MANIFEST
    if manifest.exists():
        try:
            old = json.loads(manifest.read_text())
        except (OSError, ValueError):
            raise StoreError(f"--out: {manifest} is not a campaign manifest") from None
        if old != ident:
            raise StoreError(f"--out: {out} holds a campaign of another scenario, seed or control "
                             "period (give a new --out)")


def open_store(out: Path, ident: dict) -> None:
    """Create ``out`` (and its parts folder) for the campaign ``ident`` (:func:`check_store` first)."""
    check_store(out, ident)
    if not (out / MANIFEST).exists():
        out.mkdir(parents=True, exist_ok=True)
        manifest = out / MANIFEST
        write_text_atomic(manifest, json.dumps(ident, indent=1))
    (out / PARTS).mkdir(exist_ok=True)


def part_path(out: Path, run: int) -> Path:
    return out / PARTS / f"run_{run:06d}.parquet"


def finished_runs(out: Path) -> set[int]:
    """The runs whose part is on disk."""
    if not (out / PARTS).is_dir():
        return set()
    return {int(p.stem[4:]) for p in (out / PARTS).glob("run_*.parquet")}


def write_part(out: Path, row: dict) -> None:
    """Run ``row['run']``'s row as its own Parquet file, atomically."""
    import pyarrow as pa  # here (and in merge): every edt command imports this module for StoreError
    import pyarrow.parquet as pq

    table = pa.Table.from_pylist([row])
    atomic_write(part_path(out, row["run"]), lambda tmp: pq.write_table(table, tmp))


def merge(out: Path, runs: int) -> "pa.Table":
    """The rows of runs 0 .. runs-1, ordered by run, written to ``runs.parquet`` (atomically)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    tables = [pq.read_table(part_path(out, k)) for k in range(runs) if part_path(out, k).exists()]
    table = pa.concat_tables(tables, promote_options="default") if tables else pa.table({})
    atomic_write(out / RUNS, lambda tmp: pq.write_table(table, tmp))
    return table
