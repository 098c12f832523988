"""No import circle among the workspace's Python modules: every import statement of every
file under ``src/``, the lazy ones inside functions included, so no module needs another to be
half-initialised; and edt_tools' subpackages import one way, from the scenario input up to the
command line."""

from pathlib import Path

from support.python_imports import imported_modules, package_modules
from workspace_layout import SRC

PYTHON_PACKAGES = ("edt_core", "edt_ros", "edt_sim", "edt_guidance", "edt_tools")
TOOLS_LAYERS = {
    # edt_tools subpackage -> the edt_tools subpackages it may import besides its own
    "edt_tools.inputs": (),
    "edt_tools.flight": ("edt_tools.inputs",),
    "edt_tools.bag_io": ("edt_tools.inputs",),
    "edt_tools.campaign": ("edt_tools.inputs", "edt_tools.flight"),
    "edt_tools.graph": ("edt_tools.inputs", "edt_tools.flight", "edt_tools.bag_io"),
    "edt_tools.report": ("edt_tools.inputs", "edt_tools.flight", "edt_tools.bag_io", "edt_tools.graph"),
    "edt_tools.cli": ("edt_tools.inputs", "edt_tools.flight", "edt_tools.bag_io", "edt_tools.campaign",
                      "edt_tools.graph", "edt_tools.report"),
}


def import_graph() -> dict[str, set[str]]:
    """Workspace module -> the workspace modules its import statements name."""
    files: dict[str, Path] = {}
    for package in PYTHON_PACKAGES:
        files.update(package_modules(package, SRC / package / package))
    return {module: {name for name in imported_modules(path, module, members=True)
                     if name in files and name != module}
            for module, path in files.items()}


def find_cycle(graph: dict[str, set[str]]) -> list[str]:
    """One import circle of ``graph`` (first module repeated at the end), or [] when there is none."""
    state: dict[str, str] = {}
    path: list[str] = []

    def visit(module: str) -> list[str]:
        state[module] = "open"
        path.append(module)
        for dep in sorted(graph.get(module, ())):
            if state.get(dep) == "open":
                return path[path.index(dep):] + [dep]
            if dep not in state and (cycle := visit(dep)):
                return cycle
        state[module] = "done"
        path.pop()
        return []

    for module in sorted(graph):
        if module not in state and (cycle := visit(module)):
            return cycle
    return []


def test_the_cycle_finder_finds_a_circle() -> None:
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}) == []


def test_no_import_cycle_among_src_modules() -> None:
    graph = import_graph()
    assert len(graph) > 50, "the modules were found"
    assert find_cycle(graph) == [], " -> ".join(find_cycle(graph))


def test_the_tools_subpackages_import_one_way() -> None:
    wrong = []
    for module, deps in import_graph().items():
        for layer, allowed in TOOLS_LAYERS.items():
            if module == layer or module.startswith(layer + "."):
                wrong += [f"{module} -> {dep}" for dep in deps if dep.startswith("edt_tools.")
                          and dep != "edt_tools"
                          and not any(dep == p or dep.startswith(p + ".") for p in (layer, *allowed))]
    assert wrong == [], wrong
