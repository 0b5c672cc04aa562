"""Results out: tables (CSV, Parquet) of runs, trajectories and phase-plane curves, and ROS 2
``trajectory_msgs/JointTrajectory`` documents a controller can run."""

from .exceptions import ExportError
from .tables import write_table

__all__ = ["ExportError", "write_table"]
