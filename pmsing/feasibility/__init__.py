"""Feasible path accelerations: the thesis's Algorithms I and II and pmsing's exact canonical form."""

from .canonical import Rows, rows_at, sddot_interval, w_interval, w_interval_at_u
from .exceptions import FeasibilityError
from .extremal_accelerations import (
    ExtremalAccelerations,
    algorithm_one,
    algorithm_two,
    inverse_dynamics,
    joint_bounds,
    pseudo_inverse,
)

__all__ = [
    "ExtremalAccelerations", "FeasibilityError", "Rows", "algorithm_one", "algorithm_two",
    "inverse_dynamics", "joint_bounds", "pseudo_inverse", "rows_at", "sddot_interval", "w_interval", "w_interval_at_u",
]
