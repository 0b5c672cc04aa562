"""Dense, planner-independent check of a trajectory's actuator forces (``pmsing check``).

At ≥ ``samples_per_interval`` points inside every interval of the trajectory, plus at every singular
position (found afresh from the samples), the required task force f = a s̈ + c ṡ² + g (2.5) is split
with the SVD J = U Σ Vᵀ (singular values below σ_tol·σ_max dropped, 2.15–2.16):

* the *unproducible* part ‖U_⊥ᵀ f‖ — the component along singular directions, which no actuator
  forces can produce (≈ 0 for a valid trajectory);
* the consistent actuator forces τ = V_r Σ_r⁻¹ U_rᵀ f + V_⊥ t, with the free internal forces t chosen
  to bring τ as close to its box as possible (an LP, only at singular samples).

``max_force_excess`` = max over samples of (largest bound violation of τ) + unproducible part (N).
"""

from __future__ import annotations

import dataclasses
import os
from typing import Callable, Optional

import numpy as np
from scipy.optimize import linprog

from ..analysis.singular_positions import find_singular_positions
from ..feasibility.canonical import SINGULAR_TOLERANCE
from ..path_dynamics import PathCoefficients, PathDynamics
from .exceptions import TrajectoryError
from .profile import PhaseTrajectory

#: Default samples per trajectory interval.
SAMPLES_PER_INTERVAL = 50


@dataclasses.dataclass
class CheckReport:
    """Worst force excess along the trajectory and where it occurs."""

    max_force_excess: float
    max_unproducible: float
    worst_s: float
    samples: int
    singular_s: list[float]
    excess_profile: tuple[np.ndarray, np.ndarray]  # (s, excess) at every sample

    def __repr__(self) -> str:
        return (f"CheckReport(max_force_excess={self.max_force_excess:.4g} N, max_unproducible="
                f"{self.max_unproducible:.3g} N, worst_s={self.worst_s:.6g}, samples={self.samples})")

    def as_dict(self) -> dict:
        return {"max_force_excess": self.max_force_excess, "max_unproducible": self.max_unproducible,
                "worst_s": self.worst_s, "samples": self.samples, "singular_s": self.singular_s}


def force_excess(c: PathCoefficients, sdot2: float, sddot: float, tau_min: np.ndarray, tau_max: np.ndarray
                 ) -> tuple[float, float, np.ndarray]:
    """(excess, unproducible, τ) of the required force at one state (N)."""
    f = c.a * sddot + c.c * sdot2 + c.g
    U, S, Vt = np.linalg.svd(c.J)
    rank = int(np.sum(S > SINGULAR_TOLERANCE * max(S[0], 1e-300)))
    unproducible = float(np.linalg.norm(U[:, rank:].T @ f))
    tau = Vt[:rank].T @ ((U[:, :rank].T @ f) / S[:rank])
    free = Vt[rank:].T
    violation = float(max(0.0, np.max(tau - tau_max), np.max(tau_min - tau)))
    if free.shape[1] and violation > 0:
        # min ε s.t. τ_min − ε ≤ τ + V_⊥ t ≤ τ_max + ε, ε ≥ 0 (variables t, ε).
        k = free.shape[1]
        A = np.block([[free, -np.ones((free.shape[0], 1))], [-free, -np.ones((free.shape[0], 1))]])
        b = np.concatenate([tau_max - tau, tau - tau_min])
        cost = np.zeros(k + 1)
        cost[-1] = 1.0
        lp = linprog(cost, A_ub=A, b_ub=b, bounds=[(None, None)] * k + [(0, None)], method="highs")
        if lp.status == 0:
            violation = float(lp.x[-1])
            tau = tau + free @ lp.x[:k]
    return violation + unproducible, unproducible, tau


def check_trajectory(dynamics: PathDynamics, trajectory: PhaseTrajectory,
                     samples_per_interval: int = SAMPLES_PER_INTERVAL,
                     progress: Optional[Callable[[int, int], None]] = None) -> CheckReport:
    """Evaluate the trajectory's forces densely against the robot's real limits (no margins)."""
    path = dynamics.path
    if trajectory.path_name and os.path.basename(trajectory.path_name) != os.path.basename(path.name):
        raise TrajectoryError(f"the trajectory was planned for {trajectory.path_name}, not {path.name}")
    if abs(trajectory.s[0] - path.s_start) > 1e-9 or abs(trajectory.s[-1] - path.s_end) > 1e-9:
        raise TrajectoryError(
            f"the trajectory spans [{trajectory.s[0]:.6g}, {trajectory.s[-1]:.6g}], the path "
            f"[{path.s_start:g}, {path.s_end:g}]")
    tau_min, tau_max = dynamics.tau_min, dynamics.tau_max
    intervals = trajectory.intervals
    samples: list[tuple[int, float]] = []
    for k in intervals:
        for s in np.linspace(trajectory.s[k], trajectory.s[k + 1], samples_per_interval + 1)[:-1]:
            samples.append((k, float(s)))
    samples.append((intervals[-1], float(trajectory.s[-1])))
    dynamics.robot.reset_warm_start()
    coefficients = []
    for i, (k, s) in enumerate(samples):
        side = -1 if any(abs(s - b) < 1e-12 for b in path.breakpoints) and s >= trajectory.s[k + 1] else 0
        coefficients.append(dynamics.at(s, side))
        if progress is not None and i % 200 == 0:
            progress(i, len(samples))
    singular = find_singular_positions(dynamics, coefficients)
    for value in singular:
        k = next(k for k in intervals if trajectory.s[k] <= value <= trajectory.s[k + 1])
        near = min(range(len(samples)), key=lambda i: abs(samples[i][1] - value))
        samples.append((k, value))
        coefficients.append(dynamics.at(value, 0, coefficients[near].q))
    if progress is not None:
        progress(len(samples), len(samples))
    s_all = np.array([s for _, s in samples])
    excess = np.zeros(len(samples))
    unproducible = np.zeros(len(samples))
    for i, ((k, s), c) in enumerate(zip(samples, coefficients)):
        w, u = trajectory.interval_samples(k, np.array([s]))
        excess[i], unproducible[i], _ = force_excess(c, float(w[0]), float(u[0]), tau_min, tau_max)
    worst = int(np.argmax(excess))
    order = np.argsort(s_all)
    return CheckReport(float(excess[worst]), float(unproducible.max()), float(s_all[worst]), len(samples),
                       singular, (s_all[order], excess[order]))
