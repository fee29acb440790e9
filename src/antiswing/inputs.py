"""Bounded reading of input files: a regular file of at most a documented size, or a one-line
:class:`~antiswing.errors.ScenarioError`; and the checks of an output path (``--out``).

Every file a command reads on the user's behalf (the scenario TOML, a motion log, an RAO table)
goes through :func:`read_bytes`: a FIFO, a device (``/dev/zero``), a socket is refused before it
is read (so it can neither block nor grow without end), and a regular file is read up to its
limit plus one byte, so a file over the limit is refused without being held in memory. The
limits (``docs/scenario.md``, "Input files and their bounds") keep every parse, and what is
built from it, within a few hundred MB.
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

from antiswing.errors import AntiswingError, ScenarioError

__all__ = [
    "MAX_MOTION_BYTES",
    "MAX_MOTION_ROWS",
    "MAX_RAO_BYTES",
    "MAX_SCENARIO_BYTES",
    "check_out_name",
    "output_path",
    "read_bytes",
    "read_text",
]

#: Largest scenario (or crane, or sweep) TOML file, bytes: 4 MiB (the examples are 1-3 kB).
MAX_SCENARIO_BYTES = 4 << 20
#: Largest RAO table CSV, bytes: 4 MiB (the built-in table is 40 kB).
MAX_RAO_BYTES = 4 << 20
#: Largest motion log CSV, bytes: 128 MiB (1 million rows of up to about 130 characters).
MAX_MOTION_BYTES = 128 << 20
#: Most data rows of a motion log: 1 million (2.8 h at 100 Hz).
MAX_MOTION_ROWS = 1_000_000
#: Largest results.csv a sweep resumes from, bytes: 2 GiB (a sweep's million cases at most, of
#: up to about 2 kB a row).
MAX_RESULTS_BYTES = 2 << 30
#: Largest sweep.json a sweep resumes from, bytes: 64 MiB (its spec names every varied value).
MAX_SWEEP_META_BYTES = 64 << 20

_CHUNK = 1 << 20


def _mib(n: int) -> str:
    return f"{n / (1 << 20):g} MiB"


def read_bytes(path: str | Path, what: str, limit: int) -> bytes:
    """The contents of a regular file of at most ``limit`` bytes.

    Parameters
    ----------
    path : str or Path
    what : str
        What the file is, for the message (``"motion file"``).
    limit : int
        Largest size accepted, bytes.

    Returns
    -------
    bytes

    Raises
    ------
    ScenarioError
        The file is not a regular file (a FIFO, a device, a socket) or is larger than ``limit``.
    OSError
        As :func:`open` (``FileNotFoundError``, ``IsADirectoryError``, ``PermissionError``),
        for the caller's own message.
    """
    p = str(path)
    st = os.stat(p)  # follows a symlink; does not open (a FIFO would block in open)
    if stat.S_ISDIR(st.st_mode):
        raise IsADirectoryError(errno.EISDIR, os.strerror(errno.EISDIR), p)
    if not stat.S_ISREG(st.st_mode):
        raise ScenarioError(f"{what} {p!r} is not a regular file (a pipe, device or socket)")
    too_big = ScenarioError(f"{what} {p!r} is larger than {_mib(limit)}, the limit")
    if st.st_size > limit:
        raise too_big
    fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))  # replaced since the stat:
    with os.fdopen(fd, "rb") as f:
        if not stat.S_ISREG(os.fstat(fd).st_mode):  # checked again on what was opened
            raise ScenarioError(f"{what} {p!r} is not a regular file (a pipe, device or socket)")
        parts: list[bytes] = []
        n = 0
        while n <= limit:
            block = f.read(min(_CHUNK, limit + 1 - n))
            if not block:
                break
            parts.append(block)
            n += len(block)
    if n > limit:  # it grew while being read
        raise too_big
    return b"".join(parts)


def read_text(path: str | Path, what: str, limit: int) -> str:
    """:func:`read_bytes` decoded as UTF-8, with every error as one :class:`ScenarioError` line.

    Raises
    ------
    ScenarioError
        A missing, unreadable, non-regular, too large or non-UTF-8 file.
    """
    try:
        return read_bytes(path, what, limit).decode("utf-8")
    except FileNotFoundError:
        raise ScenarioError(f"{what} {str(path)!r} does not exist") from None
    except (OSError, UnicodeDecodeError) as e:
        raise ScenarioError(f"cannot read {what} {str(path)!r}: {e}") from None


def check_out_name(out: str | None) -> None:
    """Refuse an ``--out`` that is empty or holds a control character (a newline would split
    the final "wrote" line); ``None`` (not given) passes.

    Raises
    ------
    AntiswingError
    """
    if out is None:
        return
    if not out.strip():
        raise AntiswingError("--out must name a folder or file, got an empty name")
    if any(ord(c) < 32 or ord(c) == 127 for c in out):
        raise AntiswingError(f"--out must not hold a newline or control character, got {out!r}")


def output_path(out: Path) -> Path:
    """The output folder ``out``; a symlink to a folder is that folder.

    Raises
    ------
    AntiswingError
        The folder it would be made in exists but cannot be written to (named, not the
        temporary made beside it).
    """
    if out.is_symlink() and out.is_dir():
        out = out.resolve()
    parent = Path(os.path.abspath(out)).parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if parent.is_dir() and not os.access(parent, os.W_OK | os.X_OK):
        raise AntiswingError(f"cannot write the output {str(out)!r}: {str(parent)!r} is read-only")
    return out
