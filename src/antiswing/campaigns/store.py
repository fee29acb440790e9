"""A sweep's result directory: ``results.csv`` (one row per case done, appended batch by
batch, each row with a checksum), ``sweep.json`` (what the sweep is, how far it got), locked
while a sweep writes it, and read back to resume.

A directory holding anything else is refused (as ``plan --out`` refuses a folder of other
files); so is one another sweep holds the lock of (:data:`LOCK_NAME`).
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import io
import json
import os
import re
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from antiswing.campaigns.cases import STATUSES, Case, CaseResult, Vary, toml_value
from antiswing.errors import AntiswingError
from antiswing.inputs import MAX_RESULTS_BYTES, MAX_SWEEP_META_BYTES, read_bytes
from antiswing.outputs.export import CAMPAIGN_FILE_NAMES, atomic_write
from antiswing.progress import check_interrupt, signals_blocked

__all__ = [
    "CHECK_COLUMN",
    "LOCK_NAME",
    "SWEEP_FILE_NAMES",
    "ResultStore",
    "StoredRows",
    "count_statuses",
    "metric_columns",
    "read_results",
    "results_csv",
    "sweep_dir",
]

#: Columns of results.csv before the metrics (the varied keys come between), and the last one:
#: the first 16 hex digits of the SHA-256 of the row's other cells (a row cut short or edited
#: is not trusted: its case runs again).
_LEAD = ("case_id",)
_TAIL = ("status", "message")
CHECK_COLUMN = "row_sha256"
#: The lock file a sweep holds (``flock``) while it writes its directory.
LOCK_NAME = ".sweep.lock"
#: Every file a sweep or an operability run writes in its directory.
SWEEP_FILE_NAMES = CAMPAIGN_FILE_NAMES | {LOCK_NAME}


def _row_check(cells: Sequence[str]) -> str:
    return hashlib.sha256("\x1f".join(cells).encode()).hexdigest()[:16]


_PART = re.compile(r"^\.(.+)\.[A-Za-z0-9_]+\.part$")  # atomic_write's temporary file


def _foreign_entry(d: Path) -> Path | None:
    """The first entry of ``d`` a sweep would not have written, or None. A sweep writes only
    :data:`SWEEP_FILE_NAMES` (and their temporary ``.NAME.*.part`` siblings, which a killed
    process may leave), and its sweep.json first: without one, any such file is another's
    (an ``operability.csv`` of one's own)."""
    entries = sorted(d.iterdir())
    has_meta = (d / "sweep.json").is_file()
    for entry in entries:
        m = _PART.match(entry.name)
        name = m.group(1) if m else entry.name
        if entry.is_symlink() or not entry.is_file() or name not in SWEEP_FILE_NAMES:
            return entry
        if not has_meta and name != LOCK_NAME:
            return entry
    return None


_HELD: dict[Path, int] = {}  # directories this process holds the lock of: how many times


@contextlib.contextmanager
def sweep_dir(out_dir: str | Path) -> Iterator[Path]:
    """Hold a sweep's result directory: check it holds only a sweep's files, create it, lock it
    against other processes (``flock`` on :data:`LOCK_NAME`, removed again when the block
    ends; the same process may nest).

    A directory this call created and that holds nothing when the block ends (bad input found,
    an interrupt before the first result) is removed again: nothing is left.

    Raises
    ------
    AntiswingError
        ``out_dir`` is a file, holds other files (a ``report/``, a folder of one's own), or
        another process is writing it.
    """
    d = Path(os.path.abspath(out_dir))
    if d in _HELD:
        _HELD[d] += 1
        try:
            yield d
        finally:
            _HELD[d] -= 1
        return
    if d.exists() or d.is_symlink():
        if d.is_symlink() or not d.is_dir():
            raise AntiswingError(f"--out {str(out_dir)!r} exists and is not a folder")
        foreign = _foreign_entry(d)
        if foreign is not None:
            raise AntiswingError(
                f"--out {str(out_dir)!r} holds {foreign.name!r}, which a sweep did not write; "
                "a sweep writes its results.csv and sweep.json into a folder of its own, so give "
                "a new or empty directory"
            )
    created = not d.exists()
    d.mkdir(parents=True, exist_ok=True)
    lock = d / LOCK_NAME
    fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o666)
    owned = False
    try:
        try:
            import fcntl

            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            if os.fstat(fd).st_ino != os.stat(lock).st_ino:  # removed by a sweep as it ended
                raise BlockingIOError
        except (BlockingIOError, FileNotFoundError):
            raise AntiswingError(
                f"{str(out_dir)!r} is being written by another sweep (it holds {LOCK_NAME}); "
                "wait for it to end, or choose another --out"
            ) from None
        except ImportError:  # pragma: no cover (no flock: Windows)
            pass
        owned = True
        _HELD[d] = 1
        try:
            yield d
        finally:
            del _HELD[d]
    finally:
        with signals_blocked():
            if owned:  # removed while still held: a process that opened it sees it gone
                lock.unlink(missing_ok=True)
                if created and not any(d.iterdir()):
                    d.rmdir()
            os.close(fd)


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


