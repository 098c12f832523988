"""The controller's side of a segment boundary: how long to wait for the next segment's law.

The twin of the plant's ``physics.lockstep.CommandWatchdog``. At the end of the law in hand the
controller keeps the pending step unanswered and waits for the guidance's next law; if none comes
within the timeout (wall time: a dead guidance), the law is lost and the controller commands 0 A,
one step per tick, until a new law arrives. Plain Python on wall-time seconds, so that the node
only reads clocks and converts messages.
"""

RETRY, LOSE, COAST = "retry", "lose", "coast"
"""What :meth:`LawWatchdog.tick` asks of the node: try the pending step again with the law in
hand; the timeout passed, lose the law and command 0 A; the law is lost, command 0 A."""


class LawWatchdog:
    """Wall time the pending step has waited for a law that covers it."""

    def __init__(self) -> None:
        self.since_s = 0.0
        """Wall time from which the wait counts [s]."""

    def restart(self, now_s: float) -> None:
        """A new step waits (or the wait is not the guidance's: readers not matched yet)."""
        self.since_s = now_s

    def waited_s(self, now_s: float) -> float:
        return now_s - self.since_s

    def tick(self, now_s: float, timeout_s: float, law_lost: bool) -> str:
        """``COAST`` once the law is lost, ``LOSE`` the first tick after ``timeout_s`` of waiting,
        else ``RETRY``."""
        if law_lost:
            return COAST
        if self.waited_s(now_s) > timeout_s:
            return LOSE
        return RETRY
