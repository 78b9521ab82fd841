"""``python -m planner.cli`` is the ``planner`` command too."""

import sys

from planner.cli.entry import main

sys.exit(main())
