"""pmsing: path tracking of parallel manipulators through force (Type II) singularities.

The top-level names are loaded on first use (PEP 562), so ``pmsing --help`` and ``import pmsing`` do not
pay for Pinocchio and numpy until a robot is loaded.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

__version__ = "0.3.0.dev7"

__all__ = ["ClosedChainRobot", "PmsingError", "TaskDynamics", "__version__", "load_robot"]

_LAZY = {"ClosedChainRobot": ".model", "TaskDynamics": ".model", "load_robot": ".model", "PmsingError": ".exceptions"}

if TYPE_CHECKING:  # pragma: no cover - for type checkers and IDEs
    from .exceptions import PmsingError
    from .model import ClosedChainRobot, TaskDynamics, load_robot


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name], __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'pmsing' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
