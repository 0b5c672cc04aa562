"""pmsing: path tracking of parallel manipulators through force (Type II) singularities."""

from .exceptions import PmsingError
from .model import ClosedChainRobot, TaskDynamics, load_robot

__version__ = "0.2.0"

__all__ = ["ClosedChainRobot", "PmsingError", "TaskDynamics", "__version__", "load_robot"]
