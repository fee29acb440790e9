"""Small linear programs in HiGHS (``highspy``), re-solved as rows are added.

The ``robust`` method's sequential linear programming (:mod:`antiswing.planning.minimax_slp`)
solves some 30 small dense LPs per design: :class:`LinearProgram` passes them to one silent HiGHS
instance (:func:`highs`), adds rows to a solved LP and carries a basis over between LPs.
"""

from __future__ import annotations

import os
import sys
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["LinearProgram", "basic_status", "highs"]

FloatArray = NDArray[np.float64]


_SOLVER: list[object] = []


def highs() -> Any:
    """One HiGHS instance for the process (``highspy``), silent.

    HiGHS's constructor prints its banner on the C level's stdout once per process, before any
    option can be set; that one construction runs with file descriptor 1 on ``/dev/null`` so that
    a command's output (``--json``, CSV on stdout) stays clean.
    """
    if not _SOLVER:
        import highspy

        sys.stdout.flush()
        saved = os.dup(1)
        try:
            with open(os.devnull, "w") as null:
                os.dup2(null.fileno(), 1)
                h = highspy.Highs()  # type: ignore[no-untyped-call]
        finally:
            os.dup2(saved, 1)
            os.close(saved)
        h.setOptionValue("output_flag", False)
        h.setOptionValue("presolve", "off")
        _SOLVER.append(h)
    return _SOLVER[0]


_INDEX: dict[int, NDArray[np.int32]] = {}


def _dense_index(n: int, m: int) -> NDArray[np.int32]:
    """The column indices of ``m`` dense rows of ``n`` entries, row by row (HiGHS's sparse
    format), ``(0 .. n - 1)`` repeated ``m`` times; one array per ``n``, grown as needed."""
    have = _INDEX.get(n)
    if have is None or have.size < n * m:
        have = _INDEX[n] = np.tile(np.arange(n, dtype=np.int32), max(m, 1024))
    return have[: n * m]


#: How many LPs the solver was given (a :class:`LinearProgram` knows whether it is the last).
_MODELS = [0]


class LinearProgram:
    """``min cost x`` s.t. ``row_lo <= M x <= row_hi``, ``lo <= x <= hi``, in HiGHS (``highspy``).

    scipy's ``linprog`` (the same HiGHS) re-validates and copies its whole problem on every call
    and cannot add rows to a solved LP nor start from a basis; the SLP solves some 30 small LPs
    per design, so their overhead was most of its time. Here rows are added to the solved LP
    (the dual simplex re-solves from its basis) and a basis is carried over between LPs.
    """

    def __init__(
        self,
        cost: FloatArray,
        lo: FloatArray,
        hi: FloatArray,
        M: FloatArray,
        row_lo: FloatArray,
        row_hi: FloatArray,
    ) -> None:
        import highspy

        self.h = h = highs()
        n, m = cost.size, M.shape[0]
        # the arrays' overload: numpy arrays reach HiGHS as buffers (a HighsLp's fields would
        # be converted element by element)
        h.passModel(
            n,
            m,
            M.size,
            int(highspy.MatrixFormat.kRowwise),
            int(highspy.ObjSense.kMinimize),
            0.0,
            cost,
            lo,
            hi,
            row_lo,
            row_hi,
            np.arange(0, M.size + 1, n, dtype=np.int32),
            _dense_index(n, m),
            np.ascontiguousarray(M, dtype=float).ravel(),
            np.zeros(n, dtype=np.int32),  # all continuous (HiGHS reads n entries even if empty)
        )
        self.n = n
        _MODELS[0] += 1
        self.model = _MODELS[0]

    def current(self) -> bool:
        """Whether the solver still holds this LP (no other was passed since)."""
        return self.model == _MODELS[0]

    def bounds(self, lo: FloatArray, hi: FloatArray) -> None:
        """New bounds on all columns; the basis is kept."""
        self.h.changeColsBounds(self.n, np.arange(self.n, dtype=np.int32), lo, hi)

    def add_rows(self, M: FloatArray, row_hi: FloatArray) -> None:
        """Append the rows ``M x <= row_hi`` (dense, shape (m, n))."""
        m = M.shape[0]
        if m == 0:
            return
        starts = np.arange(0, M.size, self.n)
        index = _dense_index(self.n, m)
        self.h.addRows(m, np.full(m, -np.inf), row_hi, M.size, starts, index, M.ravel())

    def solve(self) -> FloatArray | None:
        """The optimal ``x``, or None if HiGHS finds none."""
        import highspy

        self.h.run()
        if self.h.getModelStatus() != highspy.HighsModelStatus.kOptimal:
            return None
        return np.asarray(self.h.getSolution().col_value, dtype=float)

    def snapshot(self) -> Any:
        """The optimal basis as HiGHS holds it (a ``HighsBasis``, a copy: its ``col_status``
        and ``row_status`` become Python lists only when read)."""
        return self.h.getBasis()

    def basis(self) -> tuple[list[Any], list[Any]]:
        """The optimal basis: column and row statuses."""
        b = self.snapshot()
        return list(b.col_status), list(b.row_status)

    def warm_start(self, cols: list[Any], rows: list[Any]) -> None:
        """Start the next solve from these statuses.

        They must be a consistent basis (as many basic variables as rows, as the previous LP's
        statuses with each new row basic are), passed as such: not 'alien', which HiGHS would
        first factor and repair (the same basis, one factorisation more per LP). HiGHS refuses
        an inconsistent one, and the solve then starts from the slack basis."""
        import highspy

        b = highspy.HighsBasis()
        b.col_status, b.row_status = cols, rows
        b.alien = False
        b.valid = True
        self.h.setBasis(b)


def basic_status() -> Any:
    """HiGHS's status of a basic row (a new row enters the basis with its slack basic)."""
    import highspy

    return highspy.HighsBasisStatus.kBasic
