"""A campaign's results folder: what it is, whether it may be used, and the merge of its parts.

Layout of ``--out DIR``: ``campaign.json`` (what the campaign is: a rerun of another campaign into
the same folder is refused), ``parts/run_<K>.parquet`` (:mod:`edt_tools.campaign.parts`),
``set_aside/`` (parts that failed verification), ``runs.parquet`` (the merge), the report, and
``.campaign.lock`` (:mod:`edt_tools.campaign.lock`). An existing folder that is neither empty nor
a campaign is refused.
"""

import hashlib
import json
from pathlib import Path
from typing import TYPE_CHECKING

from edt_tools.inputs.atomic_file import atomic_write, write_text_atomic

MANIFEST = "campaign.json"
RUNS = "runs.parquet"
LOCK = ".campaign.lock"
PARTS = "parts"

if TYPE_CHECKING:
    import pyarrow as pa


class StoreError(ValueError):
    """An output folder that cannot hold this campaign; the message names ``--out``."""


def identity(data: dict, seed: int, control_period_s: float | None) -> dict:
    """What makes two campaigns the same: the scenario mapping, the seed and the control period."""
    text = json.dumps(data, sort_keys=True, default=str)
    return {"scenario_sha256": hashlib.sha256(text.encode()).hexdigest(), "seed": seed,
            "control_period_s": control_period_s}


def check_store(out: Path, ident: dict) -> None:
    """Refuse (creating nothing) an ``out`` that is no folder, holds another campaign, or holds
    anything but a campaign."""
    if out.is_symlink() or (out.exists() and not out.is_dir()):
        raise StoreError(f"--out: {out} is not a directory")
    if not out.exists():
        return
    parts = out / PARTS
    if parts.is_symlink() or (parts.exists() and not parts.is_dir()):
        raise StoreError(f"--out: {parts} is not a directory")
    manifest = out / MANIFEST
    if manifest.exists():
        try:
            old = json.loads(manifest.read_text())
        except (OSError, ValueError):
            raise StoreError(f"--out: {manifest} is not a campaign manifest") from None
        if old != ident:
            raise StoreError(f"--out: {out} holds a campaign of another scenario, seed or control "
                             "period (give a new --out)")
        return
    if (out / PARTS).is_dir() and not (out / PARTS).is_symlink():
        return  # a campaign whose manifest is gone: each part says whose it is
    if any(entry.name != LOCK for entry in out.iterdir()):
        raise StoreError(f"--out: {out} exists and holds no campaign (give a new or empty folder)")


def open_store(out: Path, ident: dict) -> None:
    """Write ``out``'s manifest (if missing) and its parts folder (:func:`check_store` first)."""
    check_store(out, ident)
    out.mkdir(parents=True, exist_ok=True)
    if not (out / MANIFEST).exists():
        write_text_atomic(out / MANIFEST, json.dumps(ident, indent=1))
    (out / PARTS).mkdir(exist_ok=True)


def write_runs(out: Path, table: "pa.Table") -> None:
    """``runs.parquet``: the merged rows (atomically)."""
    import pyarrow.parquet as pq

    atomic_write(out / RUNS, lambda tmp: pq.write_table(table, tmp))
