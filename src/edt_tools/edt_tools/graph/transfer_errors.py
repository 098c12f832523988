"""The errors that end ``edt transfer``'s flight, each with the command's exit status."""


class TransferError(RuntimeError):
    """The graph could not fly the transfer; the message names the node or the reason."""

    exit_code = 1


class TransferRefusedError(TransferError):
    """The transfer was not started: its domain is in use (or invalid); nothing ran."""

    exit_code = 2
