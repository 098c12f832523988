"""Standard output with every control character but the newline escaped, so that text from input
(a path, a name) never reaches a terminal raw, whichever line prints it."""

import sys

from edt_tools.inputs.limits import escaped


class EscapedStream:
    """A text stream that writes through ``stream`` with :func:`escaped` applied."""

    def __init__(self, stream) -> None:
        self.stream = stream

    def write(self, text: str) -> int:
        return self.stream.write(escaped(text))

    def __getattr__(self, name: str):
        return getattr(self.stream, name)


def escape_stdout() -> None:
    if not isinstance(sys.stdout, EscapedStream):
        sys.stdout = EscapedStream(sys.stdout)
