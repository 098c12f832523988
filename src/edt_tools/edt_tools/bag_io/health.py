"""The nodes' health in a bag: their ``/diagnostics`` statuses and their lifecycle transitions.

Each node gives a status a step (tens of thousands in a flight), read with rosbags' deserialiser.
Times are bag times [ns]: a status's header stamp (the node's sim time), a transition the sim time the bag
had reached when the recorder got it (1 ns apart, in the order they came).
"""

from dataclasses import dataclass, field
from pathlib import Path

from edt_tools.bag_io.recovery import open_reader
from edt_tools.bag_io.typestore import edt_typestore

LEVELS = {0: "OK", 1: "WARN", 2: "ERROR", 3: "STALE"}
"""``diagnostic_msgs/DiagnosticStatus`` levels by value."""


@dataclass(frozen=True)
class Status:
    t_ns: int
    node: str
    """The node's fully qualified name (``/edt/plant``)."""
    level: str
    message: str
    values: dict[str, str]


@dataclass(frozen=True)
class Transition:
    t_ns: int
    node: str
    """The node's fully qualified name."""
    start: str
    goal: str


@dataclass
class Health:
    statuses: list[Status] = field(default_factory=list)
    transitions: list[Transition] = field(default_factory=list)

    def changes(self) -> list[tuple[Status | None, Status]]:
        """Every status whose level or reason differs from its node's previous one, with that
        previous one (None for a node's first status), in bag order."""
        last: dict[str, Status] = {}
        out = []
        for status in self.statuses:
            before = last.get(status.node)
            if before is None or (before.level, before.message) != (status.level, status.message):
                out.append((before, status))
            last[status.node] = status
        return out

    def nodes(self) -> list[str]:
        return sorted({s.node for s in self.statuses})


def read_health(bag_path: str | Path) -> Health:
    """The statuses and transitions of the bag (empty if it recorded none)."""
    health = Health()
    with open_reader(Path(bag_path), edt_typestore()) as reader:  # a killed recorder's bag too
        kinds = ("diagnostic_msgs/msg/DiagnosticArray", "lifecycle_msgs/msg/TransitionEvent")
        wanted = [c for c in reader.connections if c.msgtype in kinds]
        if not wanted:  # rosbags reads every connection when given none
            return health
        for conn, t_ns, data in reader.messages(connections=wanted):
            msg = reader.deserialize(data, conn.msgtype)
            if conn.msgtype.startswith("lifecycle_msgs"):
                node = conn.topic.rsplit("/", 1)[0]
                health.transitions.append(Transition(t_ns, node, msg.start_state.label, msg.goal_state.label))
                continue
            for status in msg.status:
                level = status.level if isinstance(status.level, int) else int.from_bytes(bytes(status.level))
                health.statuses.append(Status(t_ns, status.name, LEVELS.get(level, str(level)),
                                              status.message, {kv.key: kv.value for kv in status.values}))
    return health
