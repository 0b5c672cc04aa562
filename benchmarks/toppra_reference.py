"""TOPP-RA (toppra) on pmsing's models — for comparison only (pmsing does not depend on toppra).

Two ways to hand toppra the same model:

* ``toppra_on_rows``: toppra's canonical linear constraint fed pmsing's exact feasible-set rows at
  the same nodes (α u + β ṡ² ≤ q). Its collocation optimum is the reference duration "on the same
  grid"; its profile holds s̈ constant per interval and is checked densely by ``pmsing check``.
* ``toppra_second_order``: toppra's usual route, ``SecondOrderConstraint`` with an inverse-dynamics
  function (the task force M ẍ + b from pmsing's model) and F(x) τ-bounds through J(x)⁻¹ — the
  end-to-end timing comparison ("same model functions, same grid"); it needs J invertible.
"""

from __future__ import annotations

import numpy as np
import toppra
import toppra.algorithm
import toppra.constraint

from pmsing.analysis.phase_plane import PhasePlane
from pmsing.model import WorkspaceError
from pmsing.path.base import Path
from pmsing.path_dynamics import PathDynamics
from pmsing.trajectory.profile import PhaseTrajectory

toppra.setup_logging("WARNING")


class _RowsConstraint(toppra.constraint.LinearConstraint):
    def __init__(self, P: np.ndarray, q: np.ndarray) -> None:
        super().__init__()
        self._P, self._q = P, q

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        m = self._P.shape[1]
        F = np.repeat(np.eye(m)[None], self._P.shape[0], axis=0)
        return self._P[:, :, 0], self._P[:, :, 1], np.zeros_like(self._q), F, self._q, None, None


class PathForToppra(toppra.interpolator.AbstractGeometricPath):
    """A pmsing path as toppra's geometric path (task coordinates, exact derivatives)."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def __call__(self, ss, order=0):
        scalar = np.isscalar(ss)
        values = np.atleast_1d(np.asarray(ss, dtype=float))
        out = np.array([(self.path.position, self.path.first, self.path.second)[order](v) for v in values])
        return out[0] if scalar else out

    @property
    def dof(self) -> int:
        return self.path.dim

    @property
    def path_interval(self):
        return np.array([self.path.s_start, self.path.s_end])


def unique_nodes(plane: PhasePlane) -> np.ndarray:
    """Node indices with strictly increasing s (at a breakpoint, the right limit)."""
    keep = [k for k in range(len(plane)) if k + 1 == len(plane) or plane.s[k + 1] > plane.s[k]]
    return np.array(keep)


def toppra_on_rows(plane: PhasePlane) -> tuple[np.ndarray, np.ndarray, float]:
    """toppra's collocation optimum on the plane's nodes: (s, ṡ, duration)."""
    idx = unique_nodes(plane)
    m = max(plane.rows[k].P.shape[0] for k in idx)
    P = np.zeros((idx.size, m, 2))
    q = np.ones((idx.size, m))
    for i, k in enumerate(idx):
        rows = plane.rows[k]
        P[i, : rows.P.shape[0]] = rows.P
        q[i, : rows.q.size] = rows.q
    grid = plane.s[idx]
    algorithm = toppra.algorithm.TOPPRA([_RowsConstraint(P, q)], PathForToppra(plane.dynamics.path), gridpoints=grid,
                                        solver_wrapper="seidel")
    _, sd, _, _ = algorithm.compute_parameterization(0, 0, return_data=True)
    if sd is None:
        raise RuntimeError("toppra found the path infeasible")
    sd = np.maximum(np.asarray(sd, dtype=float), 0.0)
    return grid, sd, duration_zoh(grid, sd)


def duration_zoh(s: np.ndarray, sdot: np.ndarray) -> float:
    """Duration of a profile with s̈ constant per interval (ṡ² linear): Σ 2Δ/(ṡ_i + ṡ_{i+1})."""
    return float(np.sum(2.0 * np.diff(s) / (sdot[:-1] + sdot[1:])))


def zoh_trajectory(s: np.ndarray, sdot: np.ndarray, name: str) -> PhaseTrajectory:
    """toppra's profile (s̈ constant per interval) as a pmsing trajectory (repeated nodes)."""
    w = sdot**2
    u = np.diff(w) / (2.0 * np.diff(s))
    out_s, out_v, out_u = [s[0]], [sdot[0]], [u[0]]
    for k in range(1, s.size - 1):
        out_s += [s[k], s[k]]
        out_v += [sdot[k], sdot[k]]
        out_u += [u[k - 1], u[k]]
    out_s.append(s[-1]), out_v.append(sdot[-1]), out_u.append(u[-1])
    return PhaseTrajectory(np.array(out_s), np.array(out_v), np.array(out_u), "toppra (collocation)", name)


def toppra_second_order(dynamics: PathDynamics, grid: np.ndarray) -> tuple[np.ndarray, float]:
    """toppra's standard second-order constraint with pmsing's model functions: (ṡ, duration)."""
    robot = dynamics.robot
    n = robot.dim

    def inv_dyn(x, xdot, xddot):
        state = robot.dynamics(x, xdot)
        return state.M @ xddot + state.b

    def constraint_F(x):
        try:
            J_inv = np.linalg.inv(robot.dynamics(x).J)
        except WorkspaceError:  # toppra probes the shape at x = 0, which may be outside the workspace
            return np.zeros((2 * robot.n_actuators, n))
        return np.vstack([J_inv, -J_inv])

    def constraint_g(x):
        return np.concatenate([dynamics.tau_max, -dynamics.tau_min])

    robot.reset_warm_start()
    constraint = toppra.constraint.SecondOrderConstraint(inv_dyn, constraint_F, constraint_g, n,
                                                         discretization_scheme=toppra.constraint.DiscretizationType.Collocation)
    algorithm = toppra.algorithm.TOPPRA([constraint], PathForToppra(dynamics.path), gridpoints=grid,
                                        solver_wrapper="seidel")
    _, sd, _, _ = algorithm.compute_parameterization(0, 0, return_data=True)
    if sd is None:
        raise RuntimeError("toppra found the path infeasible")
    sd = np.maximum(np.asarray(sd, dtype=float), 0.0)
    return sd, duration_zoh(grid, sd)
