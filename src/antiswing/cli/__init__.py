"""The ``antiswing`` command line (``antiswing.cli:main``): a thin layer over the library.

``main`` and ``build_parser`` are in :mod:`antiswing.cli.main`; the commands of one scenario
in :mod:`antiswing.cli.commands`, of many runs in :mod:`antiswing.cli.campaigns`; what they
share in :mod:`antiswing.cli.common`. Nothing heavy is imported here (not even numpy).
"""

from antiswing.cli.common import EXIT_BAD_INPUT, EXIT_INTERRUPTED, EXIT_MISSED_OBJECTIVE
from antiswing.cli.main import build_parser, main

__all__ = ["EXIT_BAD_INPUT", "EXIT_INTERRUPTED", "EXIT_MISSED_OBJECTIVE", "build_parser", "main"]
