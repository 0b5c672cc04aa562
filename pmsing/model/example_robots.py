"""Locating robot files shipped by the example-robot-data package (data only, no Python loader)."""

from __future__ import annotations

import pathlib
import re
import sys

from .exceptions import RobotFileNotFoundError

_RELATIVE = pathlib.Path("share") / "example-robot-data" / "robots"

#: Short names for URDFs of example-robot-data.
EXAMPLE_ROBOTS = {"ur5": "ur_description/urdf/ur5_robot.urdf"}


def example_robot_data_dir() -> pathlib.Path:
    """The installed ``share/example-robot-data/robots`` directory."""
    import importlib.metadata  # here only: 15-20 ms to import, needed by example-robot-data:NAME only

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


#: Prefix of robot specifications that name an example-robot-data URDF.
PREFIX = "example-robot-data:"
#: A short name: letters, digits, ``_`` and ``-`` only — no ``/``, no ``..``, nothing outside the package.
_NAME = re.compile(r"[A-Za-z0-9_-]{1,64}")


def example_robot_path(name: str) -> pathlib.Path:
    """Path of an example-robot-data URDF by short name: a name of :data:`EXAMPLE_ROBOTS` (``ur5``) or
    the stem of a URDF in one of the package's ``*/urdf/`` folders (``solo`` → ``solo_description/
    urdf/solo.urdf``). Names with path separators or dots are refused, so nothing outside the
    package's directory is ever read."""
    if not _NAME.fullmatch(name):
        raise RobotFileNotFoundError(
            f"{PREFIX}{name[:80]}: a short name of letters, digits, '_' and '-' is expected (e.g. ur5)")
    root = example_robot_data_dir()
    if name in EXAMPLE_ROBOTS:
        path = root / EXAMPLE_ROBOTS[name]
    else:
        matches = sorted(root.glob(f"*/urdf/{name}.urdf"))
        if not matches:
            raise RobotFileNotFoundError(f"{PREFIX}{name}: example-robot-data has no such robot")
        path = matches[0]
    resolved = path.resolve()
    if not resolved.is_file() or root.resolve() not in resolved.parents:
        raise RobotFileNotFoundError(f"{PREFIX}{name}: example-robot-data has no such robot")
    return resolved
