"""Argument helpers shared by the subcommands."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any, Callable, Optional

import numpy as np

from ..exceptions import InputError
from ..files import OutputFileError, check_output_path
from ..model import ClosedChainRobot, load_robot
from ..model.exceptions import TaskCoordinateError
from ..model.urdf_checks import DEFAULT_LIMITS, ResourceLimits
from ..validation import check_number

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
    from ..simulation.plant import MAX_DAMPING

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
    parser.add_argument("--task", metavar="FRAME[:AXES]",
                        help="task frame for formats that name none (MJCF): a site or body, with AXES x,y | x,z | "
                             "x,y,z (default) | se2 | se3, e.g. ee:x,y")
    parser.add_argument("--mode", type=number("mode", 0, 10_000, integer=True), metavar="K",
                        help="start from assembly mode K at the home pose (list them with 'pmsing inspect --modes'; "
                             "default: the declared home configuration)")
    parser.add_argument("--actuator", action="append", default=[], metavar="NAME=MIN:MAX",
                        help="set an actuated joint's force limits in N or N·m (MJCF motors without ctrlrange or "
                             "forcerange, or to override them); repeatable")


def resolve_robot(spec: str, open_chain: bool, args: Optional[argparse.Namespace] = None) -> ClosedChainRobot:
    """A robot file, or ``example-robot-data:NAME`` (an open chain, e.g. ur5), within the limits of
    ``args`` (``--max-joints``, ``--max-bytes``)."""
    limits = DEFAULT_LIMITS
    if args is not None and hasattr(args, "max_joints"):
        limits = ResourceLimits(max_bytes=int(args.max_bytes), max_joints=int(args.max_joints),
                                max_depth=max(DEFAULT_LIMITS.max_depth, int(args.max_joints)))
    task = getattr(args, "task", None) if args is not None else None
    actuators = tuple(getattr(args, "actuator", ()) or ()) if args is not None else ()
    robot = load_robot(spec, open_chain=open_chain, limits=limits, task=task, actuators=actuators)
    for notice in robot.robot_file.notices:
        print(f"pmsing: note: {notice}", file=sys.stderr)
    mode = getattr(args, "mode", None) if args is not None else None
    return robot if mode is None else robot.with_mode(int(mode))


def add_plant_arguments(parser: argparse.ArgumentParser) -> None:
    """The simulated plant and controller: ``--controller``, ``--mass-scale``, ``--damping``,
    ``--lost-deviation`` (shared by ``simulate``, ``animate --simulate`` and ``plot``)."""
    from ..simulation.closed_loop import LOST_DEVIATION
    from ..simulation.plant import MAX_DAMPING, MAX_MASS_SCALE

    parser.add_argument("--controller", choices=("modified", "conventional"), default="modified",
                        help="modified: path-velocity control with online time scaling (3.1-3.7); conventional: "
                             "computed-torque tracking of the time-indexed reference (2.29, 2.30) (default: modified)")
    parser.add_argument("--mass-scale", type=number("mass-scale", 0, MAX_MASS_SCALE, low_open=True), default=1.0,
                        metavar="K", help=f"plant masses and inertias ×K, in (0, {MAX_MASS_SCALE:g}] (default 1: "
                                          "the controller's model)")
    parser.add_argument("--damping", metavar="REV,PRISM",
                        help="viscous damping at every revolute (N·m·s/rad; point closures count as rotational "
                             "joints) and prismatic (N·s/m) joint, each in "
                             f"[0, {MAX_DAMPING:g}] (default: none)")
    parser.add_argument("--lost-deviation", type=number("lost-deviation", 0, 10, low_open=True),
                        default=LOST_DEVIATION, metavar="M",
                        help=f"abandon the run as lost beyond this position deviation, in m (default {LOST_DEVIATION:g})")


def plant_parameters(args: argparse.Namespace):
    """The :class:`~pmsing.simulation.PlantParameters` of :func:`add_plant_arguments`' options."""
    from ..simulation import PlantParameters

    return PlantParameters(args.mass_scale, *parse_damping(args.damping))
