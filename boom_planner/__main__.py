"""``python -m boom_planner``: the ``boom-plan`` command line."""

import sys

from .cli import main

sys.exit(main())
