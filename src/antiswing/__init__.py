"""antiswing: swing-free trajectory planning for offshore knuckle-boom cranes.

The public API: scenarios (:func:`load_scenario`, :func:`scenario_from_dict`), planning
(:func:`plan`), the MuJoCo check (:func:`validate`, of a line plan or a ``payload`` plan), crane
kinematics (:mod:`antiswing.models.kinematics`), crane presets (:mod:`antiswing.models.cranes`)
and the named errors (:mod:`antiswing.errors`). See ``docs/tutorial.md``.

As on the command line, ``fk`` gives the TCP position ``r`` (m, shape (3,) or (N, 3)), which
``ik`` takes back; ``fk_pose`` gives the tool frame's 4x4 pose (Eq. (3);
``antiswing.models.kinematics.fk`` inside the package).

Every name is imported on first use (a module ``__getattr__``), so ``import antiswing`` loads
neither numpy nor MuJoCo: ``validate`` imports MuJoCo only when called for, and the command line
starts fast and can be interrupted cleanly during start-up.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from antiswing.checks.validation import validate_plan as validate
    from antiswing.errors import (
        AntiswingError,
        InfeasibleDurationError,
        LearningDivergedError,
        LimitViolationError,
        ScenarioError,
        SimulationDivergedError,
        SingularPoseError,
        UnreachableError,
    )
    from antiswing.models.cranes import get_crane, offshore_crane, paper_crane
    from antiswing.models.inverse_kinematics import ik, ik_all
    from antiswing.models.joint_trajectory import JointTrajectory, joint_trajectory
    from antiswing.models.kinematics import Crane, jacobian, jdot_qdot, tcp_position
    from antiswing.models.kinematics import fk as fk_pose
    from antiswing.models.kinematics import tcp_position as fk
    from antiswing.planning.planner import plan
    from antiswing.planning.scenario import load_scenario, scenario_from_dict

__version__ = "0.1.0"

#: Public name -> the module that defines it.
_WHERE: dict[str, str] = {
    **dict.fromkeys(
        (
            "AntiswingError",
            "InfeasibleDurationError",
            "LearningDivergedError",
            "LimitViolationError",
            "ScenarioError",
            "SimulationDivergedError",
            "SingularPoseError",
            "UnreachableError",
        ),
        "antiswing.errors",
    ),
    **dict.fromkeys(("get_crane", "offshore_crane", "paper_crane"), "antiswing.models.cranes"),
    **dict.fromkeys(
        ("Crane", "jacobian", "jdot_qdot", "tcp_position"), "antiswing.models.kinematics"
    ),
    "fk": "antiswing.models.kinematics",
    "fk_pose": "antiswing.models.kinematics",
    **dict.fromkeys(("ik", "ik_all"), "antiswing.models.inverse_kinematics"),
    **dict.fromkeys(("JointTrajectory", "joint_trajectory"), "antiswing.models.joint_trajectory"),
    "load_scenario": "antiswing.planning.scenario",
    "scenario_from_dict": "antiswing.planning.scenario",
    "plan": "antiswing.planning.planner",
    "validate": "antiswing.checks.validation",
}
#: Public names bound to a differently named object of their module.
_RENAMED = {"fk": "tcp_position", "fk_pose": "fk", "validate": "validate_plan"}

__all__ = [
    "AntiswingError",
    "Crane",
    "InfeasibleDurationError",
    "JointTrajectory",
    "LearningDivergedError",
    "LimitViolationError",
    "ScenarioError",
    "SimulationDivergedError",
    "SingularPoseError",
    "UnreachableError",
    "__version__",
    "fk",
    "fk_pose",
    "get_crane",
    "ik",
    "ik_all",
    "jacobian",
    "jdot_qdot",
    "joint_trajectory",
    "load_scenario",
    "offshore_crane",
    "paper_crane",
    "plan",
    "scenario_from_dict",
    "tcp_position",
    "validate",
]


def __getattr__(name: str) -> Any:
    """Import a public name on first use (PEP 562)."""
    if name in _WHERE:
        value = getattr(importlib.import_module(_WHERE[name]), _RENAMED.get(name, name))
        globals()[name] = value
        return value
    raise AttributeError(f"module 'antiswing' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *_WHERE})
