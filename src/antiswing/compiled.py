"""Compiled kernels: numba, compiled on first use, or built ahead of time.

Every loop that must run at machine speed (the swing's RK4, the IK and joint rates along a line,
the swing designs) is a plain Python function decorated with :func:`kernel`. Importing a module
of kernels imports no numba: numba costs about 0.5 s to import and set up (it imports
``scipy.linalg`` on its first compilation), more than the rest of a command-line plan.

A kernel runs, at its first call, either

* the **ahead-of-time build** of it, if the kernel is marked ``aot=True`` and the extension
  module ``antiswing._aot`` (built by ``make`` with ``tools/build_kernels.py``, numba's
  ``numba.pycc``) was built from the very sources the package has now (the build records their
  SHA-256 in ``_aot.json``; a source changed since makes the package ignore the build); it loads
  in milliseconds and needs no numba; or
* numba's just-in-time compilation (``numba.njit(cache=True, ...)``), as if it had been
  decorated with ``numba.njit``: the first call in a process compiles it or loads it from
  numba's cache.

Both run the same source through the same compiler (LLVM, for this machine's CPU, with no
fast-math), and ``tests/test_compiled.py`` holds them equal to the bit on the kernels' inputs.
Kernels call each other as numba kernels do; inside compiled code a :class:`Kernel` stands for
its numba dispatcher. ``ANTISWING_JIT=1`` in the environment makes every kernel use numba.
"""

from __future__ import annotations

import hashlib
import importlib
import json
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar, overload

import numpy as np

__all__ = ["AOT_MODULE", "KERNEL_MODULES", "Kernel", "aot_status", "kernel", "source_digest"]

F = TypeVar("F", bound=Callable[..., Any])

#: The extension module of the ahead-of-time build (in this package's directory).
AOT_MODULE = "antiswing._aot"
#: Where the build records what it was built from.
AOT_RECORD = Path(__file__).with_name("_aot.json")
#: The modules that define kernels (their sources decide whether the build is current).
KERNEL_MODULES = (
    "antiswing.models.antiswing_law",
    "antiswing.models.payload",
    "antiswing.models.kinematics",
    "antiswing.models.spherical",
    "antiswing.planning.flatness",
    "antiswing.planning.minimax",
    "antiswing.simulation.closedloop",
)

#: Every kernel defined so far, by its export name (``module__function``).
_KERNELS: dict[str, Kernel] = {}


