"""SIGINT, SIGTERM and SIGHUP while ``edt transfer`` flies: noted, then acted on between steps.

Python's defaults would end the orchestrator in the middle of anything (SIGTERM and SIGHUP kill
it at once; a second Ctrl-C raises KeyboardInterrupt inside the shutdown), and the nodes, which
run in sessions of their own so that it decides the order of their shutdown, would fly on. Within
:class:`StopSignals` a signal only records itself; the orchestrator's wait loops call
:meth:`StopSignals.check`, which raises :class:`Stopped` at the first one, and the ordered
shutdown that follows is not cut short by more signals. The exit status is the shell's for the
signal (130, 143, 129).
"""

import signal
import threading
from types import FrameType

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class Stopped(BaseException):
    """A stop signal arrived (a BaseException, as KeyboardInterrupt: not caught as an error)."""

    def __init__(self, signum: int) -> None:
        self.signum = signum
        super().__init__(f"stopped by {self.name}")

    @property
    def name(self) -> str:
        return signal.Signals(self.signum).name

    @property
    def exit_code(self) -> int:
        """128 + the signal's number, as a shell reports a command the signal ended."""
        return 128 + self.signum


class StopSignals:
    """Installs the handlers on entry (main thread only; a signal ignored already, as under
    ``nohup``, stays ignored) and restores the previous ones on exit; on exit, a signal that
    arrived and was not raised yet is raised as :class:`Stopped`."""

    def __init__(self) -> None:
        self.signum: int | None = None
        self.count = 0
        self._raised = False
        self._previous: dict[int, object] = {}

    def _note(self, signum: int, _frame: FrameType | None) -> None:
        self.count += 1
        if self.signum is None:
            self.signum = signum

    def check(self) -> None:
        """Raise :class:`Stopped` if a stop signal arrived (once)."""
        if self.signum is not None and not self._raised:
            self._raised = True
            raise Stopped(self.signum)

    def __enter__(self) -> "StopSignals":
        if threading.current_thread() is threading.main_thread():
            for signum in STOP_SIGNALS:
                if signal.getsignal(signum) is not signal.SIG_IGN:  # nohup, a background job
                    self._previous[signum] = signal.signal(signum, self._note)
        return self

    def __exit__(self, exc_type, exc, _tb) -> None:
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)
        self._previous.clear()
        if exc_type is not Stopped:
            self.check()
