"""Errors of trajectory planning, files and checks."""

from ..exceptions import PmsingError


class TrajectoryError(PmsingError):
    """A trajectory cannot be planned, or is inconsistent (names the place)."""


class TrajectoryFileError(TrajectoryError):
    """A trajectory file is missing, malformed, or does not belong to the path."""
