"""A sweep's results on disk: ``results.csv`` (one row per case done) and reading it back to
resume."""

from __future__ import annotations

import csv
import io
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from antiswing.campaigns.cases import STATUSES, Case, CaseResult, Vary, toml_value
from antiswing.errors import AntiswingError

__all__ = ["count_statuses", "metric_columns", "read_results", "results_csv"]

#: Columns of results.csv before the metrics (the varied keys come between).
_LEAD = ("case_id",)
_TAIL = ("status", "message")


def _cell(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def _value_cell(item: str) -> str:
    """A varied value in results.csv: a string as itself, anything else as its TOML text."""
    v = toml_value(item)
    return v if isinstance(v, str) else item


def _uncell(text: str) -> Any:
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    try:
        return float(text)
    except ValueError:
        return text


def metric_columns(results: Iterable[CaseResult]) -> list[str]:
    """Every metric name of ``results``, in first-seen order."""
    names: dict[str, None] = {}
    for r in results:
        names.update(dict.fromkeys(r.metrics))
    return list(names)


def results_csv(
    varies: Sequence[Vary], cases: Sequence[Case], results: dict[int, CaseResult]
) -> str:
    """``results.csv``: case_id, each varied key, status, message, every metric."""
    metrics = metric_columns(results[c.case_id] for c in cases if c.case_id in results)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([*_LEAD, *(v.key for v in varies), *_TAIL, *metrics])
    for c in cases:
        r = results.get(c.case_id)
        if r is None:
            continue
        vals = [_value_cell(a.partition("=")[2]) for a in c.assignments]
        w.writerow(
            [c.case_id, *vals, r.status, r.message, *(_cell(r.metrics.get(m, "")) for m in metrics)]
        )
    return buf.getvalue()


def read_results(path: Path, varies: Sequence[Vary], n_cases: int) -> dict[int, CaseResult]:
    """The rows of an earlier run's results.csv."""
    if not path.exists():
        return {}
    rows = list(csv.reader(io.StringIO(path.read_text(encoding="utf-8"))))
    head = [*_LEAD, *(v.key for v in varies), *_TAIL]
    if not rows or rows[0][: len(head)] != head:
        raise AntiswingError(
            f"{path} does not hold this sweep's columns; choose another --out or remove it"
        )
    names = rows[0][len(head) :]
    out = {}
    for row in rows[1:]:
        cid, status = int(row[0]), row[len(head) - 2]
        if not 0 <= cid < n_cases or status not in STATUSES:
            raise AntiswingError(f"{path} holds a row this sweep cannot have (case {cid})")
        metrics = {n: _uncell(x) for n, x in zip(names, row[len(head) :], strict=True)}
        out[cid] = CaseResult(
            cid,
            STATUSES[STATUSES.index(status)],  # type: ignore[arg-type, unused-ignore]
            row[len(head) - 1],
            {n: v for n, v in metrics.items() if v is not None},
        )
    return out


def count_statuses(results: dict[int, CaseResult]) -> dict[str, int]:
    """Cases by status (ok, missed, refused)."""
    counts: dict[str, int] = dict.fromkeys(STATUSES, 0)
    for r in results.values():
        counts[r.status] += 1
    return counts


# ----------------------------------------------------------------------------------------------
