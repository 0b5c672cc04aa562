"""Errors of the feasibility computations."""

from ..exceptions import PmsingError


class FeasibilityError(PmsingError):
    """Inputs to a feasibility computation are inconsistent (shapes, limits, NaN)."""
