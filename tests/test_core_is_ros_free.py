"""The numerical cores (edt_core.physics, edt_core.guidance, edt_core.onboard) import neither ROS,
the messages nor edt_ros.

Two checks: every core module is imported in a fresh interpreter with rclpy, edt_msgs and edt_ros
blocked (an attempt to import them fails the import) and sys.modules inspected afterwards; and a
static scan of every core file's import statements against an allow-list.
"""

import sys
from pathlib import Path

import pytest
from support.python_imports import import_with_blocked, imported_modules, package_modules

ROOT = Path(__file__).resolve().parents[1]
SRC_DIRS = [ROOT / "src" / "edt_core"]
CORE_DIRS = {"edt_core.physics": ROOT / "src" / "edt_core" / "edt_core" / "physics",
             "edt_core.guidance": ROOT / "src" / "edt_core" / "edt_core" / "guidance",
             "edt_core.onboard": ROOT / "src" / "edt_core" / "edt_core" / "onboard"}
FORBIDDEN = ("rclpy", "edt_msgs", "edt_ros", "edt_sim", "edt_guidance", "edt_tools", "rosidl",
             "rcl_interfaces", "builtin_interfaces", "std_msgs")
THIRD_PARTY_ALLOWED = {"numpy", "scipy", "numba", "ppigrf", "PyIRI", "pymsis"}
"""ppigrf, PyIRI and pymsis: the field, ionosphere and atmosphere models (physics only)."""
CORE_PACKAGES = (*CORE_DIRS, "edt_core.bounded_text")  # the quoting of user input in messages


def _core_files() -> list[tuple[str, Path]]:
    return [entry for package, folder in CORE_DIRS.items() for entry in package_modules(package, folder)]


def test_core_dirs_found() -> None:
    names = [name for name, _ in _core_files()]
    assert "edt_core.physics.plant" in names and "edt_core.guidance.paper.planner" in names, names
    assert "edt_core.onboard.flight_software" in names, names


def test_importing_core_loads_no_ros() -> None:
    modules = [name for name, _ in _core_files()]
    env_path = ":".join(str(p) for p in SRC_DIRS)  # only the core package's tree
    report = import_with_blocked(modules, FORBIDDEN, {"PYTHONPATH": env_path, "PATH": "/usr/bin:/bin",
                                                      "HOME": str(Path.home())})
    assert report["failures"] == {}, report["failures"]
    assert report["attempts"] == [], report["attempts"]
    assert report["loaded"] == [], report["loaded"]


def _allowed(name: str) -> bool:
    top = name.split(".")[0]
    if top in THIRD_PARTY_ALLOWED or top in sys.stdlib_module_names:
        return True
    return any(name == pkg or name.startswith(pkg + ".") for pkg in CORE_PACKAGES)


@pytest.mark.parametrize("module,path", _core_files(), ids=[m for m, _ in _core_files()])
def test_core_file_imports_allow_listed(module: str, path: Path) -> None:
    imported = imported_modules(path, module)
    bad = [name for name in imported if not _allowed(name)]
    assert bad == [], f"{path.relative_to(ROOT)} imports {bad}"
    assert not any(name.split(".")[0] in FORBIDDEN for name in imported), imported
