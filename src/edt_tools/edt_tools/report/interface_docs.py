"""Generate ``docs/parameters.md``: every topic, message field, the action and every node parameter.

The tables are generated from the sources of truth, so they cannot drift: the ``.msg``/``.action``
files of ``edt_msgs`` (fields, units from their ``# [unit]`` comments), the ``PARAMETERS`` lists of
the nodes (type, range, description), the shipped parameter files (defaults) and
``edt_tools.graph.parameters.SCENARIO_MAPPING``. ``tests/static`` checks that the file is current::

    python -m edt_tools.report.interface_docs --write      # rewrite docs/parameters.md
"""

import argparse
import importlib
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[4]
DOC = ROOT / "docs" / "parameters.md"
MSG_DIR = ROOT / "src" / "edt_msgs"

NODE_MODULES = {
    "plant": ("edt_sim", "plant", "edt_sim.plant_node"),
    "guidance": ("edt_guidance", "guidance", "edt_guidance.guidance_node"),
    "current_controller": ("edt_guidance", "current_controller", "edt_guidance.controller_node"),
    "recorder": ("edt_tools", "recorder", "edt_tools.graph.recorder_node"),
    "send_goal": ("edt_tools", "send_goal", "edt_tools.graph.send_goal"),
}
"""Node name -> (package, executable, module with its PARAMETERS list)."""

TOPICS = [
    # (relative name, type, publisher, subscribers, QoS)
    ("elements", "edt_msgs/msg/OrbitalElements", "plant", "current_controller, guidance, recorder",
     "reliable, keep-all, volatile (one message per control step, none lost); the guidance reads "
     "it keep-last 1, polled (the latest step only)"),
    ("tether_current", "edt_msgs/msg/TetherCurrent", "current_controller", "plant, guidance, recorder",
     "reliable, keep-all, volatile; guidance and recorder poll it"),
    ("current_law", "edt_msgs/msg/CurrentLaw", "guidance", "current_controller, plant, recorder",
     "reliable, keep-last 1, transient-local (latched: a late subscriber gets the latest law)"),
    ("/clock", "rosgraph_msgs/msg/Clock", "plant", "guidance, current_controller (use_sim_time)",
     "reliable, keep-last 10 (absolute name: one clock per ROS domain); every `clock_period_s` of "
     "sim time, and at every re-published step"),
    ("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", "plant, guidance, current_controller; "
     "edt transfer (STALE of a dead or silent node)", "recorder, edt transfer",
     "reliable, keep-last 10 (absolute name); every `diagnostics_period_s` of sim time, at once on a "
     "change of level or reason, and at least every 1 s of wall time"),
    ("<node>/transition_event", "lifecycle_msgs/msg/TransitionEvent", "plant, guidance, "
     "current_controller (rclpy.lifecycle)", "recorder", "reliable, keep-last 10; one per lifecycle "
     "transition step"),
]
ACTION = ("transfer", "edt_msgs/action/Transfer", "guidance (server)", "send_goal, edt transfer (clients)")

_UNIT = re.compile(r"^\s*\[([^\]]*)\]\s*(.*)$")


def parse_interface(text: str) -> list[tuple[str, list[tuple[str, str, str, str]], list[str]]]:
    """Sections of a .msg/.action file: (title, fields (type, name, unit, description), notes).

    Constants appear as fields with the value in the description."""
    sections = [("", [], [])]
    for raw in text.splitlines():
        line = raw.strip()
        if line == "---":
            sections.append(("", [], []))
            continue
        if not line:
            continue
        if line.startswith("#"):
            sections[-1][2].append(line.lstrip("#").strip())
            continue
        body, _, comment = line.partition("#")
        parts = body.split()
        if len(parts) < 2:
            continue
        ftype, name = parts[0], " ".join(parts[1:])
        unit, desc = "", comment.strip()
        match = _UNIT.match(desc)
        if match:
            unit, desc = match.group(1), match.group(2)
        if "=" in name:
            cname, value = (p.strip() for p in name.split("=", 1))
            name, desc = cname, f"constant = {value}" + (f"; {desc}" if desc else "")
        sections[-1][1].append((ftype, name, unit, desc))
    return sections


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|")


def field_table(fields: list[tuple[str, str, str, str]]) -> list[str]:
    out = ["| field | type | unit | description |", "|---|---|---|---|"]
    out += [f"| `{n}` | `{t}` | {_cell(u) or '-'} | {_cell(d)} |" for t, n, u, d in fields]
    return out


def _unit_of(description: str) -> tuple[str, str]:
    match = re.search(r"\s*\[([^\]]*)\]\s*$", description)
    if not match:
        return "", description
    return match.group(1), description[: match.start()].rstrip()


def _type_name(value) -> str:
    names = {bool: "bool", int: "integer", float: "double", str: "string"}
    return names.get(type(value), type(value).__name__)


def _fmt(value) -> str:
    if isinstance(value, str):
        return f'`"{value}"`' if value == "" else f"`{value}`"
    return f"`{value!r}`" if isinstance(value, float) else f"`{value}`"


