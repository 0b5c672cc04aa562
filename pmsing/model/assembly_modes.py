"""Assembly modes: the closed configurations of a robot at one pose, found without hand seeds.

A parallel robot reaches a pose in several ways (a five-bar's elbows each up or down: four assembly
modes). pmsing finds them by multi-start Newton on the closure and task equations from the home
configuration and from ``MODE_STARTS`` random tree configurations (a fixed seed: the list is
reproducible), keeps those within the joint limits, merges duplicates (configurations closer than
``MODE_TOLERANCE`` after wrapping unlimited revolute joints to (−π, π]) and sorts them by their
actuated coordinates. ``ClosedChainRobot.with_mode(k)`` makes mode k the home configuration; every
later inverse kinematics is warm-started along the path from there, so the mode is kept along a path
as long as no singularity of the mechanism's kinematics is crossed.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, Optional, Sequence

import numpy as np
import pinocchio as pin

from .exceptions import WorkspaceError

if TYPE_CHECKING:  # pragma: no cover
    from .robot import ClosedChainRobot

#: Random starts of the search, the generator's seed, and the distance (rad, m) below which two
#: configurations are the same mode.
MODE_STARTS = 64
MODE_SEED = 20261215
MODE_TOLERANCE = 1e-6


@dataclasses.dataclass(frozen=True)
class AssemblyMode:
    """One closed configuration at the pose: tree q, actuated coordinates, σ_min(J)/σ_max(J)."""

    index: int
    q: np.ndarray
    q_active: np.ndarray
    sigma_ratio: float

    def __repr__(self) -> str:
        return f"AssemblyMode({self.index}, q_active={np.round(self.q_active, 6).tolist()}, " \
               f"sigma_ratio={self.sigma_ratio:.3g})"

    def as_dict(self) -> dict:
        return {"index": self.index, "q": self.q.tolist(), "q_active": self.q_active.tolist(),
                "sigma_ratio": self.sigma_ratio}


def _wrapped(robot: "ClosedChainRobot", q: np.ndarray) -> np.ndarray:
    """q with every unlimited one-DOF revolute coordinate wrapped to (−π, π]."""
    out = q.copy()
    limited = set(robot._limited_q.tolist())
    for j in range(1, robot.model.njoints):
        joint = robot.model.joints[j]
        if joint.nq == 1 and joint.shortname().startswith("JointModelR") and joint.idx_q not in limited:
            out[joint.idx_q] = float(np.angle(np.exp(1j * out[joint.idx_q])))
    return out


def find_assembly_modes(robot: "ClosedChainRobot", x: Optional[Sequence[float]] = None, starts: int = MODE_STARTS,
                        seed: int = MODE_SEED) -> list[AssemblyMode]:
    """The distinct closed configurations at task coordinates x (default: home), sorted."""
    from . import kinematics

    x = robot.home_x if x is None else robot.task.parse(x, "x")
    rng = np.random.default_rng(seed)
    neutral = pin.neutral(robot.model)
    candidates = [robot.home_q.copy()]
    for _ in range(starts):
        q = pin.integrate(robot.model, neutral, rng.uniform(-np.pi, np.pi, robot.model.nv))
        q[robot._limited_q] = rng.uniform(robot._lower, robot._upper)
        candidates.append(q)
    found: list[np.ndarray] = []
    for start in candidates:
        try:
            q = kinematics.inverse_kinematics(robot, x, start)
        except WorkspaceError:
            continue
        q = _wrapped(robot, q)
        if not any(np.max(np.abs(q - other)) < MODE_TOLERANCE for other in found):
            found.append(q)
    robot.reset_warm_start()
    modes = []
    for q in found:
        state = robot.dynamics(x, np.zeros(robot.task.dim), q)
        sigma = np.linalg.svd(state.J, compute_uv=False)
        modes.append((q, state.q_active.copy(), float(sigma.min() / max(sigma.max(), 1e-300))))
    robot.reset_warm_start()
    modes.sort(key=lambda m: tuple(np.round(m[1], 9)) + tuple(np.round(m[0], 9)))
    return [AssemblyMode(k, q, qa, ratio) for k, (q, qa, ratio) in enumerate(modes)]
