"""Sending a ``Transfer`` goal and getting its result so that a lost reply cannot hang the client.

The guidance's action server (rclpy on Fast DDS) drops its reply to a request when its reply
writer has not matched the client's reply reader yet: rmw_fastrtps waits 100 ms for that match,
then gives up (``client will not receive response``), and rclpy logs ``Failed to send goal
response`` and never executes that goal. So right after a server or a client starts, on a loaded
machine, a goal can get no answer at all. :func:`send_goal` sends the goal again (a new goal id)
while no answer comes: a goal whose reply was dropped is never executed, so nothing runs twice;
a reply that was only late makes the guidance fly the first goal and abort the later one with
``BUSY``, and the first one answered (the first sent) is the one returned. :func:`get_result`
asks for the result again once the goal's status is terminal and no result came (the same drop,
for a goal that ends at once, e.g. ``PLANT_LOST``).

Both take the caller's ``spin_until(predicate, limit_s) -> bool``: the caller's executor, and
whatever else it does while it waits (``edt transfer`` supervises its node processes).
"""

import time
from collections.abc import Callable

from action_msgs.msg import GoalStatus

ANSWER_S = 5.0
"""Wall time without an answer after which a goal (or result request) is sent again [s]."""

TERMINAL = (GoalStatus.STATUS_SUCCEEDED, GoalStatus.STATUS_ABORTED, GoalStatus.STATUS_CANCELED)

SpinUntil = Callable[[Callable[[], bool], float], bool]


class NoAnswerError(TimeoutError):
    """The action server answered none of the requests within the limit."""


def send_goal(client, goal, spin_until: SpinUntil, limit_s: float, feedback=None,
              stop: Callable[[], bool] = lambda: False, answer_s: float = ANSWER_S,
              on_resend: Callable[[int], None] | None = None):
    """Send ``goal`` until the server answers; return the goal handle of the first send answered
    (accepted or not), or None as soon as ``stop()`` is true. Raises :class:`NoAnswerError` after
    ``limit_s``. ``on_resend(n)`` is called before the n-th send (n >= 2)."""
    deadline = time.monotonic() + limit_s
    sends: list = []
    while True:
        if sends and on_resend is not None:
            on_resend(len(sends) + 1)
        sends.append(client.send_goal_async(goal, feedback_callback=feedback))
        wait = max(0.0, min(answer_s, deadline - time.monotonic()))
        spin_until(lambda: stop() or any(s.done() for s in sends), wait)
        if stop():
            return None
        # replies of one server arrive in the order of the requests: the first one done is the
        # goal the guidance executes first (a later duplicate is aborted with BUSY)
        for send in sends:
            if send.done():
                return send.result()
        if time.monotonic() >= deadline:
            raise NoAnswerError(f"no answer to {len(sends)} goal request(s) in {limit_s:g} s")


def get_result(handle, spin_until: SpinUntil, limit_s: float, stop: Callable[[], bool] = lambda: False,
               ended: Callable[[], bool] = lambda: False, answer_s: float = ANSWER_S):
    """The result response of an accepted goal (``.status``, ``.result``), or None as soon as
    ``stop()`` is true. The result is asked again every ``answer_s`` once the goal has ended (its
    status is terminal, or ``ended()``, e.g. an inactive law). Raises :class:`NoAnswerError` after
    ``limit_s``."""
    deadline = time.monotonic() + limit_s
    get = handle.get_result_async()
    while True:
        wait = max(0.0, min(answer_s, deadline - time.monotonic()))
        if spin_until(lambda get=get: stop() or get.done(), wait):
            return None if stop() else get.result()
        if time.monotonic() >= deadline:
            raise NoAnswerError(f"no transfer result in {limit_s:g} s")
        if handle.status in TERMINAL or ended():
            get = handle.get_result_async()  # the goal has ended: its result reply was dropped
