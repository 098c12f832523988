"""ROS domain ids for the tests' graphs that no other test session on the machine holds at the time.

Every graph a test starts runs in its own ROS_DOMAIN_ID (discovery stays on localhost). Two graphs
in one domain see each other's endpoints, and ``/clock`` is not namespaced: both plants would drive
every node's sim time (the guidance's action server expires results on it). Ids spread by pid
alone meet when several test sessions run at once (CI runners, or people, sharing a machine), so
an id is taken with an exclusive lock on ``<tmp>/edt_ros_domains/<id>.lock`` (``fcntl.flock``: it
goes with the process, even one killed with ``kill -9``). A session keeps its last ``KEEP`` ids
locked (a graph lives for one test; the tests run one at a time) and releases older ones.
"""

import fcntl
import itertools
import os
import tempfile
from collections import deque
from pathlib import Path

IDS = range(1, 102)
"""Valid ids (0-101 with Fast DDS's port mapping); 0 is left to the user's own graphs."""
KEEP = 8
LOCK_DIR = Path(tempfile.gettempdir()) / "edt_ros_domains"

_held: deque = deque()
_calls = itertools.count()


def unique_domain() -> int:
    """A ROS_DOMAIN_ID that no other process taking its ids here holds now."""
    LOCK_DIR.mkdir(parents=True, exist_ok=True)
    start = (os.getpid() * 7 + next(_calls) * 13) % len(IDS)
    held = {domain for domain, _ in _held}
    for k in range(len(IDS)):
        domain = IDS[(start + k) % len(IDS)]
        if domain in held:
            continue
        lock = open(LOCK_DIR / f"{domain}.lock", "w")  # held (locked) until released
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            lock.close()
            continue
        _held.append((domain, lock))
        while len(_held) > KEEP:
            _held.popleft()[1].close()  # closing the file releases its lock
        return domain
    raise RuntimeError(f"all ROS domain ids {IDS.start}-{IDS.stop - 1} are locked in {LOCK_DIR}")
