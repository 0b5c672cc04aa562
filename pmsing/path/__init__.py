"""Geometric paths r(s) with exact derivatives: thesis paths, expression files, splines, SE(3)."""

from .base import Path
from .exceptions import PathContinuityError, PathError, PathExpressionError, PathSpecError, PathWorkspaceError
from .expression_path import PiecewiseExpressionPath
from .path_file import load_path, load_path_file, path_from_document
from .spline_path import SE3SplinePath, SplinePath
from .thesis import thesis_path

__all__ = [
    "Path", "PathContinuityError", "PathError", "PathExpressionError", "PathSpecError", "PathWorkspaceError",
    "PiecewiseExpressionPath", "SE3SplinePath", "SplinePath", "load_path", "load_path_file",
    "path_from_document", "thesis_path",
]
