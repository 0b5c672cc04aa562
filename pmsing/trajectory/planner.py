"""One entry point for the planners (used by the CLI)."""

from __future__ import annotations

import os
from typing import Callable, Optional

from ..analysis.phase_plane import build_phase_plane
from ..model import ClosedChainRobot
from ..path.base import Path
from .exceptions import TrajectoryError, TrajectoryFileError
from .profile import PhaseTrajectory
from ..analysis.verdict import verify_dynamics
from .segments import TABLE_2_2, automatic_segments, integrate_segments, link_segments, parse_segments
from .time_optimal import INTERPOLATION_MARGIN, plan_time_optimal, reserved_dynamics
from .trapezoid import plan_trapezoid

METHODS = ("time-optimal", "eta", "trapezoid")


def read_segments(filename: str | os.PathLike[str]) -> list:
    """A JSON file: a list of [direction, s, sdot, eta_percent] rows."""
    from .profile import read_json

    rows = read_json(filename, "segments file")
    try:
        return parse_segments(rows)
    except TrajectoryError as exc:
        raise TrajectoryFileError(f"{filename}: {exc}") from None


def plan(robot: ClosedChainRobot, path: Path, method: str, margin: float = 0.0, grid_points: int = 1000,
         segments_file: Optional[str] = None, sdot_peak: Optional[float] = None, ramp: Optional[float] = None,
         progress: Optional[Callable[[int, int], None]] = None) -> PhaseTrajectory:
    """Plan a trajectory by ``method`` (time-optimal, eta, trapezoid)."""
    if method == "time-optimal":
        return plan_time_optimal(robot, path, grid_points, margin, progress=progress)
    if method == "trapezoid":
        kwargs = {k: v for k, v in (("sdot_peak", sdot_peak), ("ramp", ramp)) if v is not None}
        return plan_trapezoid(path, **kwargs)
    if method == "eta":
        dynamics = reserved_dynamics(robot, path, margin)
        if segments_file is not None:
            segments = read_segments(segments_file)
        elif path.name.startswith("thesis:") and int(path.name.split(":")[1]) in TABLE_2_2:
            segments = parse_segments(TABLE_2_2[int(path.name.split(":")[1])])
        else:
            result = verify_dynamics(dynamics, grid_points, progress=progress, reachability=False)
            if not result.trackable:
                raise TrajectoryError(f"{path.name} is not trackable with margin {margin:g}: {result.reason}")
            lower = [c for c in result.boundary_curves if c.type.startswith("lower")]
            _, trajectory = automatic_segments(result.plane, result.switching_points, path.s_start, path.s_end, lower)
            trajectory.meta["margin"] = margin
            return trajectory
        plane = build_phase_plane(dynamics, grid_points, progress=progress)
        trajectory = link_segments(integrate_segments(plane, segments), path.s_start, path.s_end, path.name)
        trajectory.meta.update({"margin": margin, "segments": [[g.direction, g.s, g.sdot, 100 * g.eta]
                                                              for g in segments]})
        return trajectory
    raise TrajectoryError(f"unknown method {method!r}: one of {', '.join(METHODS)}")


__all__ = ["INTERPOLATION_MARGIN", "METHODS", "plan", "read_segments"]
