"""``python -m edt_tools``: the ``edt`` command line."""

import sys

from edt_tools.cli.main import main

sys.exit(main())
