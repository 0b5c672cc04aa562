"""Locating robot files shipped by the example-robot-data package (data only, no Python loader)."""

from __future__ import annotations

import importlib.metadata
import pathlib
import sys

from .exceptions import RobotFileNotFoundError

_RELATIVE = pathlib.Path("share") / "example-robot-data" / "robots"

#: Short names for URDFs of example-robot-data.
EXAMPLE_ROBOTS = {"ur5": "ur_description/urdf/ur5_robot.urdf"}


def example_robot_data_dir() -> pathlib.Path:
    """The installed ``share/example-robot-data/robots`` directory."""
    candidates = []
    try:
        dist = importlib.metadata.distribution("example-robot-data")
        candidates.append(pathlib.Path(dist.locate_file("cmeel.prefix")) / _RELATIVE)
    except importlib.metadata.PackageNotFoundError:
        pass
    for entry in sys.path:
        candidates.append(pathlib.Path(entry) / "cmeel.prefix" / _RELATIVE)
    candidates.append(pathlib.Path(sys.prefix) / _RELATIVE)
    for candidate in candidates:
        if candidate.is_dir():
            return candidate
    raise RobotFileNotFoundError("example-robot-data is not installed (pip install example-robot-data)")


def example_robot_path(name: str) -> pathlib.Path:
    """Path of an example-robot-data URDF by short name (e.g. ``ur5``) or relative path."""
    relative = EXAMPLE_ROBOTS.get(name, name)
    path = example_robot_data_dir() / relative
    if not path.is_file():
        raise RobotFileNotFoundError(f"example-robot-data has no {relative}")
    return path