def parameter_table(node: str) -> list[str]:
    from edt_tools.graph.parameters import NODE_FILES, load_parameter_file, package_config

    package, _executable, module = NODE_MODULES[node]
    specs = importlib.import_module(module).PARAMETERS
    pkg, name = NODE_FILES[node]
    shipped = load_parameter_file(package_config(pkg, name), node)
    out = ["| parameter | type | shipped value | code default | range | unit | read-only | description |",
           "|---|---|---|---|---|---|---|---|"]
    for spec in specs:
        unit, desc = _unit_of(spec.description)
        if spec.minimum is not None:
            rng = f"[{spec.minimum:g}, {spec.maximum:g}]"
        elif spec.choices:
            rng = ", ".join(spec.choices)
        else:
            rng = "-"
        value = _fmt(shipped[spec.name]) if spec.name in shipped else "(not in file)"
        out.append(f"| `{spec.name}` | {_type_name(spec.default)} | {value} | {_fmt(spec.default)} | {rng} | "
                   f"{unit or '-'} | {'yes' if spec.read_only else 'no'} | {_cell(desc)} |")
    extra = sorted(set(shipped) - {s.name for s in specs})
    for key in extra:
        out.append(f"| `{key}` | {_type_name(shipped[key])} | {_fmt(shipped[key])} | - | - | - | - | "
                   "ROS parameter of every node |")
    return out


def generate() -> str:
    from edt_tools.graph.parameters import NODE_FILES, SCENARIO_MAPPING

    lines = [
        "# Topics, messages, action and parameters",
        "",
        "<!-- Generated by `python -m edt_tools.report.interface_docs --write` from src/edt_msgs, the nodes'",
        "     PARAMETERS lists and the shipped parameter files; tests/static checks it is current. -->",
        "",
        "All names are relative and resolve under the graph's namespace (`/edt` by default: "
        "`edt transfer --namespace`, `namespace:=` of the launch file, `-r __ns:=/edt` in the compose "
        "file), except `/clock`. Every node runs on simulation time (`use_sim_time`) except the plant, "
        "which owns it and publishes `/clock`.",
        "",
        "## Topics and action",
        "",
        "| name | type | publisher | subscribers | QoS |",
        "|---|---|---|---|---|",
    ]
    lines += [f"| `{n}` | `{t}` | {p} | {s} | {q} |" for n, t, p, s, q in TOPICS]
    n, t, server, clients = ACTION
    lines += [f"| `{n}` (action) | `{t}` | {server} | {clients} | action defaults |", ""]
    lines += ["## Messages", ""]
    for path in sorted((MSG_DIR / "msg").glob("*.msg")):
        (_, fields, notes), *_ = parse_interface(path.read_text())
        lines += [f"### `edt_msgs/msg/{path.stem}`", ""]
        if notes:
            lines += [" ".join(notes), ""]
        lines += field_table(fields) + [""]
    lines += ["## Action `edt_msgs/action/Transfer`", ""]
    sections = parse_interface((MSG_DIR / "action" / "Transfer.action").read_text())
    for title, (_, fields, notes) in zip(("Goal", "Result", "Feedback"), sections, strict=False):
        lines += [f"### {title}", ""]
        if notes:
            lines += [" ".join(notes), ""]
        lines += field_table(fields) + [""]
    lines += [
        "## Node parameters",
        "",
        "Each node's shipped parameter file is `share/<package>/config/<node>.yaml` (source: "
        "`src/<package>/config/`), keyed `/**/<node>` so that it applies under any namespace; its "
        "values fly the `orbit_raising` scenario at a 10 s control period. The *code default* is what "
        "the node declares when started without a file. Read-only parameters are fixed at start-up; "
        "the others can be changed with `ros2 param set` while the node runs. A value outside its "
        "range makes the node refuse to start (exit code 2, the reason on stderr).",
        "",
    ]
    for node in NODE_MODULES:
        package, executable, _module = NODE_MODULES[node]
        pkg, fname = NODE_FILES[node]
        lines += [f"### `{node}` (`ros2 run {package} {executable}`, file `{pkg}/config/{fname}`)", ""]
        lines += parameter_table(node) + [""]
    lines += [
        "## Scenario keys and node parameters",
        "",
        "`edt transfer` and `transfer.launch.py` start every node from its shipped file and put the "
        "scenario's values on top (`edt_tools.graph.parameters.scenario_overlay`); `edt transfer` writes the "
        "result as `<node>.params.yaml` next to the node logs (`--run-dir`). The goal fields are not "
        "node parameters: the goal sender reads them from the scenario.",
        "",
        "| scenario key | node | parameter | unit |",
        "|---|---|---|---|",
    ]
    lines += [f"| `{k}` | {node} | `{p}` | {u} |" for k, node, p, u in SCENARIO_MAPPING]
    lines += ["", "Per-run values set by `edt transfer` (not from the scenario): the plant's "
              "`expected_subscribers` (2, or 3 with a recorder) and the recorder's `bag_path` (`--bag`)."]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], allow_abbrev=False)
    parser.add_argument("--write", action="store_true", help=f"write {DOC.relative_to(ROOT)}")
    args = parser.parse_args(argv)
    text = generate()
    if args.write:
        DOC.parent.mkdir(parents=True, exist_ok=True)
        DOC.write_text(text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
