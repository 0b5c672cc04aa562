"""Argument helpers shared by the subcommands."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any, Callable, Optional, Sequence

import numpy as np

from ..exceptions import InputError
from ..files import OutputFileError, check_output_path
from ..model import ClosedChainRobot, load_robot
from ..model.exceptions import TaskCoordinateError
from ..model.urdf_checks import DEFAULT_LIMITS, ResourceLimits
from ..simulation.plant import MAX_DAMPING
from ..validation import check_number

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


def number(name: str, low: Optional[float] = None, high: Optional[float] = None, low_open: bool = False,
           high_open: bool = False, integer: bool = False, hint: str = "") -> Callable[[str], float]:
    """An argparse ``type``: a finite number in a documented range, else a one-line usage error that
    shows the value as typed (``--margin 25`` → "margin 25 must be a number in [0, 1), e.g. 0.25")."""

    def parse(text: str) -> float:
        if len(text) > 64:
            raise argparse.ArgumentTypeError(f"{name}: a number of {len(text)} characters is refused")
        return check_number(text, name, low, high, low_open, high_open, integer, hint,
                            error=argparse.ArgumentTypeError)

    parse.__name__ = name  # argparse names the type in its messages
    return parse


def output_file(option: str) -> Callable[[str], str]:
    """An argparse ``type`` for a file pmsing will write: refused up front (before any work) when it
    names a directory, its directory does not exist, or it cannot be written there."""

    def parse(text: str) -> str:
        try:
            return check_output_path(text, option)
        except OutputFileError as exc:  # argparse's own one-line error, exit status 2
            raise argparse.ArgumentTypeError(str(exc)) from None

    parse.__name__ = option
    return parse


def parse_damping(text: Optional[str]) -> tuple[Optional[float], Optional[float]]:
    """``--damping REV,PRISM``: two numbers in [0, MAX_DAMPING] (None, None when not given)."""
    if text is None:
        return None, None
    values = parse_numbers(text, "--damping")
    if values.size != 2:
        raise argparse.ArgumentTypeError(f"--damping {text}: two numbers REV,PRISM are expected")
    return (check_number(values[0], "--damping REV", 0, MAX_DAMPING, error=argparse.ArgumentTypeError),
            check_number(values[1], "--damping PRISM", 0, MAX_DAMPING, error=argparse.ArgumentTypeError))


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
    """Print strict JSON: a NaN or infinity would make the output invalid JSON, so it is an error."""
    try:
        text = json.dumps(to_json(payload), indent=2, allow_nan=False)
    except ValueError:
        raise InputError("the result contains a non-finite number (NaN or infinity); strict JSON cannot "
                         "carry it, nothing printed") from None
    sys.stdout.write(text + "\n")


def add_limit_arguments(parser: argparse.ArgumentParser) -> None:
    """``--max-joints`` and ``--max-bytes``: the bounds on an untrusted robot file, raised on request."""
    parser.add_argument("--max-joints", type=number("max-joints", 1, 100_000, integer=True),
                        default=DEFAULT_LIMITS.max_joints, metavar="N",
                        help=f"refuse robot files with more joints (default {DEFAULT_LIMITS.max_joints})")
    parser.add_argument("--max-bytes", type=number("max-bytes", 1, 1 << 30, integer=True),
                        default=DEFAULT_LIMITS.max_bytes, metavar="B",
                        help=f"refuse larger robot files (default {DEFAULT_LIMITS.max_bytes} bytes)")


def resolve_robot(spec: str, open_chain: bool, args: Optional[argparse.Namespace] = None) -> ClosedChainRobot:
    """A robot file, or ``example-robot-data:NAME`` (an open chain, e.g. ur5), within the limits of
    ``args`` (``--max-joints``, ``--max-bytes``)."""
    limits = DEFAULT_LIMITS
    if args is not None and hasattr(args, "max_joints"):
        limits = ResourceLimits(max_bytes=int(args.max_bytes), max_joints=int(args.max_joints),
                                max_depth=max(DEFAULT_LIMITS.max_depth, int(args.max_joints)))
    return load_robot(spec, open_chain=open_chain, limits=limits)
