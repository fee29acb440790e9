"""Long commands: a progress bar on a terminal, and Ctrl-C (SIGINT), SIGTERM and SIGHUP handled
at safe points.

A Ctrl-C that lands inside compiled code (numba, MuJoCo) can surface as a ``SystemError``
rather than a ``KeyboardInterrupt``. So while :func:`deferred_interrupts` is active (the CLI
wraps every command in it) the first SIGINT, SIGTERM or SIGHUP only sets a flag, and
:func:`check_interrupt` raises :class:`Interrupted` (a ``KeyboardInterrupt``) at the next safe
point: each progress update and each file about to be written. A second signal interrupts at
once; so does the first after :data:`GRACE_S` without a safe point, and after :data:`HARD_S`
the process ends wherever it is (one signal ends any command within 2 s).
:func:`signals_blocked` holds all three back around a step that must not be cut in two
(moving a result directory into place).
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from types import FrameType, TracebackType
from typing import Any, TextIO

__all__ = [
    "GRACE_S",
    "HANDLED_SIGNALS",
    "HARD_S",
    "Interrupted",
    "Progress",
    "check_interrupt",
    "deferred_interrupts",
    "quiet_stderr",
    "report",
    "signals_blocked",
]

#: The signals that stop a command cleanly: Ctrl-C, ``kill`` and a closed terminal.
HANDLED_SIGNALS: tuple[signal.Signals, ...] = tuple(
    getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name)
)

#: Seconds from the first signal until it is delivered again if no safe point took it.
GRACE_S = 0.5
#: Seconds from the first signal until the process ends wherever it is.
HARD_S = 1.5

_INTERRUPTED = threading.Event()
_RECEIVED: list[int] = []  # the signal of the pending interrupt
_BLOCKED: list[int] = []  # one entry per signals_blocked block in progress
_SAVED_STDERR: list[int] = []  # the real stderr's descriptor inside quiet_stderr blocks
_CURRENT: list[Progress] = []  # the open bars, innermost last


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
def deferred_interrupts(last_word: Callable[[int], int] | None = None) -> Iterator[None]:
    """Defer SIGINT, SIGTERM and SIGHUP to the next :func:`check_interrupt` (main thread only;
    elsewhere a no-op), for at most :data:`GRACE_S`.

    A command that reaches no safe point within :data:`GRACE_S` of the first signal (a read or
    a connect that blocks, a solver that takes long between iterations) gets the signal again,
    which interrupts it where it is (a blocked system call returns). One that is still running
    :data:`HARD_S` after the signal (inside compiled code that does not return) ends there:
    ``last_word(signum)`` prints its line and gives the exit code (default ``128 + signum``),
    then the process exits (``os._exit``), except inside :func:`signals_blocked`, which is
    finished first.
    """
    if not _in_main_thread():
        yield
        return
    done = threading.Event()
    lock = threading.Lock()
    main_id = threading.main_thread().ident

    def watchdog(signum: int) -> None:
        if done.wait(GRACE_S):
            return
        with lock:
            if done.is_set():
                return
            if main_id is not None:
                signal.pthread_kill(main_id, signum)  # the handler raises: a second signal
        if done.wait(HARD_S - GRACE_S):
            return
        while _BLOCKED and not done.wait(0.01):  # a rename into place is finished first
            pass
        with lock:
            if done.is_set():
                return
            if _SAVED_STDERR:  # inside quiet_stderr: the line goes to the real stderr
                os.dup2(_SAVED_STDERR[-1], 2)
            code = 128 + signum if last_word is None else last_word(signum)
            sys.stderr.flush()
            os._exit(code)

    def handler(signum: int, frame: FrameType | None) -> None:
        if _INTERRUPTED.is_set():
            raise Interrupted(signum)
        _RECEIVED[:] = [signum]
        _INTERRUPTED.set()
        threading.Thread(target=watchdog, args=(signum,), daemon=True).start()

    _INTERRUPTED.clear()
    _RECEIVED.clear()
    try:
        with _handlers(handler):
            try:
                yield
                check_interrupt()
            finally:
                with lock:
                    done.set()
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
    _BLOCKED.append(1)
    try:
        yield
    finally:
        _BLOCKED.pop()
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


@contextmanager
def quiet_stderr() -> Iterator[None]:
    """Send file descriptor 2 to ``os.devnull`` for the block: a compiled solver's own lines
    (CasADi's warning when a signal stops IPOPT) do not reach the user, whose one line about
    the interrupt still does (:func:`deferred_interrupts` restores the descriptor first)."""
    sys.stderr.flush()
    saved = os.dup(2)
    null = os.open(os.devnull, os.O_WRONLY)
    _SAVED_STDERR.append(saved)
    try:
        os.dup2(null, 2)
        yield
    finally:
        os.dup2(saved, 2)
        _SAVED_STDERR.remove(saved)
        os.close(null)
        os.close(saved)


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

    def __init__(
        self, label: str, *, enabled: bool = True, stream: TextIO | None = None, lazy: bool = False
    ) -> None:
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled and self.stream.isatty() and sys.stdout.isatty()
        self.label = label
        self.lazy = lazy
        self._bar: Any = None

    def _draw(self) -> None:
        from tqdm import tqdm

        self._bar = tqdm(desc=self.label, file=self.stream, leave=False)

    def __enter__(self) -> Progress:
        if self.enabled and not self.lazy:
            self._draw()
        _CURRENT.append(self)
        return self

    def update(self, done: int, total: int, note: str = "") -> None:
        """Report ``done`` of ``total`` steps, with an optional ``note`` after the bar (a safe
        point for Ctrl-C)."""
        check_interrupt()
        if self._bar is None and self.enabled and self.lazy:
            self._draw()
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
        if self in _CURRENT:
            _CURRENT.remove(self)
        if self._bar is not None:
            self._bar.close()


def report(done: int, total: int, note: str = "") -> None:
    """Report ``done`` of ``total`` steps of a long step deep inside a command to the innermost
    open :class:`Progress` (none: nothing drawn), and a safe point for a signal.

    The command line opens a ``lazy`` bar around every command, drawn on a terminal only once
    something reports (the sea's motion at a million times, the closed loop). Only in the main
    thread; elsewhere a no-op."""
    if _CURRENT and _in_main_thread():  # a worker thread neither draws nor is interrupted
        _CURRENT[-1].update(done, total, note)
    elif _in_main_thread():
        check_interrupt()
