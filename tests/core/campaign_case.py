"""The tiny campaign the campaign tests fly: orbit_raising_realistic with a 5 km raise in one
segment, continuous current (a run takes a fraction of a second), the shipped campaign's
dispersions and onboard model (IGRF degree 3 against the truth's 13)."""

import copy
import math
import os
import subprocess
import sys
from pathlib import Path

import pyarrow.parquet as pq
import yaml
from support.scenarios import realistic_raise

CASE = realistic_raise(5.0, "tiny_campaign", dispersions={
    "initial": {"a_km": 0.5, "e": 1.0e-4, "i_deg": 0.01, "raan_deg": 0.01, "argp_deg": 0.5},
    "nu_deg": "uniform", "tether_length_pct": 5, "tether_resistance_pct": 5, "mass_pct": 0,
    "runs": 10, "seed": 1})
TIMING_COLUMNS = {"wall_s"}


def case(**changes: dict) -> dict:
    """CASE with some top-level blocks replaced."""
    data = copy.deepcopy(CASE)
    data.update(changes)
    return data


def write_case(folder: Path, data: dict | None = None, name: str = "tiny_campaign.yaml") -> Path:
    path = folder / name
    path.write_text(yaml.safe_dump(CASE if data is None else data))
    return path


def edt_command(*argv: str) -> list[str]:
    return [sys.executable, "-m", "edt_tools", *argv]


def run_edt(*argv: str, timeout_s: float = 240.0) -> subprocess.CompletedProcess:
    return subprocess.run(edt_command(*argv), capture_output=True, text=True, timeout=timeout_s,
                          env=dict(os.environ))


def _comparable(value):
    return "NaN" if isinstance(value, float) and math.isnan(value) else value


def rows(out: Path) -> list[dict]:
    """The merged rows of a campaign folder, without the timing columns (NaN as "NaN", so that
    equal rows compare equal)."""
    table = pq.read_table(out / "runs.parquet").to_pylist()
    return [{k: _comparable(v) for k, v in row.items() if k not in TIMING_COLUMNS} for row in table]


def group_alive(pgid: int) -> bool:
    """True while a process of the group ``pgid`` lives."""
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    return True


def part_count(out: Path) -> int:
    """The finished runs' parts of a campaign folder."""
    return len(list((out / "parts").glob("run_*.parquet"))) if (out / "parts").is_dir() else 0
