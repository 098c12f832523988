"""ROS domain ids for graphs that must not meet: ``edt transfer``'s and the tests'.

Two graphs in one ROS domain see each other's endpoints, and ``/clock`` is not namespaced: both
plants would drive every node's sim time and both recorders would record both graphs. So each
``edt transfer`` flies in a domain of its own, and the tests give each graph they start one.

Ids are taken with exclusive locks on files in ``<tmp>/edt_ros_domains`` (``fcntl.flock``: a lock
goes with its process, even one killed with ``kill -9``; the file holds the holder's pid):

- ``<id>.lock``: the id is taken (by a test session, or by a transfer that picked it itself);
- ``<id>.transfer.lock``: an ``edt transfer`` graph runs in the domain.

A transfer given no domain takes a free id of :data:`IDS` with both locks. A transfer given one
(``--domain-id``, or ``ROS_DOMAIN_ID`` set in its environment: a test that took the id passes it
so) takes the transfer lock only, and is refused if another transfer holds it. A graph that was
not started by ``edt transfer`` (``ros2 launch``, compose, a user's own nodes) holds no lock; the
transfer looks for it in the domain before starting (:func:`graph_in_use`).
"""

import fcntl
import os
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

IDS = range(1, 102)
"""Ids handed out (0-101 map to ports below Linux's ephemeral range); 0 is left to the user."""
VALID_IDS = range(0, 233)
"""Every id Fast DDS maps to valid ports (the ROS 2 limit: 0-232)."""
LOCK_DIR = Path(tempfile.gettempdir()) / "edt_ros_domains"
GRAPH_LOOK_S = 1.5
"""How long a transfer in a domain it was given looks for another graph there before starting
[s]. A new participant with the graph's Fast DDS profile (announced every 0.5 s) found one
present in 0-0.74 s (20 tries, load 11 on 2 cores); a graph on Fast DDS's defaults (announced
every 3 s) took up to 2.4 s, and may be missed."""


class DomainUnavailableError(RuntimeError):
    """The domain asked for is in use (or no id is free); the message says which and by whom."""


def _try_lock(path: Path) -> IO[str] | None:
    """``path`` opened and locked (our pid written in it), or None if another process holds it."""
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
    except PermissionError:  # another user's lock file: theirs
        return None
    lock = os.fdopen(fd, "r+")
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        lock.close()
        return None
    lock.truncate(0)
    lock.write(f"{os.getpid()}\n")
    lock.flush()
    return lock


def holder(path: Path) -> str:
    """'pid N' of the process that wrote the lock file (as far as it says)."""
    try:
        pid = path.read_text().strip()
    except OSError:
        pid = ""
    return f"pid {pid}" if pid.isdigit() else "another process"


def lock_path(domain: int, kind: str = "") -> Path:
    LOCK_DIR.mkdir(parents=True, exist_ok=True)
    return LOCK_DIR / f"{domain}{'.' + kind if kind else ''}.lock"


@dataclass
class DomainLock:
    """A domain id and the locks this process holds on it (released by :meth:`release`)."""

    domain: int
    locks: list[IO[str]] = field(default_factory=list)

    def release(self) -> None:
        for lock in self.locks:
            lock.close()  # closing the file releases its lock
        self.locks.clear()

    def __enter__(self) -> "DomainLock":
        return self

    def __exit__(self, *_exc) -> None:
        self.release()


def free_domain(start: int, skip: set[int] | frozenset[int] = frozenset(), transfer: bool = False
                ) -> DomainLock:
    """The first id of :data:`IDS` from index ``start`` on (cyclically) that nobody holds, locked;
    with ``transfer`` its transfer lock too."""
    for k in range(len(IDS)):
        domain = IDS[(start + k) % len(IDS)]
        if domain in skip:
            continue
        lock = _try_lock(lock_path(domain))
        if lock is None:
            continue
        held = DomainLock(domain, [lock])
        if transfer:
            graph_lock = _try_lock(lock_path(domain, "transfer"))
            if graph_lock is None:  # a transfer told to fly there runs in it
                held.release()
                continue
            held.locks.append(graph_lock)
        return held
    raise DomainUnavailableError(f"all ROS domain ids {IDS.start}-{IDS.stop - 1} are taken "
                                 f"(locks in {LOCK_DIR})")


def requested_domain(explicit: int | None, environ: dict[str, str] | None = None) -> int | None:
    """The domain a transfer was given: ``explicit`` (``--domain-id``), else ``ROS_DOMAIN_ID``
    if set and not empty, else None (it picks one itself)."""
    if explicit is None:
        text = (os.environ if environ is None else environ).get("ROS_DOMAIN_ID", "").strip()
        if not text:
            return None
        try:
            explicit = int(text)
        except ValueError:
            raise DomainUnavailableError(f"ROS_DOMAIN_ID: must be an integer {VALID_IDS.start}-"
                                    f"{VALID_IDS.stop - 1}, got {text[:20]!r}") from None
    if explicit not in VALID_IDS:
        raise DomainUnavailableError(f"domain id {explicit}: must be {VALID_IDS.start}-{VALID_IDS.stop - 1}")
    return explicit


def claim_transfer_domain(requested: int | None) -> DomainLock:
    """The domain of one transfer's graph, locked: ``requested``, refused if another transfer
    flies in it, or (None) a free id of :data:`IDS`."""
    if requested is None:
        return free_domain(os.getpid() % len(IDS), transfer=True)
    path = lock_path(requested, "transfer")
    lock = _try_lock(path)
    if lock is None:
        raise DomainUnavailableError(f"domain {requested} is in use: another edt transfer ({holder(path)}) "
                                "flies in it; give another --domain-id, or none to get a free one")
    return DomainLock(requested, [lock])


def graph_in_use(domain: int, namespace: str, look_s: float = GRAPH_LOOK_S,
                 interrupted: Callable[[], None] = lambda: None) -> str | None:
    """Why ``domain`` already has a graph that would meet one in ``namespace``, or None when
    ``look_s`` passed without one: a ``/clock`` publisher (plants share it, whatever their
    namespace), a published topic or a node in ``namespace``. Looks with a node of its own on a private
    rclpy Context; ``interrupted()`` is called between looks (it may raise to stop)."""
    import rclpy
    from rclpy.node import Node

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain)
    try:
        node = Node("edt_domain_look", context=context)
        try:
            return _look(node, namespace, look_s, interrupted)
        finally:
            node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def _look(node, namespace: str, look_s: float, interrupted: Callable[[], None]) -> str | None:
    prefix = namespace.rstrip("/") + "/"
    deadline = time.monotonic() + look_s
    while True:
        clocks = node.get_publishers_info_by_topic("/clock")
        if clocks:
            who = clocks[0].node_namespace.rstrip("/") + "/" + clocks[0].node_name
            return f"its /clock has a publisher ({who}): another graph runs there"
        # a topic someone publishes in the namespace (a reader alone, e.g. a tool waiting for the
        # graph's elements in another process, is no graph)
        topics = [name for name, _ in node.get_topic_names_and_types()
                  if name.startswith(prefix) and node.get_publishers_info_by_topic(name)]
        if topics:
            return f"namespace {namespace} is in use there (topic {topics[0]} has a publisher)"
        nodes = [f"{ns.rstrip('/')}/{name}" for name, ns in node.get_node_names_and_namespaces()]
        nodes = [n for n in nodes if n.startswith(prefix)]
        if nodes:
            return f"namespace {namespace} is in use there (node {nodes[0]})"
        if time.monotonic() >= deadline:
            return None
        interrupted()
        time.sleep(0.02)
