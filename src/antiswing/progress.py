"""A progress bar for long commands: shown on a terminal, silent otherwise or with --quiet."""

from __future__ import annotations

import sys
from types import TracebackType
from typing import Any, TextIO

__all__ = ["Progress"]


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

    def update(self, done: int, total: int) -> None:
        """Report ``done`` of ``total`` steps."""
        if self._bar is not None:
            self._bar.total = total
            self._bar.n = done
            self._bar.refresh()

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if self._bar is not None:
            self._bar.close()
