"""Named errors of antiswing.

Every error that bad input can cause derives from :class:`AntiswingError`, itself a
:class:`ValueError`, so a caller can catch one type. The command-line interface turns each
into a one-line message and exit code 2.
"""

from __future__ import annotations

import time

#: ``time.perf_counter()`` when the package began to import (``antiswing/__init__`` imports this
#: module first); the start of the planner's ``startup_s``.
IMPORT_STARTED = time.perf_counter()

__all__ = [
    "AntiswingError",
    "InfeasibleDurationError",
    "LearningDivergedError",
    "LimitViolationError",
    "ScenarioError",
    "SimulationDivergedError",
    "SingularPoseError",
    "UnreachableError",
    "apart",
    "fixed_apart",
]


def _apart(values: tuple[float, ...], kind: str, start: int) -> list[str]:
    """``values`` in format ``kind`` (``"g"`` or ``"f"``) with ``start`` digits or as many
    more as tell apart the values that differ and show every nonzero value as nonzero."""
    distinct = len(set(values))
    for n in range(start, 18):
        out = [format(v, f".{n}{kind}") for v in values]
        shows_zero = any(v != 0 and float(o) == 0 for v, o in zip(values, out, strict=True))
        if len(set(out)) == distinct and not shows_zero:
            return out
    return [repr(v) for v in values]


def apart(*values: float, digits: int = 4) -> list[str]:
    """``values`` printed with ``digits`` significant digits, or with as many more as make the
    values that differ print differently (a value just past its limit is not printed as the
    limit: ``-180.004`` against ``-180``, not ``-180.00`` against ``-180.00``)."""
    return _apart(values, "g", digits)


def fixed_apart(*values: float, decimals: int = 2) -> list[str]:
    """``values`` printed with ``decimals`` decimals, or with as many more as tell apart the
    values that differ and show every nonzero value as nonzero (a limit of 0.001 is not
    printed as 0.00, a value just past its limit not as the limit).

    Examples
    --------
    >>> fixed_apart(12.37, 12.0)
    ['12.37', '12.00']
    >>> fixed_apart(12.0004, 12.0)
    ['12.0004', '12.0000']
    """
    return _apart(values, "f", decimals)


class AntiswingError(ValueError):
    """Base class of every input or planning error raised by antiswing."""


class UnreachableError(AntiswingError):
    """A TCP target lies outside the crane's workspace.

    Attributes
    ----------
    distance_outside : float
        How far the target lies outside the reachable workspace, in metres.
    """

    def __init__(self, message: str, distance_outside: float) -> None:
        super().__init__(message)
        self.distance_outside = float(distance_outside)


class SingularPoseError(AntiswingError):
    """A pose (or a pose on a path) is at or near a kinematic singularity."""


class LimitViolationError(AntiswingError):
    """A planned motion breaks a joint or Cartesian limit of the crane or the scenario."""


class InfeasibleDurationError(LimitViolationError):
    """The requested move duration is shorter than the limits allow (a limit violation).

    Attributes
    ----------
    shortest_feasible_s : float
        The shortest duration, in seconds, for which the move meets every limit.
    """

    def __init__(self, message: str, shortest_feasible_s: float) -> None:
        super().__init__(message)
        self.shortest_feasible_s = float(shortest_feasible_s)


class LearningDivergedError(AntiswingError):
    """The iterative learning of Eqs. (23)-(24) diverged or produced a non-finite state."""


class ScenarioError(AntiswingError):
    """A scenario file or an override is malformed: unknown key, wrong type or bad value."""


class SimulationDivergedError(AntiswingError):
    """A simulation (pendulum or multibody) produced a non-finite or exploding state."""
