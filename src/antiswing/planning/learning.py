"""The paper's iterative learning of the reference displacement, Eqs. (23)-(24), as written.

Iteration ``k`` runs the move with reference displacement ``p_r(k)`` and measures
``e(k) = p_d - s(k, T_f)`` (Eq. 23); the next displacement is ``p_r(k+1) = eta e(k) + p_r(k)``
(Eq. 24). The learning starts from ``p_r(1) = p_d``; ``e(k)`` is recorded before its update.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from antiswing.errors import LearningDivergedError

__all__ = ["LearningHistory", "LearningParams", "learn_displacement"]


@dataclass(frozen=True)
class LearningParams:
    """Parameters of Eqs. (23)-(24); defaults are the paper's.

    Parameters
    ----------
    eta : float
        Learning rate ``eta`` of Eq. (24), dimensionless. Default 3.5.
    iterations : int
        Number of iterations ``k = 1..K``. Default 11.
    """

    eta: float = 3.5
    iterations: int = 11

    def __post_init__(self) -> None:
        if not (isinstance(self.eta, int | float) and math.isfinite(self.eta)):
            raise ValueError(f"learning eta must be a finite number, got {self.eta!r}")
        if not (isinstance(self.iterations, int) and 1 <= self.iterations <= 10_000):
            raise ValueError(
                f"learning iterations must be an integer in 1..10000, got {self.iterations!r}"
            )


@dataclass(frozen=True, eq=False)
class LearningHistory:
    """What the learning did, one entry per iteration ``k = 1..K``.

    Attributes
    ----------
    errors_m : ndarray, shape (K,)
        ``e(k) = p_d - s(k, T_f)``, m.
    p_r_m : ndarray, shape (K,)
        The displacement ``p_r(k)`` used in iteration ``k``, m.
    """

    errors_m: NDArray[np.float64]
    p_r_m: NDArray[np.float64]


def learn_displacement(
    final_position: Callable[[float], float],
    p_d: float,
    params: LearningParams,
) -> LearningHistory:
    """Run Eqs. (23)-(24).

    Parameters
    ----------
    final_position : callable
        ``p_r -> s(T_f)`` (m -> m): one simulated iteration.
    p_d : float
        Desired displacement, m.
    params : LearningParams

    Returns
    -------
    LearningHistory

    Raises
    ------
    LearningDivergedError
        If an error becomes non-finite or exceeds ``1000 max(|p_d|, 1 m)``.
    """
    errors, prs = [], []
    p_r = float(p_d)
    bound = 1000.0 * max(abs(p_d), 1.0)
    for k in range(1, params.iterations + 1):
        e = float(p_d) - final_position(p_r)
        errors.append(e)
        prs.append(p_r)
        if not math.isfinite(e) or abs(e) > bound:
            raise LearningDivergedError(
                f"the learning of Eqs. (23)-(24) diverged at iteration {k}: e = {e:.3g} m "
                f"with eta = {params.eta}; a smaller eta converges"
            )
        p_r = params.eta * e + p_r
    return LearningHistory(errors_m=np.array(errors), p_r_m=np.array(prs))
