"""The benchmarks' clock: median wall-clock and CPU time of repeated calls.

Every ``bench_*.py`` times with :func:`median_time` (or :func:`median_ms`, its wall time in
ms; :func:`median_times` for works timed in turn), so that they all take their medians the same
way. Beside the wall time it takes the CPU
time, which on a machine shared with other work is the steadier of the two (waiting for a core
does not count): the thread's for work in this thread, the process's where the work spreads
over threads (a compiled loop releasing the GIL, a BLAS call).
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable, Sequence
from typing import Literal, NamedTuple

__all__ = ["Timing", "median_ms", "median_time", "median_times"]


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


def median_times(
    fns: Sequence[Callable[[], object]],
    repeats: int,
    *,
    warm_up: bool = False,
    cpu: Literal["thread", "process"] = "thread",
) -> list[Timing]:
    """Medians of each of ``fns`` over ``repeats`` rounds that call them in turn (so that a load
    drifting on a shared machine hits them all alike).

    Parameters
    ----------
    fns : sequence of callable
        The works, each called with no arguments.
    repeats : int
        Timed rounds, >= 1.
    warm_up : bool
        Call each once first, untimed (numba's kernels loaded, caches filled).
    cpu : {"thread", "process"}
        Whose CPU time: this thread's, or the whole process's.

    Returns
    -------
    list of Timing
        One per work, in order.
    """
    if repeats < 1:
        raise ValueError(f"repeats must be >= 1, got {repeats}")
    cpu_clock = time.thread_time if cpu == "thread" else time.process_time
    if warm_up:
        for fn in fns:
            fn()
    wall: list[list[float]] = [[] for _ in fns]
    used: list[list[float]] = [[] for _ in fns]
    for _ in range(repeats):
        for i, fn in enumerate(fns):
            c0 = cpu_clock()
            t0 = time.perf_counter()
            fn()
            wall[i].append(time.perf_counter() - t0)
            used[i].append(cpu_clock() - c0)
    return [
        Timing(statistics.median(w), statistics.median(u)) for w, u in zip(wall, used, strict=True)
    ]


def median_time(
    fn: Callable[[], object],
    repeats: int,
    *,
    warm_up: bool = False,
    cpu: Literal["thread", "process"] = "thread",
) -> Timing:
    """Medians over ``repeats`` calls of ``fn()`` (after one untimed call if ``warm_up``): one
    work of :func:`median_times`."""
    return median_times([fn], repeats, warm_up=warm_up, cpu=cpu)[0]


def median_ms(fn: Callable[[], object], repeats: int, *, warm_up: bool = False) -> float:
    """The wall-clock median of :func:`median_time`, ms."""
    return median_time(fn, repeats, warm_up=warm_up).wall_ms
