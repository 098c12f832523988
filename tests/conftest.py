"""Put the Python source trees on sys.path so the tests also run without PYTHONPATH."""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
for package in ("edt_core", "edt_ros", "edt_sim", "edt_guidance", "edt_tools"):
    path = str(ROOT / "src" / package)
    if path not in sys.path:
        sys.path.insert(0, path)

from hypothesis import settings  # noqa: E402

# The property tests draw the same examples in every run (CI, a fresh clone, a developer's shell):
# a failure is reproducible from the commit alone, not from a local example database.
settings.register_profile("edt", derandomize=True, database=None)
settings.load_profile("edt")
