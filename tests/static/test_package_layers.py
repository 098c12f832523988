"""The workspace's Python packages depend on each other one way only:

    edt_msgs <- edt_ros <- edt_sim <- edt_guidance <- edt_tools

edt_ros (the ROS plumbing every node shares) imports no edt_sim, edt_guidance or edt_tools, so the
nodes of all three can use it; the numerical cores (edt_core.physics, edt_core.guidance,
edt_core.onboard) import no ROS at all (tests/test_core_is_ros_free.py also runs them with ROS
blocked). Checked three ways: the import statements of every file, the edt_* dependencies of
every package.xml (colcon must be able to order them: a cycle stops the build), and the edt_ros
modules imported with the upper layers blocked.
"""

import os
import shutil
import subprocess

import pytest
from support.python_imports import import_with_blocked, imported_modules, package_modules
from workspace_layout import ROOT, SRC, package_deps

ORDER = ("edt_core", "edt_msgs", "edt_ros", "edt_guidance", "edt_sim", "edt_tools")
"""The workspace packages, each depending only on packages before it, in colcon's order (edt_guidance
and edt_sim are siblings: LAYERS keeps either from importing the other)."""

LAYERS = {
    # module prefix -> the workspace modules (prefixes) it may import besides its own
    "edt_core": (),
    "edt_core.physics": (),
    "edt_core.guidance": ("edt_core.physics", "edt_core.bounded_text"),
    "edt_core.onboard": ("edt_core.physics", "edt_core.guidance", "edt_core.bounded_text"),
    "edt_ros": ("edt_msgs", "edt_core"),
    "edt_sim": ("edt_msgs", "edt_core", "edt_ros"),
    "edt_guidance": ("edt_msgs", "edt_core", "edt_ros"),
    "edt_tools": ("edt_msgs", "edt_core", "edt_ros", "edt_sim", "edt_guidance"),
}
PYTHON_PACKAGES = tuple(p for p in ORDER if p != "edt_msgs")


def _within(name: str, prefixes: tuple[str, ...]) -> bool:
    return any(name == p or name.startswith(p + ".") for p in prefixes)


def _layer(module: str) -> str:
    """The longest LAYERS prefix of the module."""
    return max((p for p in LAYERS if _within(module, (p,))), key=len)


def _modules_of(layer: str) -> list[tuple[str, str]]:
    """(module, file relative to the repository) of every module whose layer is ``layer``."""
    package = layer.split(".")[0]
    return [(module, str(path.relative_to(ROOT)))
            for module, path in package_modules(package, SRC / package / package)
            if _layer(module) == layer]


def _crossings(layer: str) -> list[str]:
    """The imports of the layer's files that name a workspace module the layer may not use."""
    allowed = (layer, *LAYERS[layer])
    bad = []
    for module, rel in _modules_of(layer):
        for name in imported_modules(ROOT / rel, module):
            if _within(name, ORDER) and not _within(name, allowed):
                bad.append(f"{rel} imports {name}")
    return bad


def test_every_module_has_its_layer() -> None:
    assert "edt_ros.ros_common" in dict(_modules_of("edt_ros"))
    assert "edt_sim.plant_node" in dict(_modules_of("edt_sim"))
    assert "edt_core.physics.plant" in dict(_modules_of("edt_core.physics"))
    assert "edt_core.guidance.paper.planner" in dict(_modules_of("edt_core.guidance"))
    assert "edt_core.onboard.flight_software" in dict(_modules_of("edt_core.onboard"))
    assert "edt_tools.graph.recorder_node" in dict(_modules_of("edt_tools"))


@pytest.mark.parametrize("layer", list(LAYERS))
def test_imports_go_down_the_layers_only(layer: str) -> None:
    assert _modules_of(layer), layer
    assert _crossings(layer) == []


@pytest.mark.parametrize("package", PYTHON_PACKAGES)
def test_package_xml_depends_only_on_lower_packages(package: str) -> None:
    lower = ORDER[: ORDER.index(package)]
    workspace_deps = {key for key in package_deps(package) if key in ORDER}
    assert workspace_deps or package == "edt_core", package  # all but the core use the messages
    assert workspace_deps <= set(lower), f"src/{package}/package.xml: {sorted(workspace_deps - set(lower))}"


def test_colcon_orders_the_workspace() -> None:
    colcon = shutil.which("colcon")
    assert colcon, "colcon not on PATH (source ros2_ws/env.sh)"
    proc = subprocess.run([colcon, "--log-base", os.devnull, "list", "--topological-order", "--names-only",
                           "--base-paths", str(SRC)],
                          capture_output=True, text=True, timeout=60, check=False)
    assert proc.returncode == 0, proc.stderr
    names = proc.stdout.split()
    assert [n for n in names if n in ORDER] == list(ORDER), names


def test_edt_ros_imports_without_the_upper_layers() -> None:
    modules = [module for module, _ in _modules_of("edt_ros")]
    report = import_with_blocked(modules, ("edt_sim", "edt_guidance", "edt_tools"), dict(os.environ))
    # (edt_core and the messages are below it)
    assert report["failures"] == {}, report["failures"]
    assert report["attempts"] == [], report["attempts"]
    assert report["loaded"] == [], report["loaded"]
    assert set(modules) >= {"edt_ros.ros_common", "edt_ros.ros_parameters", "edt_ros.trusted_publishers",
                            "edt_ros.cdr_fields", "edt_ros.message_conversions",
                            "edt_ros.environment_parameters"}, modules
