"""Long commands: a progress bar on a terminal, and Ctrl-C handled at safe points.

A Ctrl-C that lands inside compiled code (numba, MuJoCo) can surface as a ``SystemError``
rather than a ``KeyboardInterrupt``. So while :func:`deferred_interrupts` is active (the CLI
wraps every command in it) the first Ctrl-C only sets a flag, and :func:`check_interrupt` raises
``KeyboardInterrupt`` at the next safe point: each progress update and each file about to be
written. A second Ctrl-C interrupts at once.
"""

from __future__ import annotations

import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType, TracebackType
from typing import Any, TextIO

__all__ = ["Progress", "check_interrupt", "deferred_interrupts"]

_INTERRUPTED = threading.Event()


def check_interrupt() -> None:
    """Raise ``KeyboardInterrupt`` if a Ctrl-C arrived under :func:`deferred_interrupts`."""
    if _INTERRUPTED.is_set():
        raise KeyboardInterrupt


@contextmanager
def deferred_interrupts() -> Iterator[None]:
    """Defer SIGINT to the next :func:`check_interrupt` (main thread only; else a no-op)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, frame: FrameType | None) -> None:
        if _INTERRUPTED.is_set():
            raise KeyboardInterrupt
        _INTERRUPTED.set()

    _INTERRUPTED.clear()
    old = signal.signal(signal.SIGINT, handler)
    try:
        yield
        check_interrupt()
    finally:
        signal.signal(signal.SIGINT, old)
        _INTERRUPTED.clear()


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
