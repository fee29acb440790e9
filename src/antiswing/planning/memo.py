"""Shortest-duration searches: the one search the line methods and ``payload`` share, the
bisection it ends with, the wording of a refused duration, and searches done once inside a block
(a sweep's batch shares its shortest-duration searches).

:func:`search_shortest` searches up from a lower bound for the first duration that meets every
limit (a :class:`Violation` list per try) and ends in :func:`bisect_shortest`, which bisects
between an infeasible and a feasible duration and checks its rounded result; :func:`refusal` words
a duration's broken limits, as too short where a longer one meets them. :func:`remembered`
computes a value, or inside :func:`remembered_searches` returns the one found before for an equal
key (dataclasses compared field by field, arrays by their bytes). Used by
:mod:`antiswing.planning.line_plan`, :mod:`antiswing.planning.shortest`,
:mod:`antiswing.planning.payload_path`, :mod:`antiswing.planning.payload_plan` and
:mod:`antiswing.planning.planner`, below them all.
"""

from __future__ import annotations

import contextlib
import contextvars
import math
from collections.abc import Callable, Hashable, Iterator
from dataclasses import fields, is_dataclass
from typing import Any, NamedTuple, TypeVar

import numpy as np

from antiswing.errors import InfeasibleDurationError, LimitViolationError
from antiswing.progress import check_interrupt

__all__ = [
    "MAX_EDGE_STEPS",
    "MAX_SEARCH_S",
    "Bisection",
    "Violation",
    "bisect_shortest",
    "refusal",
    "remembered",
    "remembered_searches",
    "search_shortest",
    "value_key",
]

_T = TypeVar("_T")
_MEMO: contextvars.ContextVar[dict[Hashable, Any] | None] = contextvars.ContextVar(
    "antiswing_search_memo", default=None
)


#: Longest duration a search tries, s.
MAX_SEARCH_S = 600.0
#: Shortest duration a search tries, s.
MIN_SEARCH_S = 0.05
#: Steps of ``resolution`` a search may take up from its bisection's result to one that holds.
MAX_EDGE_STEPS = 50


class Bisection(NamedTuple):
    """What :func:`bisect_shortest` found.

    Attributes
    ----------
    shortest : float
        The shortest feasible duration, a multiple of the resolution, s.
    infeasible : float
        The longest duration found infeasible below it, s (where its binding limit shows).
    """

    shortest: float
    infeasible: float


def bisect_shortest(
    feasible: Callable[[float], bool], lo: float, hi: float, resolution: float
) -> Bisection:
    """Shortest feasible duration (s) between an infeasible ``lo`` and a feasible ``hi``, by
    bisection to ``resolution``, rounded up to a multiple of it.

    Near its edge a design's feasibility need not be monotone in the duration (robust's minimax
    finds local optima), and the rounded result may lie just below ``hi``, so the rounded
    result is checked and stepped up by ``resolution`` (at most :data:`MAX_EDGE_STEPS` times)
    until it holds."""
    while hi - lo > resolution:
        mid = 0.5 * (lo + hi)
        if feasible(mid):
            hi = mid
        else:
            lo = mid
    k = math.ceil(hi / resolution)
    for _ in range(MAX_EDGE_STEPS):
        if feasible(k * resolution):
            break
        lo = k * resolution
        k += 1
    return Bisection(k * resolution, lo)


class Violation(NamedTuple):
    """One broken limit: its name (``binding_limit`` in metrics.json) and a sentence."""

    limit: str
    message: str


