"""The ``edt`` command line: the subcommands' shared arguments and the in-process commands."""
