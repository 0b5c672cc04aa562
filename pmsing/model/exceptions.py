"""Errors raised while loading a closed-chain robot or evaluating its model."""

from ..exceptions import PmsingError


class RobotModelError(PmsingError):
    """Base class of the robot-model errors."""


class RobotFileNotFoundError(RobotModelError):
    """The robot file does not exist or cannot be read."""


class RobotFileFormatError(RobotModelError):
    """The robot file is not well-formed, unsafe XML (DTD, entities), or misses a required declaration."""


class UnknownFrameError(RobotModelError):
    """A declaration names a link or frame that the URDF tree does not have."""


class UnknownJointError(RobotModelError):
    """A declaration names a joint that the URDF tree does not have, or one that cannot be actuated."""


class DegreeOfFreedomError(RobotModelError):
    """Tree degrees of freedom minus independent closure rows differ from the task dimension."""


class WorkspaceError(RobotModelError):
    """Kinematics failed: the pose is outside the workspace (no closed configuration, joint limits)."""


class TaskCoordinateError(RobotModelError):
    """Task coordinates or velocities given by the user are malformed (count, NaN, quaternion)."""
