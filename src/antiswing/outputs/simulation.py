"""The files of ``antiswing simulate``: ``simulation.json``, ``simulation.csv``, a figure.

Rendered in memory (:func:`render_simulation`), then written atomically with
:func:`antiswing.outputs.export.write_outputs`, so a failed run writes nothing.
"""

from __future__ import annotations

import io
import json
from typing import TYPE_CHECKING

import numpy as np

from antiswing.outputs.export import figure_png

if TYPE_CHECKING:
    from antiswing.simulation.closedloop import ClosedLoopResult

__all__ = ["render_simulation"]


def render_simulation(
    res: ClosedLoopResult, rate_hz: float, *, figures: bool = True
) -> dict[str, bytes]:
    """File name -> bytes: ``simulation.json`` (``res.metrics``), ``simulation.csv`` at
    ``rate_hz`` (SI units, radians), and ``simulation.png`` unless ``figures`` is False."""
    cols, table = res.table(rate_hz)
    if not np.all(np.isfinite(table)):
        raise ValueError("the simulation holds a non-finite value; nothing written")
    buf = io.StringIO()
    buf.write(",".join(cols) + "\n")
    np.savetxt(buf, table, delimiter=",", fmt="%.12g")
    out = {
        "simulation.json": (json.dumps(res.metrics, indent=2, allow_nan=False) + "\n").encode(),
        "simulation.csv": buf.getvalue().encode(),
    }
    if figures:
        out["simulation.png"] = figure_png(res.plot())
    return out
