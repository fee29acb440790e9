"""antiswing: swing-free trajectory planning for offshore knuckle-boom cranes.

The public API is small: crane kinematics (:mod:`antiswing.models.kinematics`), crane presets
(:mod:`antiswing.models.cranes`) and the named errors (:mod:`antiswing.errors`).
"""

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
from antiswing.models.kinematics import (
    Crane,
    JointTrajectory,
    fk,
    ik,
    ik_all,
    jacobian,
    jdot_qdot,
    joint_trajectory,
    tcp_position,
)

__version__ = "0.1.0"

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
    "get_crane",
    "ik",
    "ik_all",
    "jacobian",
    "jdot_qdot",
    "joint_trajectory",
    "offshore_crane",
    "paper_crane",
    "tcp_position",
]
