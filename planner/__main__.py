"""``python -m planner`` is the ``planner`` command."""

import sys

from planner.cli import main

sys.exit(main())
