"""Path-dynamics coefficients a(s), c(s), g(s), J(s) along a path (thesis 2.1.1)."""

from .coefficients import PathCoefficients, PathDynamics, node_grid

__all__ = ["PathCoefficients", "PathDynamics", "node_grid"]
