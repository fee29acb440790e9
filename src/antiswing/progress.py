"""Long commands: a progress bar on a terminal, and Ctrl-C (SIGINT), SIGTERM and SIGHUP handled
at safe points.

A Ctrl-C that lands inside compiled code (numba, MuJoCo) can surface as a ``SystemError``
rather than a ``KeyboardInterrupt``. So while :func:`deferred_interrupts` is active (the CLI
wraps every command in it) the first SIGINT, SIGTERM or SIGHUP only sets a flag, and
:func:`check_interrupt` raises :class:`Interrupted` (a ``KeyboardInterrupt``) at the next safe
point: each progress update and each file about to be written. A second signal interrupts at
once. :func:`signals_blocked` holds all three back around a step that must not be cut in two
(moving a result directory into place).
"""

from __future__ import annotations

import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType, TracebackType
from typing import Any, TextIO

__all__ = [
    "HANDLED_SIGNALS",
    "Interrupted",
    "Progress",
    "check_interrupt",
    "deferred_interrupts",
    "signals_blocked",
]

#: The signals that stop a command cleanly: Ctrl-C, ``kill`` and a closed terminal.
HANDLED_SIGNALS: tuple[signal.Signals, ...] = tuple(
    getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name)
)

_INTERRUPTED = threading.Event()
_RECEIVED: list[int] = []  # the signal of the pending interrupt


class Interrupted(KeyboardInterrupt):
    """A ``KeyboardInterrupt`` that says which signal caused it.

    Attributes
    ----------
    signum : int
        ``signal.SIGINT``, ``SIGTERM`` or ``SIGHUP``.
    """

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)


def check_interrupt() -> None:
    """Raise :class:`Interrupted` if a signal arrived under :func:`deferred_interrupts`."""
    if _INTERRUPTED.is_set():
        raise Interrupted(_RECEIVED[0] if _RECEIVED else signal.SIGINT)


def _in_main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


@contextmanager
def _handlers(handler: Any) -> Iterator[None]:
    old = {s: signal.signal(s, handler) for s in HANDLED_SIGNALS}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


@contextmanager
def deferred_interrupts() -> Iterator[None]:
    """Defer SIGINT, SIGTERM and SIGHUP to the next :func:`check_interrupt` (main thread only;
    elsewhere a no-op)."""
    if not _in_main_thread():
        yield
        return

    def handler(signum: int, frame: FrameType | None) -> None:
        if _INTERRUPTED.is_set():
            raise Interrupted(signum)
        _RECEIVED[:] = [signum]
        _INTERRUPTED.set()

    _INTERRUPTED.clear()
    _RECEIVED.clear()
    try:
        with _handlers(handler):
            yield
            check_interrupt()
    finally:
        _INTERRUPTED.clear()
        _RECEIVED.clear()


@contextmanager
def signals_blocked() -> Iterator[None]:
    """Hold SIGINT, SIGTERM and SIGHUP back (``pthread_sigmask``) until the block ends; a signal
    that arrives meanwhile is delivered then. Main thread on POSIX only; elsewhere a no-op."""
    if not _in_main_thread() or not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, HANDLED_SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


class Progress:
    """Context manager around tqdm that draws only when ``stream`` is a terminal.

    Parameters
    ----------
    label : str
    enabled : bool
        False (``--quiet``) never draws.
    stream : file, optional
        Default ``sys.stderr``; drawn only if it and stdout are terminals.
    """

    def __init__(self, label: str, *, enabled: bool = True, stream: TextIO | None = None) -> None:
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled and self.stream.isatty() and sys.stdout.isatty()
        self.label = label
        self._bar: Any = None

    def __enter__(self) -> Progress:
        if self.enabled:
            from tqdm import tqdm

            self._bar = tqdm(desc=self.label, file=self.stream, leave=False)
        return self

    def update(self, done: int, total: int, note: str = "") -> None:
        """Report ``done`` of ``total`` steps, with an optional ``note`` after the bar (a safe
        point for Ctrl-C)."""
        check_interrupt()
        if self._bar is not None:
            self._bar.total = total
            self._bar.n = done
            if note:
                self._bar.set_postfix_str(note, refresh=False)
            self._bar.refresh()

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if self._bar is not None:
            self._bar.close()