def search_shortest(
    violations: Callable[[float], list[Violation]],
    start: float,
    resolution: float,
    floor: float | None = None,
    *,
    max_s: float = MAX_SEARCH_S,
    min_s: float = MIN_SEARCH_S,
    binding: bool = True,
) -> tuple[float, str]:
    """The shortest duration (s) whose ``violations`` are none, and the limit that binds.

    The search goes up from ``start`` (doubling, up to ``max_s``) to the first duration that
    meets every limit: it never needs a longer try to hold (on a moving vessel a longer move
    meets more wave peaks, and 600 s may break a joint limit that 20 s meets). Where ``start``
    holds already, it goes down (halving, while above ``min_s``) from ``floor`` (a lower bound,
    not tried yet) or from ``start``, while that holds. Then it bisects (:func:`bisect_shortest`).
    Each duration is tried once; each try is a safe point
    (:func:`~antiswing.progress.check_interrupt`). The binding limit is the first one broken
    just below the result (``"none"`` if none is; ``""`` untried, without ``binding``).

    Parameters
    ----------
    violations : callable
        The limits a duration (s) breaks, empty where it meets every one.
    start : float
        The first duration tried, s (> 0).
    resolution : float
        The result is a multiple of this, s.
    floor : float, optional
        A lower bound of the result, s (``<= start``), tried where ``start`` holds.
    max_s, min_s : float
        The longest duration tried, and the one the search down stops at, s (defaults
        :data:`MAX_SEARCH_S`, :data:`MIN_SEARCH_S`).
    binding : bool
        Find the binding limit (one or two more tries).

    Raises
    ------
    InfeasibleDurationError
        No duration from ``start`` up to ``max_s`` meets the limits (the message names the
        longest try's).
    """
    seen: dict[float, list[Violation]] = {}

    def bad(T: float) -> list[Violation]:
        if T not in seen:
            check_interrupt()  # a safe point: each try can take long (robust: 0.05-0.5 s)
            seen[T] = violations(T)
        return seen[T]

    lo, hi = floor, start
    while slowest := bad(hi):
        if hi >= max_s:
            raise InfeasibleDurationError(
                f"no duration from {start:g} s up to {max_s:g} s meets the limits "
                f"(at {hi:g} s, {slowest[0].message})",
                math.inf,
            )
        lo, hi = hi, min(2.0 * hi, max_s)
    if lo is None or not bad(lo):  # the first try holds: down from the lower bound
        lo = 0.5 * (hi if lo is None else lo)
        while lo > min_s and not bad(lo):
            hi, lo = lo, 0.5 * lo
    shortest, infeasible = bisect_shortest(lambda T: not bad(T), lo, hi, resolution)
    if not binding:
        return shortest, ""
    below = bad(shortest - resolution) or bad(infeasible)
    return shortest, below[0].limit if below else "none"


def refusal(
    what: str,
    duration: float,
    broken: list[Violation],
    shortest: Callable[[], tuple[float, str]],
) -> LimitViolationError:
    """The error of a move refused at the ``duration`` (s) asked for, naming its numbers.

    ``broken`` are the limits it breaks there (not empty); ``shortest()`` the search for the
    shortest feasible duration and its binding limit. Where that is longer, the move is too
    short: ``duration {T} s is too short for {what} ({the first broken limit}); the shortest
    feasible duration is ... s, bound by ...`` (an :class:`InfeasibleDurationError`). Where it
    is not (time is not what it lacks) or no duration meets the limits, the broken limit alone,
    as the duration's own numbers say it (a :class:`LimitViolationError`)."""
    reason = broken[0].message + (f" (and {len(broken) - 1} more)" if len(broken) > 1 else "")
    try:
        best, why = shortest()
    except InfeasibleDurationError:  # no duration meets them: what this one breaks
        return LimitViolationError(reason)
    if best <= duration:  # not for lack of time
        return LimitViolationError(reason)
    return InfeasibleDurationError(
        f"duration {duration:g} s is too short for {what} ({reason}); the shortest feasible "
        f"duration is {best:.3f} s, bound by {why}",
        best,
    )


class _NoKey(Exception):
    """A value :func:`value_key` cannot tell apart from others by value."""


def value_key(v: Any, exclude: tuple[str, ...] = ()) -> Hashable:
    """A hashable key equal for equal values (dataclasses field by field but ``exclude``,
    arrays by dtype, shape and bytes, numbers by type and exact value)."""
    if is_dataclass(v) and not isinstance(v, type):
        return (
            type(v),
            tuple(
                (f.name, value_key(getattr(v, f.name))) for f in fields(v) if f.name not in exclude
            ),
        )
    if isinstance(v, np.ndarray):
        if v.dtype.hasobject:
            raise _NoKey
        return ("ndarray", v.dtype.str, v.shape, v.tobytes())
    if v is None or isinstance(v, bool | int | float | str | np.generic):
        kind: type = type(v)
        return (kind, repr(v))
    if isinstance(v, tuple | list):
        return (type(v), tuple(value_key(x) for x in v))
    if isinstance(v, dict):
        return (type(v), tuple((k, value_key(x)) for k, x in v.items()))
    raise _NoKey


@contextlib.contextmanager
def remembered_searches() -> Iterator[None]:
    """Within the block, :func:`remembered` computes each search once (this thread or task)."""
    token = _MEMO.set({})
    try:
        yield
    finally:
        _MEMO.reset(token)


def remembered(
    kind: str, of: Any, args: Hashable, compute: Callable[[], _T], exclude: tuple[str, ...]
) -> _T:
    """``compute()``, or inside :func:`remembered_searches` its result for an equal ``of`` (a
    dataclass compared field by field but ``exclude``) and ``args`` found before. Not
    remembered: errors, and values that cannot be compared by value."""
    memo = _MEMO.get()
    if memo is None:
        return compute()
    try:
        key = (kind, value_key(of, exclude), args)
    except _NoKey:
        return compute()
    if key not in memo:
        memo[key] = compute()
    return memo[key]  # type: ignore[no-any-return]
