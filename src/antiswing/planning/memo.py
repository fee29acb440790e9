"""Shortest-duration searches: the bisection every search ends with, and searches done once
inside a block (a sweep's batch shares its shortest-duration searches).

:func:`bisect_shortest` bisects between an infeasible and a feasible duration and checks its
rounded result. :func:`remembered` computes a value, or inside :func:`remembered_searches`
returns the one found before for an equal key (dataclasses compared field by field, arrays by
their bytes). Used by :mod:`antiswing.planning.planner`, :mod:`antiswing.planning.shortest` and
:mod:`antiswing.planning.payload_path`, below all three.
"""

from __future__ import annotations

import contextlib
import contextvars
import math
from collections.abc import Callable, Hashable, Iterator
from dataclasses import fields, is_dataclass
from typing import Any, NamedTuple, TypeVar

import numpy as np

__all__ = [
    "MAX_EDGE_STEPS",
    "Bisection",
    "bisect_shortest",
    "remembered",
    "remembered_searches",
    "value_key",
]

_T = TypeVar("_T")
_MEMO: contextvars.ContextVar[dict[Hashable, Any] | None] = contextvars.ContextVar(
    "antiswing_search_memo", default=None
)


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
