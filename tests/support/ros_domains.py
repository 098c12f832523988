"""ROS domain ids for the tests' graphs that no other test session or transfer on the machine holds.

Every graph a test starts runs in its own ROS_DOMAIN_ID (discovery stays on localhost): two graphs
in one domain see each other's endpoints and each other's ``/clock``. The ids come from
``edt_tools.graph.ros_domains`` (a lock file per id, shared with ``edt transfer``'s own choice of a
domain), so concurrent sessions and transfers never share one (each pytest-xdist worker is a
session of its own). A session keeps its last ``KEEP`` ids locked (a graph lives for one test)
and releases older ones.
"""

import itertools
import os
from collections import deque

from edt_tools.graph.ros_domains import IDS, DomainLock, free_domain

KEEP = 8

_held: deque[DomainLock] = deque()
_calls = itertools.count()


def unique_domain() -> int:
    """A ROS_DOMAIN_ID that no other process taking its ids from edt_tools.graph.ros_domains holds now."""
    start = (os.getpid() * 7 + next(_calls) * 13) % len(IDS)
    held = free_domain(start, skip={lock.domain for lock in _held})
    _held.append(held)
    while len(_held) > KEEP:
        _held.popleft().release()
    return held.domain
