"""Validation by simulation: the closed loop on the full plant at every vertex and at random members.

The plant samples each member's parameters (:meth:`PlantParameters.from_member`); the controller
keeps the nominal model. Members run in parallel worker processes (fork: the robot, path and
trajectory are inherited, not pickled); results are per-member summaries, in the members' order.
"""

from __future__ import annotations

import dataclasses
import functools
import os
from typing import Callable, Optional, Sequence

import numpy as np

from ..model import ClosedChainRobot
from ..path.base import Path
from ..simulation.closed_loop import CONTROL_RATE, LOST_DEVIATION, simulate
from ..simulation.plant import PlantParameters
from ..trajectory.profile import PhaseTrajectory
from . import forked
from .uncertainty_file import Member, UncertaintySet

#: Largest number of members one validation runs (each is a full closed-loop simulation).
MAX_MEMBERS = 2000


@dataclasses.dataclass
class MemberRun:
    """One member's simulated run (the summary of :class:`~pmsing.simulation.SimulationResult`)."""

    member: Member
    kind: str  # "vertex" or "random"
    reached_end: bool
    max_deviation: float
    saturated_fraction: float
    reason: str

    def as_dict(self) -> dict:
        return {"kind": self.kind, "member": self.member.as_dict(), "reached_end": self.reached_end,
                "max_deviation": self.max_deviation, "saturated_fraction": self.saturated_fraction,
                "reason": self.reason}


def _run(job: tuple, index_member: tuple[int, Member, str]) -> MemberRun:
    index, member, kind = index_member
    robot, path, trajectory, controller, lost, rate = job
    result = simulate(robot, path, trajectory, controller, PlantParameters.from_member(member), lost_deviation=lost,
                      rate=rate)
    return MemberRun(member, kind, result.reached_end, result.max_deviation, result.saturated_fraction, result.reason)


def choose_members(uset: UncertaintySet, spec: str, seed: int = 0) -> list[tuple[Member, str]]:
    """``vertices``, ``N`` (random members), or ``vertices+N``: the members to simulate, with their kind."""
    from .exceptions import UncertaintyError

    text = str(spec).strip()
    out: list[tuple[Member, str]] = []
    parts = text.split("+")
    for part in parts:
        part = part.strip()
        if part == "vertices":
            out += [(m, "vertex") for m in uset.vertices()]
        elif part.isdigit() and 0 < int(part) <= MAX_MEMBERS:
            out += [(m, "random") for m in uset.random_members(int(part), seed)]
        else:
            raise UncertaintyError(f"--members {text!r}: use vertices, a count N in [1, {MAX_MEMBERS}], or vertices+N")
    if len(out) > MAX_MEMBERS:
        raise UncertaintyError(f"--members {text!r}: {len(out)} members; at most {MAX_MEMBERS}")
    return out


def simulate_members(robot: ClosedChainRobot, path: Path, trajectory: PhaseTrajectory, controller: str,
                     members: Sequence[tuple[Member, str]], workers: Optional[int] = None,
                     lost_deviation: float = LOST_DEVIATION,
                     progress: Optional[Callable[[int, int], None]] = None,
                     rate: float = CONTROL_RATE) -> list[MemberRun]:
    """Simulate every member (in ``workers`` processes, default one per core; 1 runs in this process),
    the controller at ``rate`` (Hz)."""
    jobs = [(i, m, kind) for i, (m, kind) in enumerate(members)]
    workers = max(1, min(int(workers or os.cpu_count() or 1), len(jobs) or 1))
    run_one = functools.partial(_run, (robot, path, trajectory, controller, lost_deviation, rate))
    out: list[MemberRun] = []
    for k, run in enumerate(map(run_one, jobs) if workers == 1 else forked.forked_map(run_one, jobs, workers)):
        out.append(run)
        if progress:
            progress(k + 1, len(jobs))
    return out


def distribution(runs: Sequence[MemberRun]) -> dict:
    """Share reaching the end, and the max deviation's worst, median and 95th percentile (m)."""
    deviations = np.array([r.max_deviation for r in runs]) if runs else np.zeros(0)
    return {"members": len(runs), "reached_end": int(sum(r.reached_end for r in runs)),
            "worst_max_deviation": float(deviations.max()) if deviations.size else None,
            "median_max_deviation": float(np.median(deviations)) if deviations.size else None,
            "p95_max_deviation": float(np.percentile(deviations, 95)) if deviations.size else None,
            "worst_saturated_fraction": max((r.saturated_fraction for r in runs), default=None)}