def source_digest() -> str:
    """SHA-256 (hex) of the sources of :data:`KERNEL_MODULES` and of this module, in order."""
    h = hashlib.sha256()
    root = Path(__file__).parent
    for name in (*KERNEL_MODULES, "antiswing.compiled"):
        path = root.joinpath(*name.split(".")[1:]).with_suffix(".py")
        h.update(name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()


_aot: Any = None
_aot_reason: str | None = None


def _load_aot() -> Any:
    """The extension module if it is there and current, else None (the reason is kept)."""
    global _aot, _aot_reason
    if _aot is not None or _aot_reason is not None:
        return _aot
    if os.environ.get("ANTISWING_JIT", "") not in ("", "0"):
        _aot_reason = "ANTISWING_JIT is set"
        return None
    try:
        record = json.loads(AOT_RECORD.read_text())
    except (OSError, ValueError):
        _aot_reason = "not built (make builds it: tools/build_kernels.py)"
        return None
    if record.get("sources") != source_digest():
        _aot_reason = "built from other sources than these (make rebuilds it)"
        return None
    try:
        _aot = importlib.import_module(AOT_MODULE)
    except ImportError as e:
        _aot_reason = f"cannot be imported ({e})"
        return None
    return _aot


def aot_status() -> tuple[bool, str]:
    """Whether the ahead-of-time build is in use, and why not if it is not.

    Returns
    -------
    used : bool
    reason : str
        ``"current"``, or why the kernels are compiled by numba instead.
    """
    mod = _load_aot()
    return (mod is not None, "current" if mod is not None else str(_aot_reason))


def _contiguous(x: Any) -> Any:
    """``x`` as the ahead-of-time build reads it: arrays C-contiguous float64 (the build takes
    only those; it would read another layout's memory as if it were one), tuples element-wise."""
    if isinstance(x, np.ndarray):
        if x.dtype != np.float64 or not x.flags.c_contiguous:
            return np.ascontiguousarray(x, dtype=np.float64)
        return x
    if isinstance(x, tuple):
        return tuple(_contiguous(y) for y in x)
    return x


class Kernel:
    """A compiled kernel: the ahead-of-time build of ``py_func`` or its numba dispatcher.

    Parameters
    ----------
    py_func : callable
        The kernel's Python source (numba's nopython subset).
    aot : bool
        Whether ``tools/build_kernels.py`` builds it ahead of time (kernels called from Python
        on the common paths; their arrays must be float64). Such a kernel must not write into
        its arguments (the call may pass contiguous copies).
    options : dict
        Options of ``numba.njit`` (``cache=True`` unless given).
    """

    def __init__(self, py_func: Callable[..., Any], aot: bool, options: dict[str, Any]) -> None:
        self.py_func = py_func
        self.aot = aot
        self.options = {"cache": True, **options}
        self.export_name = f"{py_func.__module__.rsplit('.', 1)[-1]}__{py_func.__name__}"
        self.__name__ = py_func.__name__
        self.__qualname__ = py_func.__qualname__
        self.__doc__ = py_func.__doc__
        self.__module__ = py_func.__module__
        self.__wrapped__ = py_func
        self._dispatcher: Any = None
        self._call: Callable[..., Any] | None = None
        _KERNELS[self.export_name] = self

    def dispatcher(self) -> Any:
        """The numba dispatcher of this kernel (numba imported and set up at the first)."""
        if self._dispatcher is None:
            _teach_numba()
            import numba

            self._dispatcher = numba.njit(**self.options)(self.py_func)
        return self._dispatcher

    def aot_function(self) -> Callable[..., Any] | None:
        """The ahead-of-time build of this kernel, or None where there is none to use."""
        mod = _load_aot() if self.aot else None
        return None if mod is None else getattr(mod, self.export_name, None)

    def _resolve(self) -> Callable[..., Any]:
        built = self.aot_function()
        if built is None:
            call: Callable[..., Any] = self.dispatcher()
        else:

            def call(*args: Any) -> Any:
                return built(*(_contiguous(a) for a in args))

        self._call = call
        return call

    def __call__(self, *args: Any) -> Any:
        call = self._call or self._resolve()
        return call(*args)

    def __repr__(self) -> str:
        return f"<kernel {self.__module__}.{self.__name__}>"


_taught = False


def _teach_numba() -> None:
    """Let numba compile calls to a :class:`Kernel` as calls to its dispatcher."""
    global _taught
    if _taught:
        return
    from numba.core import types
    from numba.core.typing.typeof import typeof_impl

    @typeof_impl.register(Kernel)
    def _typeof_kernel(val: Kernel, c: Any) -> Any:
        return types.Dispatcher(val.dispatcher())

    _taught = True


@overload
def kernel(fn: F) -> F: ...
@overload
def kernel(*, aot: bool = False, **options: Any) -> Callable[[F], F]: ...
def kernel(fn: Any = None, *, aot: bool = False, **options: Any) -> Any:
    """Decorate a compiled kernel (``@kernel``, ``@kernel(aot=True)``, ``@kernel(inline=...)``).

    Parameters
    ----------
    fn : callable
        The kernel's source.
    aot : bool
        Build it ahead of time (see :class:`Kernel`).
    **options
        Options of ``numba.njit``; ``cache=True`` unless given.

    Returns
    -------
    Kernel
        Typed as the function it decorates.
    """
    if fn is None:
        return lambda f: Kernel(f, aot, options)
    return Kernel(fn, aot, options)


def kernels() -> dict[str, Kernel]:
    """The kernels defined so far (their modules imported), by export name."""
    return dict(_KERNELS)
