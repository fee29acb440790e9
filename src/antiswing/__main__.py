"""``python -m antiswing``: the same as the ``antiswing`` command."""

import sys

from antiswing.cli import main

sys.exit(main())