def _header(varies: Sequence[Vary], metrics: Sequence[str]) -> list[str]:
    return [*_LEAD, *(v.key for v in varies), *_TAIL, *metrics, CHECK_COLUMN]


def _rows_text(
    cases: Iterable[Case], results: dict[int, CaseResult], metrics: Sequence[str]
) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    for c in cases:
        r = results.get(c.case_id)
        if r is None:
            continue
        vals = [_value_cell(a.partition("=")[2]) for a in c.assignments]
        cells = [
            str(c.case_id),
            *vals,
            r.status,
            r.message,
            *(_cell(r.metrics.get(m, "")) for m in metrics),
        ]
        w.writerow([*cells, _row_check(cells)])
    return buf.getvalue()


def results_csv(
    varies: Sequence[Vary], cases: Sequence[Case], results: dict[int, CaseResult]
) -> str:
    """``results.csv``: case_id, each varied key, status, message, every metric, the row's
    checksum (:data:`CHECK_COLUMN`); rows in case order."""
    metrics = metric_columns(results[c.case_id] for c in cases if c.case_id in results)
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow(_header(varies, metrics))
    return buf.getvalue() + _rows_text(cases, results, metrics)


@dataclass(frozen=True)
class StoredRows:
    """What an earlier run left in results.csv.

    Attributes
    ----------
    results : dict of int to CaseResult
        The trusted rows, by case id.
    untrusted : int
        Rows left out: cut short or edited (their checksum does not match); they run again.
    metrics : tuple of str
        The file's metric columns.
    """

    results: dict[int, CaseResult]
    untrusted: int = 0
    metrics: tuple[str, ...] = ()


def read_results(path: Path, varies: Sequence[Vary], n_cases: int) -> StoredRows:
    """The rows of an earlier run's results.csv (none if there is no file).

    Raises
    ------
    AntiswingError
        The file is not text, or not a results.csv of this sweep (its columns).
    """
    if not path.exists():
        return StoredRows({})
    try:
        text = read_bytes(path, "the sweep's results file", MAX_RESULTS_BYTES).decode("utf-8")
    except UnicodeDecodeError as e:
        raise AntiswingError(
            f"{path} is not a sweep's results.csv (not UTF-8 text at byte {e.start}); "
            "remove it, or choose another --out"
        ) from None
    try:
        rows = list(csv.reader(io.StringIO(text)))
    except csv.Error as e:
        raise AntiswingError(f"{path} is not a sweep's results.csv ({e})") from None
    head = [*_LEAD, *(v.key for v in varies), *_TAIL]
    if not rows or rows[0][: len(head)] != head or rows[0][-1] != CHECK_COLUMN:
        raise AntiswingError(
            f"{path} does not hold this sweep's columns; choose another --out or remove it"
        )
    names = rows[0][len(head) : -1]
    out, bad = {}, 0
    for row in rows[1:]:
        if len(row) != len(rows[0]) or _row_check(row[:-1]) != row[-1]:
            bad += 1
            continue
        cid, status = int(row[0]), row[len(head) - 2]
        if not 0 <= cid < n_cases or status not in STATUSES:
            raise AntiswingError(f"{path} holds a row this sweep cannot have (case {cid})")
        metrics = {n: _uncell(x) for n, x in zip(names, row[len(head) : -1], strict=True)}
        out[cid] = CaseResult(
            cid,
            STATUSES[STATUSES.index(status)],  # type: ignore[arg-type, unused-ignore]
            row[len(head) - 1],
            {n: v for n, v in metrics.items() if v is not None},
        )
    return StoredRows(out, bad, tuple(names))


def count_statuses(results: dict[int, CaseResult]) -> dict[str, int]:
    """Cases by status (ok, missed, refused)."""
    counts: dict[str, int] = dict.fromkeys(STATUSES, 0)
    for r in results.values():
        counts[r.status] += 1
    return counts


