"""The ``edt`` command line: every subcommand (its arguments, checks of bad input, exit codes) and
the arguments they share; the top layer, importing the other subpackages."""
