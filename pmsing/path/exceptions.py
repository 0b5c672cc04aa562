"""Errors raised while building, reading or checking a path."""

from ..exceptions import PmsingError


class PathError(PmsingError):
    """Base class of the path errors."""


class PathSpecError(PathError):
    """A path specification is unknown, unreadable or malformed (names the place)."""


class PathExpressionError(PathSpecError):
    """An expression of s is outside pmsing's restricted grammar or cannot be evaluated."""


class PathContinuityError(PathError):
    """The path is not C¹ at a join, or r′(s) vanishes."""


class PathWorkspaceError(PathError):
    """The robot cannot reach the path at some s (inverse kinematics fails there)."""

    def __init__(self, message: str, s: float) -> None:
        super().__init__(message)
        self.s = s
