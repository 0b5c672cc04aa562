"""Argument helpers shared by the subcommands."""

from __future__ import annotations

import json
import sys
from typing import Any, Sequence

import numpy as np

from ..model import ClosedChainRobot, load_robot
from ..model.example_robots import example_robot_path
from ..model.exceptions import RobotFileFormatError, TaskCoordinateError

#: Options whose values are comma-separated numbers and may start with a minus sign.
NUMERIC_LIST_OPTIONS = ("--x", "--xdot")


def join_negative_values(argv: Sequence[str]) -> list[str]:
    """Rewrite ``--x -0.1,0.2`` as ``--x=-0.1,0.2``: argparse would read ``-0.1,0.2`` as an option."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        token = argv[i]
        if token in NUMERIC_LIST_OPTIONS and i + 1 < len(argv) and argv[i + 1].startswith("-"):
            out.append(f"{token}={argv[i + 1]}")
            i += 2
            continue
        out.append(token)
        i += 1
    return out


def parse_numbers(text: str, option: str) -> np.ndarray:
    """Comma-separated numbers (spaces allowed) → array; raises :class:`TaskCoordinateError`."""
    parts = [p for p in text.replace(" ", ",").split(",") if p]
    if not parts:
        raise TaskCoordinateError(f"{option}: no numbers in {text!r}")
    try:
        values = np.array([float(p) for p in parts])
    except ValueError:
        raise TaskCoordinateError(f"{option}: {text!r} is not a comma-separated list of numbers") from None
    if not np.all(np.isfinite(values)):
        raise TaskCoordinateError(f"{option}: {text!r} contains a non-finite number")
    return values


def to_json(value: Any) -> Any:
    """numpy arrays and scalars → JSON-ready lists and floats."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, dict):
        return {k: to_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_json(v) for v in value]
    return value


def print_json(payload: dict) -> None:
    json.dump(to_json(payload), sys.stdout, indent=2)
    sys.stdout.write("\n")


def resolve_robot(spec: str, open_chain: bool) -> ClosedChainRobot:
    """A robot file, or ``example-robot-data:NAME`` (an open chain, e.g. ur5)."""
    if spec.startswith("example-robot-data:"):
        return load_robot(example_robot_path(spec.split(":", 1)[1]), open_chain=True)
    try:
        return load_robot(spec, open_chain=open_chain)
    except RobotFileFormatError as exc:
        if "<pmsing>" in str(exc) and not open_chain:
            raise RobotFileFormatError(f"{exc} (for a plain URDF use --open-chain)") from None
        raise
