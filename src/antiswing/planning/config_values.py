"""Readers of a scenario's values: numbers, vectors and TOML trees, with one-line errors.

Shared by the scenario (:mod:`antiswing.planning.scenario`) and its crane tables
(:mod:`antiswing.planning.crane_config`): each reader names the key at fault, what it must be
and what it got (shortened by :func:`show`), as a :class:`antiswing.errors.ScenarioError`.
"""

from __future__ import annotations

import copy
import datetime
import difflib
import math
import reprlib
import sys
import threading
import tomllib
from collections.abc import Hashable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from antiswing.errors import ScenarioError
from antiswing.inputs import MAX_SCENARIO_BYTES, read_bytes

__all__ = [
    "MAX_NESTING",
    "MAX_SEED",
    "MAX_SHOWN",
    "MAX_VECTOR_ENTRY",
    "Memo",
    "array_key",
    "check_nesting",
    "copy_tree",
    "frozen_key",
    "need_number",
    "number",
    "read_toml",
    "show",
    "toml_text",
    "too_many_digits",
    "unknown_key",
    "vector",
]

FloatArray = NDArray[np.float64]

#: Deepest nesting of tables and arrays a scenario may have (the deepest legal key is 3 levels,
#: a crane's axis list 3).
MAX_NESTING = 8
#: Longest rendering of a bad value in an error message, characters.
MAX_SHOWN = 200
#: Largest magnitude of an entry of a vector key (directions, angles, crane geometry).
MAX_VECTOR_ENTRY = 1e6
#: Largest seed of a random draw (63 bits: numpy's generators take any, the CSV an int64).
MAX_SEED = 2**63 - 1

_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxlist, _REPR.maxdict, _REPR.maxstring, _REPR.maxother = 3, 8, 8, 60, 60


def show(v: Any) -> str:
    """``repr(v)`` shortened to at most :data:`MAX_SHOWN` characters (an ellipsis marks a cut)."""
    text = _REPR.repr(v)
    return text if len(text) <= MAX_SHOWN else text[: MAX_SHOWN - 3] + "..."


class Memo:
    """A small cache of pure functions' results, the oldest entry dropped first when full
    (thread-safe). The scenario's expensive parts that do not change between the cases of a
    sweep (the crane, the workspace check) are kept here."""

    def __init__(self, size: int) -> None:
        self._size = size
        self._data: dict[Hashable, Any] = {}
        self._lock = threading.Lock()

    def get(self, key: Hashable) -> Any:
        with self._lock:
            return self._data.get(key)

    def put(self, key: Hashable, value: Any) -> None:
        with self._lock:
            if key not in self._data and len(self._data) >= self._size:
                del self._data[next(iter(self._data))]
            self._data[key] = value


def frozen_key(v: Any) -> Hashable | None:
    """A hashable key that tells TOML values apart (type and exact value), or None for a value
    of another kind (then nothing is cached)."""
    if isinstance(v, dict):
        items = tuple((k, frozen_key(x)) for k, x in v.items())
        return None if any(x is None for _, x in items) else ("table", items)
    if isinstance(v, list):
        xs = tuple(frozen_key(x) for x in v)
        return None if any(x is None for x in xs) else ("array", xs)
    if isinstance(v, bool | int | float | str):
        return (type(v).__name__, repr(v))
    return None


def array_key(a: FloatArray) -> Hashable:
    """A hashable key of an array's exact contents (dtype, shape and bytes)."""
    return (a.dtype.str, a.shape, a.tobytes())


def unknown_key(key: str, known: list[str]) -> ScenarioError:
    """An unknown-key error with a "did you mean" suggestion (difflib) or the known keys."""
    close = difflib.get_close_matches(key, known, n=3, cutoff=0.8)
    close = close or difflib.get_close_matches(key, known, n=1, cutoff=0.6)
    if not close:  # a misspelt last part: compare it with the last parts of the known keys
        tail = key.rsplit(".", 1)[-1]
        close = [k for k in known if difflib.get_close_matches(tail, [k.rsplit(".", 1)[-1]])]
    if close:
        return ScenarioError(
            f"unknown key {show(key)}; did you mean {' or '.join(map(repr, close[:3]))}?"
        )
    return ScenarioError(f"unknown key {show(key)}; known keys: {', '.join(known)}")


def check_nesting(data: Any, what: str) -> None:
    """Refuse tables or arrays nested deeper than :data:`MAX_NESTING` (iteratively: no
    recursion limit to hit)."""
    stack: list[tuple[Any, int]] = [(data, 0)] if isinstance(data, dict | list) else []
    while stack:  # tables and arrays only (the leaves need no visit)
        v, depth = stack.pop()
        if depth >= MAX_NESTING:
            raise ScenarioError(
                f"{what} nests tables or arrays more than {MAX_NESTING} levels deep; "
                "a scenario needs at most 3"
            )
        for c in v.values() if isinstance(v, dict) else v:
            if isinstance(c, dict | list):
                stack.append((c, depth + 1))


#: Leaves of a TOML tree that need no copy (immutable).
_IMMUTABLE = (str, int, float, type(None), datetime.date, datetime.time)


