"""``python -m antiswing.cli``: the same as the ``antiswing`` command."""

import sys

from antiswing.cli.main import main

sys.exit(main())
