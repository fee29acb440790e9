"""The self-contained interactive HTML report of a scenario: every method side by side.

The parts: :mod:`~antiswing.outputs.report.page` (page assembly and sections,
:func:`build_report`, :func:`write_report`), :mod:`~antiswing.outputs.report.figures` (the
plotly figures) and :mod:`~antiswing.outputs.report.tables` (HTML tables and the formatting of
their cells).
"""

from antiswing.outputs.report.figures import ANIMATION_FRAMES, MAX_POINTS
from antiswing.outputs.report.page import PLOT_IDS, REPORT_NAME, build_report, write_report

__all__ = [
    "ANIMATION_FRAMES",
    "MAX_POINTS",
    "PLOT_IDS",
    "REPORT_NAME",
    "build_report",
    "write_report",
]
