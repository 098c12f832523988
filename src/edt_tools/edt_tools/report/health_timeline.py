"""The report's node health: a timeline of each node's ``/diagnostics`` level and every change with
its reason (``edt report``; the statuses from ``edt_tools.bag_io.health``)."""

from pathlib import Path

from edt_tools.bag_io.health import Health, Status

COLOURS = {"OK": "tab:green", "WARN": "gold", "ERROR": "tab:red", "STALE": "tab:gray"}
NS_PER_H = 3600e9


def level_spans(statuses: list[Status]) -> list[tuple[int, int, str]]:
    """(start, stop [ns], level) of each run of one node's ``statuses`` at the same level: a status
    a step gives tens of thousands of statuses, a handful of runs. The last run stops at the last
    status."""
    spans: list[tuple[int, int, str]] = []
    for status in statuses:
        if spans and spans[-1][2] == status.level:
            spans[-1] = (spans[-1][0], status.t_ns, status.level)
        else:
            if spans:
                spans[-1] = (spans[-1][0], status.t_ns, spans[-1][2])
            spans.append((status.t_ns, status.t_ns, status.level))
    return spans


def plot_health(health: Health, path: Path) -> None:
    """One lane per node, coloured by its level from each change to the next (bag time, hours)."""
    import matplotlib.pyplot as plt

    nodes = health.nodes()
    end_h = max((s.t_ns for s in health.statuses), default=0) / NS_PER_H
    width_h = max(end_h, 1e-3) * 0.01  # the shortest run's mark
    fig, ax = plt.subplots(figsize=(10, 0.6 * len(nodes) + 1.4))
    for row, node in enumerate(nodes):
        for start_ns, stop_ns, level in level_spans([s for s in health.statuses if s.node == node]):
            start_h = start_ns / NS_PER_H
            ax.broken_barh([(start_h, max(stop_ns / NS_PER_H - start_h, width_h))], (row - 0.35, 0.7),
                           color=COLOURS.get(level, "black"))
    ax.set_yticks(range(len(nodes)), nodes)
    ax.set_xlabel("bag time [h]")
    ax.set_title("Node health on /diagnostics")
    for level, colour in COLOURS.items():
        ax.barh([0], [0], color=colour, label=level)
    ax.legend(loc="upper right", ncol=4, fontsize="small")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def health_markdown(health: Health, image: str) -> str:
    """The timeline image and a table of every change of level or reason."""
    lines = ["", "## Node health (/diagnostics)", "", f"![node health]({image})", "",
             "| bag time [h] | node | level | reason |", "|---:|---|---|---|"]
    for before, status in health.changes():
        level = status.level if before is None or before.level == status.level else \
            f"{before.level} -> {status.level}"
        reason = status.message.replace("|", "\\|")
        lines.append(f"| {status.t_ns / NS_PER_H:.4f} | {status.node} | {level} | {reason} |")
    return "\n".join(lines) + "\n"
