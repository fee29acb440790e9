"""The benchmarks' clock: median wall-clock and CPU time of repeated calls.

Every ``bench_*.py`` times with :func:`median_time` (or :func:`median_ms`, its wall time in
ms), so that they all take their medians the same way. Beside the wall time it takes the CPU
time, which on a machine shared with other work is the steadier of the two (waiting for a core
does not count): the thread's for work in this thread, the process's where the work spreads
over threads (a compiled loop releasing the GIL, a BLAS call).
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from typing import Literal, NamedTuple

__all__ = ["Timing", "median_ms", "median_time"]


class Timing(NamedTuple):
    """Medians of the wall-clock time and the CPU time of one call, s."""

    wall: float
    cpu: float

    @property
    def wall_ms(self) -> float:
        """The wall-clock median, ms."""
        return 1e3 * self.wall

    @property
    def cpu_ms(self) -> float:
        """The CPU-time median, ms."""
        return 1e3 * self.cpu


def median_time(
    fn: Callable[[], object],
    repeats: int,
    *,
    warm_up: bool = False,
    cpu: Literal["thread", "process"] = "thread",
) -> Timing:
    """Medians over ``repeats`` calls of ``fn()`` (after one untimed call if ``warm_up``).

    Parameters
    ----------
    fn : callable
        The work, called with no arguments.
    repeats : int
        Timed calls, >= 1.
    warm_up : bool
        Call ``fn`` once first, untimed (numba's kernels loaded, caches filled).
    cpu : {"thread", "process"}
        Whose CPU time: this thread's, or the whole process's.

    Returns
    -------
    Timing
    """
    if repeats < 1:
        raise ValueError(f"repeats must be >= 1, got {repeats}")
    cpu_clock = time.thread_time if cpu == "thread" else time.process_time
    if warm_up:
        fn()
    wall, used = [], []
    for _ in range(repeats):
        c0 = cpu_clock()
        t0 = time.perf_counter()
        fn()
        wall.append(time.perf_counter() - t0)
        used.append(cpu_clock() - c0)
    return Timing(statistics.median(wall), statistics.median(used))


def median_ms(fn: Callable[[], object], repeats: int, *, warm_up: bool = False) -> float:
    """The wall-clock median of :func:`median_time`, ms."""
    return median_time(fn, repeats, warm_up=warm_up).wall_ms
