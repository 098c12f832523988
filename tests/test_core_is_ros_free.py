"""The numerical cores (edt_sim.core, edt_guidance.core) import neither ROS nor the messages.

Two checks: every core module is imported in a fresh interpreter with rclpy and edt_msgs blocked
(an attempt to import them fails the import) and sys.modules inspected afterwards; and a static
scan of every core file's import statements against an allow-list.
"""

import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC_DIRS = [ROOT / "src" / "edt_sim", ROOT / "src" / "edt_guidance"]
CORE_DIRS = {"edt_sim.core": ROOT / "src" / "edt_sim" / "edt_sim" / "core",
             "edt_guidance.core": ROOT / "src" / "edt_guidance" / "edt_guidance" / "core"}
FORBIDDEN = ("rclpy", "edt_msgs", "rosidl", "rcl_interfaces", "builtin_interfaces", "std_msgs")
THIRD_PARTY_ALLOWED = {"numpy", "scipy", "numba", "ppigrf"}  # ppigrf: IGRF coefficients only
CORE_PACKAGES = tuple(CORE_DIRS)


def _core_files() -> list[tuple[str, Path]]:
    out = []
    for package, folder in CORE_DIRS.items():
        for path in sorted(folder.rglob("*.py")):
            rel = path.relative_to(folder).with_suffix("")
            parts = [p for p in rel.parts if p != "__init__"]
            out.append((".".join([package, *parts]), path))
    return out


def test_core_dirs_found() -> None:
    names = [name for name, _ in _core_files()]
    assert "edt_sim.core.plant" in names and "edt_guidance.core.planner" in names, names


_PROBE = """
import importlib, importlib.abc, json, sys
FORBIDDEN = {forbidden!r}
class Block(importlib.abc.MetaPathFinder):
    attempts = []
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in FORBIDDEN:
            Block.attempts.append(name)
            raise ImportError('blocked by test: ' + name)
        return None
sys.meta_path.insert(0, Block())
failures = {{}}
for module in {modules!r}:
    try:
        importlib.import_module(module)
    except Exception as err:
        failures[module] = repr(err)
loaded = sorted(m for m in sys.modules if m.split('.')[0] in FORBIDDEN)
print(json.dumps({{"attempts": Block.attempts, "loaded": loaded, "failures": failures}}))
"""


def test_importing_core_loads_no_ros() -> None:
    modules = [name for name, _ in _core_files()]
    code = _PROBE.format(forbidden=FORBIDDEN, modules=modules)
    env_path = ":".join(str(p) for p in SRC_DIRS)  # only the two core packages' trees
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env={"PYTHONPATH": env_path, "PATH": "/usr/bin:/bin",
                               "HOME": str(Path.home())},
                          timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout.strip().splitlines()[-1])
    assert report["failures"] == {}, report["failures"]
    assert report["attempts"] == [], report["attempts"]
    assert report["loaded"] == [], report["loaded"]


def _imported_modules(path: Path, module: str) -> list[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.extend(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                out.append(".".join([*base, node.module] if node.module else base))
            else:
                out.append(node.module or "")
    return out


def _allowed(name: str) -> bool:
    top = name.split(".")[0]
    if top in THIRD_PARTY_ALLOWED or top in sys.stdlib_module_names:
        return True
    return any(name == pkg or name.startswith(pkg + ".") for pkg in CORE_PACKAGES)


@pytest.mark.parametrize("module,path", _core_files(), ids=[m for m, _ in _core_files()])
def test_core_file_imports_allow_listed(module: str, path: Path) -> None:
    imported = _imported_modules(path, module)
    bad = [name for name in imported if not _allowed(name)]
    assert bad == [], f"{path.relative_to(ROOT)} imports {bad}"
    assert not any(name.split(".")[0] in FORBIDDEN for name in imported), imported