class ResultStore:
    """A sweep's results.csv and sweep.json in a directory held by :func:`sweep_dir`.

    :meth:`resume` reads an earlier run of the same sweep; :meth:`add` appends a batch's rows
    (the whole file is rewritten only when a batch brings a metric no earlier row had, so the
    cost per case stays flat); :meth:`finish` writes the rows in case order once, at the end.

    Parameters
    ----------
    out_dir : Path
    varies : sequence of Vary
    cases : sequence of Case
    spec : dict
        What the sweep is (scenario, its digest, --set, the values, --run): an earlier run in
        ``out_dir`` is resumed only if it has the same.
    """

    def __init__(
        self, out_dir: Path, varies: Sequence[Vary], cases: Sequence[Case], spec: dict[str, Any]
    ) -> None:
        self.out_dir = out_dir
        self.varies = tuple(varies)
        self.cases = tuple(cases)
        self.spec = spec
        self.results: dict[int, CaseResult] = {}
        #: Whether an earlier run recorded the sweep as complete (rows in case order).
        self.was_complete = False
        self._metrics: list[str] | None = None  # the columns of the file on disk (None: none)

    @property
    def csv_path(self) -> Path:
        """``results.csv``."""
        return self.out_dir / "results.csv"

    @property
    def meta_path(self) -> Path:
        """``sweep.json``."""
        return self.out_dir / "sweep.json"

    def resume(self) -> StoredRows:
        """The cases an earlier run of this sweep did (its untrusted rows left out: they run
        again, and the file is rewritten without them before anything is added).

        Raises
        ------
        AntiswingError
            ``sweep.json`` is damaged or holds another sweep; ``results.csv`` is not this
            sweep's.
        """
        if not self.meta_path.exists():
            return StoredRows({})
        meta = read_bytes(self.meta_path, "the sweep's record", MAX_SWEEP_META_BYTES)
        try:
            old = json.loads(meta.decode("utf-8"))
            if not isinstance(old, dict):
                raise ValueError("not a JSON object")
        except (ValueError, UnicodeDecodeError) as e:
            raise AntiswingError(
                f"{self.meta_path} is damaged ({type(e).__name__}: {str(e)[:80]}); remove the "
                "folder to start again, or choose another --out"
            ) from None
        if old.get("spec") != self.spec:
            raise AntiswingError(
                f"{str(self.out_dir)!r} holds another sweep (other scenario, values or --run); "
                "choose another --out, or remove it to start again"
            )
        stored = read_results(self.csv_path, self.varies, len(self.cases))
        self.results = dict(stored.results)
        self.was_complete = old.get("complete") is True and not stored.untrusted
        if self.csv_path.exists():
            self._metrics = list(stored.metrics)
            with open(self.csv_path, "rb") as f:
                f.seek(max(0, self.csv_path.stat().st_size - 1))
                cut = f.read(1) != b"\n"  # a row cut short as the file was written
            if stored.untrusted or cut:
                self._rewrite()
        return stored

    def _rewrite(self) -> None:
        self._metrics = metric_columns(
            self.results[c.case_id] for c in self.cases if c.case_id in self.results
        )
        atomic_write(self.csv_path, results_csv(self.varies, self.cases, self.results).encode())

    def add(self, batch: Sequence[CaseResult], meta: dict[str, Any]) -> None:
        """Record a batch: its rows appended to results.csv (flushed to disk), then
        ``meta`` written as sweep.json."""
        self.results.update((r.case_id, r) for r in batch)
        check_interrupt()
        known = self._metrics
        if known is None:  # the first write: sweep.json first, so the folder is known a sweep's
            self.write_meta(meta)
        if known is None or any(m not in known for r in batch for m in r.metrics):
            self._rewrite()
        else:
            by_id = {r.case_id: r for r in batch}
            text = _rows_text((self.cases[i] for i in sorted(by_id)), by_id, known)
            with signals_blocked(), open(self.csv_path, "a", encoding="utf-8") as f:
                f.write(text)
                f.flush()
                os.fsync(f.fileno())
        self.write_meta(meta)

    def finish(self, meta: dict[str, Any]) -> None:
        """The rows in case order (one rewrite), then sweep.json."""
        self._rewrite()
        self.write_meta(meta)

    def write_meta(self, meta: dict[str, Any]) -> None:
        """Write sweep.json (atomically): ``meta`` with the spec first."""
        doc = {"spec": self.spec, **meta}
        atomic_write(self.meta_path, (json.dumps(doc, indent=2) + "\n").encode())
