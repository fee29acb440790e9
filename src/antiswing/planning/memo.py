"""Searches done once inside a block: a sweep's batch shares its shortest-duration searches.

:func:`remembered` computes a value, or inside :func:`remembered_searches` returns the one
found before for an equal key (dataclasses compared field by field, arrays by their bytes).
Used by :mod:`antiswing.planning.planner` and :mod:`antiswing.planning.shortest`, below both.
"""

from __future__ import annotations

import contextlib
import contextvars
from collections.abc import Callable, Hashable, Iterator
from dataclasses import fields, is_dataclass
from typing import Any, TypeVar

import numpy as np

__all__ = ["remembered", "remembered_searches", "value_key"]

_T = TypeVar("_T")
_MEMO: contextvars.ContextVar[dict[Hashable, Any] | None] = contextvars.ContextVar(
    "antiswing_search_memo", default=None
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
        return (type(v), repr(v))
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
