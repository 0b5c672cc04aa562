"""Timed trajectories: time-optimal, η-segments (Table 2.2), trapezoids; the dense force check."""

from .check import CheckReport, check_trajectory
from .exceptions import TrajectoryError, TrajectoryFileError
from .planner import plan
from .profile import PhaseTrajectory
from .segments import TABLE_2_2, Segment, parse_segments
from .time_optimal import plan_time_optimal
from .trapezoid import plan_trapezoid

__all__ = [
    "CheckReport", "PhaseTrajectory", "Segment", "TABLE_2_2", "TrajectoryError", "TrajectoryFileError", "check_trajectory",
    "parse_segments", "plan", "plan_time_optimal", "plan_trapezoid",
]
