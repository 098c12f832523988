"""Every package.xml dependency resolves with rosdep in the image (Kilted on Ubuntu noble), and
every third-party module the packages import is declared.

rosdep itself cannot run here (no network access to the index at test time); the keys are checked
against tests/static/rosdep_index.yaml (vendored excerpts of the official index, with their
source) and docker/rosdep.yaml (the project's own rules, which the Dockerfile registers).
"""

import ast
import sys
from pathlib import Path

import pytest
import yaml
from workspace_layout import PACKAGES, ROOT, SRC, package_deps

INDEX = yaml.safe_load((Path(__file__).parent / "rosdep_index.yaml").read_text())
OWN_RULES = yaml.safe_load((ROOT / "docker" / "rosdep.yaml").read_text())
PLATFORM = ("ubuntu", "noble")

IMPORT_KEYS = {
    # top-level module -> the package.xml key that provides it
    "numpy": "python3-numpy", "scipy": "python3-scipy", "yaml": "python3-yaml",
    "matplotlib": "python3-matplotlib", "numba": "python3-numba-pip", "rosbags": "python3-rosbags-pip",
    "ppigrf": "python3-ppigrf-pip", "pyarrow": "python3-pyarrow-pip",
    "PyIRI": "python3-pyiri-pip", "pymsis": "python3-pymsis-pip",
    "dask": "python3-distributed-pip", "distributed": "python3-distributed-pip",
    "pytest": "python3-pytest",
    "rclpy": "rclpy", "rcl_interfaces": "rcl_interfaces", "builtin_interfaces": "builtin_interfaces",
    "rosgraph_msgs": "rosgraph_msgs", "ament_index_python": "ament_index_python",
    "action_msgs": "action_msgs", "diagnostic_msgs": "diagnostic_msgs", "lifecycle_msgs": "lifecycle_msgs",
    "launch": "launch", "launch_ros": "launch_ros", "setuptools": None,
    "edt_core": "edt_core", "edt_msgs": "edt_msgs", "edt_ros": "edt_ros", "edt_sim": "edt_sim",
    "edt_guidance": "edt_guidance", "edt_tools": "edt_tools",
}


def _resolves(rules, os_name: str, release: str) -> bool:
    """A rosdep rule (the value of a key) installs something on this platform."""
    if not isinstance(rules, dict) or os_name not in rules:
        return False
    rule = rules[os_name]
    if isinstance(rule, list):
        return True
    if isinstance(rule, dict):
        if "pip" in rule or "apt" in rule or "packages" in rule:
            return True
        chosen = rule.get(release, rule.get("*"))
        return chosen is not None
    return False


def resolve(key: str) -> str:
    """How rosdep resolves the key in the image, or raise AssertionError naming the problem."""
    if key in PACKAGES:
        return "workspace package"
    if key in INDEX["ros_packages"]:
        return "ROS package (ros-kilted-*)"
    if key in INDEX["system_keys"]:
        if _resolves(INDEX["system_keys"][key], *PLATFORM):
            return "upstream rosdep rule"
        raise AssertionError(f"{key}: the upstream rosdep rule has no entry for {' '.join(PLATFORM)} "
                             f"({INDEX['system_keys'][key].get('ubuntu')}); use a key that resolves there")
    if key in OWN_RULES:
        if _resolves(OWN_RULES[key], *PLATFORM):
            return "docker/rosdep.yaml"
        raise AssertionError(f"{key}: docker/rosdep.yaml has no {PLATFORM[0]} rule")
    raise AssertionError(f"{key}: unknown rosdep key (not a ROS package of Kilted, not in the vendored "
                         "upstream index tests/static/rosdep_index.yaml, not in docker/rosdep.yaml)")


@pytest.mark.parametrize("package", PACKAGES)
def test_every_dependency_key_resolves_for_kilted_on_noble(package: str) -> None:
    deps = package_deps(package)
    assert deps, package
    for key in deps:
        resolve(key)


def test_own_rules_only_add_what_upstream_lacks() -> None:
    for key in OWN_RULES:
        assert key not in INDEX["system_keys"], f"{key} shadows an upstream key"
        assert key in INDEX["absent_upstream"], f"{key}: record in rosdep_index.yaml that upstream lacks it"
        assert key.endswith("-pip"), key


def test_the_upstream_numba_key_would_not_resolve_on_noble() -> None:
    """Why edt_sim declares python3-numba-pip and not python3-numba."""
    with pytest.raises(AssertionError, match="no entry for ubuntu noble"):
        resolve("python3-numba")


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.add(node.module.split(".")[0])
    return out


@pytest.mark.parametrize("package", [p for p in PACKAGES if p != "edt_msgs"])
def test_every_imported_third_party_module_is_declared(package: str) -> None:
    deps = package_deps(package)
    files = [p for p in (SRC / package).rglob("*.py")
             if "__pycache__" not in p.parts and p.name != "setup.py"]
    assert files
    for path in files:
        for module in _imports(path) - set(sys.stdlib_module_names):
            assert module in IMPORT_KEYS, (f"{path.relative_to(ROOT)} imports {module}: map it to its rosdep "
                                           "key in IMPORT_KEYS and declare it in package.xml")
            key = IMPORT_KEYS[module]
            if key is None or key == package:
                continue
            where = "test_depend" if "test" in path.parts else None
            assert key in deps and (where is None or deps[key] in (where, "depend", "exec_depend")), (
                f"{path.relative_to(ROOT)} imports {module}: declare <exec_depend>{key}</exec_depend> "
                f"in src/{package}/package.xml")