def copy_tree(v: Any) -> Any:
    """A copy of a TOML-like tree: new tables and arrays, the same immutable leaves (anything
    else deep-copied). What ``copy.deepcopy`` gives for TOML values, at a tenth of its cost."""
    if isinstance(v, dict):
        return {k: copy_tree(x) for k, x in v.items()}
    if isinstance(v, list):
        return [copy_tree(x) for x in v]
    if isinstance(v, _IMMUTABLE):
        return v
    return copy.deepcopy(v)


def number(
    d: dict[str, Any],
    key: str,
    *,
    lo: float | None = None,
    lo_open: bool = True,
    hi: float | None = None,
    unit: str = "",
    allow_none: bool = False,
) -> float | None:
    """The number at the dotted ``key`` of the resolved tree ``d``, checked.

    Parameters
    ----------
    d : dict
        The scenario's tree (defaults filled in).
    key : str
        Dotted key, e.g. ``"payload.cable_length"``.
    lo, hi : float, optional
        Bounds: ``x > lo`` (``x >= lo`` without ``lo_open``) and ``x <= hi``.
    unit : str
        The unit the message names.
    allow_none : bool
        Whether the value may be None (unset); it is then returned.

    Raises
    ------
    ScenarioError
        If the value is not a finite number within the bounds (one line naming the key).
    """
    parts = key.split(".")
    v: Any = d
    for p in parts:
        v = v[p]
    if v is None and allow_none:
        return None
    rng = ""
    if lo is not None:
        rng = f" {'>' if lo_open else '>='} {lo:g}"
    if hi is not None:
        rng += f"{' and' if rng else ''} <= {hi:g}"
    want = f"a finite number{rng}{' ' + unit if unit else ''}"
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise ScenarioError(f"{key} must be {want}, got {show(v)}")
    x = float(v)
    if (
        not math.isfinite(x)
        or (lo is not None and (x <= lo if lo_open else x < lo))
        or (hi is not None and x > hi)
    ):
        raise ScenarioError(f"{key} must be {want}, got {show(v)}")
    return x


def need_number(d: dict[str, Any], key: str, **kw: Any) -> float:
    """:func:`number` of a key that must be set (ScenarioError if it is None)."""
    x = number(d, key, **kw)
    if x is None:  # only with allow_none
        raise ScenarioError(f"{key} must be set")
    return x


def vector(v: Any, key: str, n: int) -> FloatArray:
    """The value ``v`` of ``key`` as ``n`` finite floats of magnitude at most
    :data:`MAX_VECTOR_ENTRY`, shape (n,) (ScenarioError naming ``key`` otherwise)."""
    if not isinstance(v, list) or len(v) != n:
        raise ScenarioError(f"{key} must be a list of {n} numbers, got {show(v)}")
    for x in v:
        if (
            isinstance(x, bool)
            or not isinstance(x, int | float)
            or not math.isfinite(x)
            or abs(x) > MAX_VECTOR_ENTRY
        ):
            raise ScenarioError(
                f"{key} must be a list of {n} finite numbers of magnitude at most "
                f"{MAX_VECTOR_ENTRY:g}, got {show(v)}"
            )
    return np.array(v, dtype=float)


def too_many_digits(what: str) -> ScenarioError:
    """The error of a TOML number longer than Python converts (``sys.get_int_max_str_digits``;
    tomllib raises Python's own text for it), ``what`` naming where it was."""
    return ScenarioError(
        f"{what} holds a number of more than {sys.get_int_max_str_digits()} digits"
    )


def toml_text(p: Path, what: str = "scenario") -> str:
    """The text of the TOML file ``p``: a regular file of at most
    :data:`~antiswing.inputs.MAX_SCENARIO_BYTES`, UTF-8, a byte-order mark (as some editors
    write) dropped.

    Raises
    ------
    ScenarioError, OSError, UnicodeDecodeError
        As :func:`antiswing.inputs.read_bytes` and the decoding.
    """
    return read_bytes(p, f"{what} file", MAX_SCENARIO_BYTES).decode("utf-8-sig")


def read_toml(p: Path, what: str) -> dict[str, Any]:
    """The TOML file ``p`` (UTF-8, a byte-order mark allowed) read as a tree; every failure
    (missing, not UTF-8, not TOML, a number of too many digits, too deep, unreadable) as one
    ScenarioError naming ``what`` (``"scenario"``, ``"crane"``)."""
    try:
        return tomllib.loads(toml_text(p, what))
    except ScenarioError:  # not a regular file, or too large (antiswing.inputs)
        raise
    except FileNotFoundError:
        raise ScenarioError(f"{what} file {str(p)!r} does not exist") from None
    except IsADirectoryError:
        raise ScenarioError(f"{what} {str(p)!r} is a directory, not a TOML file") from None
    except UnicodeDecodeError as e:
        raise ScenarioError(f"{what} file {str(p)!r} is not UTF-8 text ({e.reason})") from None
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"{what} file {str(p)!r} is not valid TOML: {e}") from None
    except ValueError:  # tomllib's int() of more digits than Python converts
        raise too_many_digits(f"{what} file {str(p)!r}") from None
    except RecursionError:
        raise ScenarioError(
            f"{what} file {str(p)!r} nests tables or arrays too deeply (at most {MAX_NESTING})"
        ) from None
    except OSError as e:
        raise ScenarioError(f"cannot read {what} file {str(p)!r}: {e.strerror}") from None
