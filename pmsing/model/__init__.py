"""Robot models: closed-chain URDF files, kinematics and task-space dynamics."""

from .exceptions import (
    DegreeOfFreedomError,
    RobotFileFormatError,
    RobotFileNotFoundError,
    RobotModelError,
    TaskCoordinateError,
    UnknownFrameError,
    UnknownJointError,
    WorkspaceError,
)
from .robot import ClosedChainRobot, load_robot
from .task_dynamics import TaskDynamics
from .task_space import JointTask, SE3Task, TaskSpace, TranslationTask

__all__ = [
    "ClosedChainRobot",
    "DegreeOfFreedomError",
    "JointTask",
    "RobotFileFormatError",
    "RobotFileNotFoundError",
    "RobotModelError",
    "SE3Task",
    "TaskCoordinateError",
    "TaskDynamics",
    "TaskSpace",
    "TranslationTask",
    "UnknownFrameError",
    "UnknownJointError",
    "WorkspaceError",
    "load_robot",
]
