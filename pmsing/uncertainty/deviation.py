"""Predicted path deviation of a member: the modified controller on the reduced dynamics along the path.

The plant a member stands for is M_m(x) ẍ + b_m(x, ẋ) + e_m ṡ = J(x) τ with τ saturated at the
member's (derated) limits; the controller (3.1–3.7) uses the nominal model. pmsing predicts the
deviation ‖x − r(s)‖ by running that controller, step for step at the control rate, on the
*reduced* dynamics linearised about the path:

* the state is the task-space error e = x ⊖ r(s_c) and ė = ẋ − r′(s_c) ṡ_c, with s_c, ṡ_c the
  controller's own path states (semi-implicit Euler, as :class:`~pmsing.control.ModifiedController`);
* M, b, J of both the controller's model and the member are taken on the path at the plant's own
  path parameter σ = s_c + r′ᵀe / ‖r′‖² (first order), from the plane's nodes, linear in s between
  them; b's velocity term uses the plant's path speed ṡ_p = r′ᵀẋ/‖r′‖²;
* forces are held over each control period (zero-order hold) and the plant's acceleration is
  constant over it; the reference then moves on to the controller's next s (the one-period lead of
  the discrete controller is kept — at 1 kHz it is most of the deviation on the nominal plant).

What this leaves out: the dependence of M, b, J on the deviation itself (second order in e except
close to a singular position, where σ_min(J) changes fastest across the path), closure drift, and
the full tree's internal motion (the full plant is the simulator's). The prediction reported is
``PREDICTION_FACTOR`` × the reduced run's maximum plus ``PREDICTION_FLOOR``; docs/robustness.md
states how that factor was chosen and how it is checked against the full plant.
"""

from __future__ import annotations

import bisect
import dataclasses
import math
from typing import Optional, Sequence

import numpy as np

from ..control import ControllerGains
from ..control.controllers import modified_law
from ..linalg import solve_vector
from ..path.base import Path
from ..simulation.closed_loop import CONTROL_RATE, END_S_TOLERANCE, LOST_DEVIATION, TIME_ALLOWANCE
from ..trajectory.profile import HermiteCurve, PhaseTrajectory
from .parameter_model import ParametricNodes
from .uncertainty_file import Member

#: Reported prediction = PREDICTION_FACTOR × reduced maximum + PREDICTION_FLOOR (m).
PREDICTION_FACTOR = 1.2
PREDICTION_FLOOR = 5e-5
#: A step counts as saturated when a commanded force is at one of the member's limits or beyond, to
#: within this fraction of the actuator's range: where the modified law clips s̈ it puts the force
#: on the limit up to rounding, and the reduced loop has no authority left in that direction. (An
#: exact test of the clipped force against the command counted a rounding-dependent subset of
#: those steps: the trust test below then changed with the model's last bits.)
SATURATION_TOLERANCE = 1e-9


@dataclasses.dataclass
class PredictedRun:
    """The reduced closed loop of one member along a trajectory."""

    member: Member
    reached_end: bool
    max_deviation: float  # m, the reduced run's (not yet scaled)
    predicted_deviation: float  # m, PREDICTION_FACTOR × max + PREDICTION_FLOOR
    saturated_fraction: float
    time: np.ndarray
    s: np.ndarray
    deviation: np.ndarray
    reason: str
    #: Share of steps saturated while the plant is outside every crossing band (``bands`` given).
    saturated_outside_bands: float = 0.0

    def window_max(self, s_lo: float, s_hi: float) -> float:
        """Predicted deviation (scaled) over the steps with s in [s_lo, s_hi]."""
        inside = (self.s >= s_lo) & (self.s <= s_hi)
        return predicted(float(self.deviation[inside].max())) if inside.any() else 0.0

    def as_dict(self) -> dict:
        return {"member": self.member.as_dict(), "reached_end": self.reached_end,
                "predicted_deviation": self.predicted_deviation, "reduced_max_deviation": self.max_deviation,
                "saturated_fraction": self.saturated_fraction, "reason": self.reason}

    def __repr__(self) -> str:
        return (f"PredictedRun({self.member.describe()}, reached_end={self.reached_end}, "
                f"predicted={self.predicted_deviation * 1e3:.3g} mm)")


def predicted(reduced_max: float) -> float:
    """The reported prediction for a reduced run's maximum deviation (m)."""
    return PREDICTION_FACTOR * reduced_max + PREDICTION_FLOOR


class _NodeTable:
    """Per-node quantities stacked as one row per node, interpolated linearly in s."""

    def __init__(self, s: np.ndarray, blocks: Sequence[np.ndarray]) -> None:
        order = np.argsort(s, kind="stable")
        self.s = s[order]
        self._grid = self.s.tolist()  # (bisect on floats: the per-step lookup without numpy's call)
        self.shapes = [b.shape[1:] for b in blocks]
        self.sizes = [int(np.prod(sh)) for sh in self.shapes]
        self.table = np.concatenate([b.reshape(b.shape[0], -1) for b in blocks], axis=1)[order]

    def at(self, s: float) -> list[np.ndarray]:
        grid = self._grid
        i = bisect.bisect_left(grid, s) - 1  # = np.searchsorted(grid, s) − 1
        i = min(max(i, 0), len(grid) - 2)
        h = grid[i + 1] - grid[i]
        t = 0.0 if h <= 0 else min(max((s - grid[i]) / h, 0.0), 1.0)
        row = self.table[i] * (1.0 - t) + self.table[i + 1] * t
        out, k = [], 0
        for shape, size in zip(self.shapes, self.sizes):
            out.append(row[k:k + size].reshape(shape))
            k += size
        return out


class _NominalArrays(tuple):
    """(M, b's velocity part c − M r″ per unit ṡ², g, r″) of the nominal coefficients, stacked once
    for all members."""


def _nominal_arrays(nominal: Sequence) -> _NominalArrays:
    M0 = np.array([c.M for c in nominal])
    r2 = np.array([c.r2 for c in nominal])
    bv0 = np.array([c.c for c in nominal]) - np.einsum("kij,kj->ki", M0, r2)  # (2.5)
    return _NominalArrays((M0, bv0, np.array([c.g for c in nominal]), r2))


def predict_member(pn: ParametricNodes, nominal: Sequence, path: Path, trajectory: PhaseTrajectory,
                   member: Member, tau_min: np.ndarray, tau_max: np.ndarray,
                   gains: ControllerGains = ControllerGains(), lost_deviation: float = LOST_DEVIATION,
                   rate: float = CONTROL_RATE, bands: Sequence[tuple[float, float]] = ()) -> PredictedRun:
    """Run the reduced closed loop of ``member`` along ``trajectory`` (see the module docstring).

    ``nominal``: the plane's nominal coefficients at pn's nodes (M, a, c, g, r′, r″ of the model the
    controller uses); ``tau_min``, ``tau_max``: the robot's full limits (the controller's).
    """
    robot = pn.robot
    task = robot.task
    a_m, c_m, g_m, e_m = pn.coefficients(member)
    M_m = pn.mass_matrix(member)
    M0, bv0, g0, r2 = nominal if isinstance(nominal, _NominalArrays) else _nominal_arrays(nominal)
    # b's velocity part per unit ṡ²: c − M r″ (2.5), for the member (the model's: _nominal_arrays).
    bvm = c_m - np.einsum("kij,kj->ki", M_m, r2)
    table = _NodeTable(pn.s, [M0, bv0, g0, M_m, bvm, g_m, e_m, pn.J])
    lo_m, hi_m = member.derating * tau_min, member.derating * tau_max
    saturation_slack = SATURATION_TOLERANCE * (hi_m - lo_m)
    # The "at a limit" bounds as Python floats (the test runs per step on a handful of actuators).
    at_hi, at_lo = (hi_m - saturation_slack).tolist(), (lo_m + saturation_slack).tolist()
    reference = HermiteCurve(trajectory.s, trajectory.sdot**2, trajectory.sddot,
                             np.arange(trajectory.s.size, dtype=float), "reference")
    alpha = gains.alpha_for(path)
    dt = 1.0 / rate
    n = task.dim
    position_rows = task.position_rows
    s_c, sdot_c = float(trajectory.s[0]), float(trajectory.sdot[0])
    e, edot, integral = np.zeros(n), np.zeros(n), np.zeros(n)
    steps = int(np.ceil((TIME_ALLOWANCE[0] * trajectory.duration + TIME_ALLOWANCE[1]) / dt))
    times, s_log, dev_log = [], [], []
    saturated = 0
    saturated_outside = 0
    reason = "time limit reached before the end of the path"
    done = False
    span = path.s_end - path.s_start
    for k in range(steps):
        s = min(max(s_c, path.s_start), path.s_end)
        _, r1, r2s = path.derivatives(s)
        norm2 = float(r1 @ r1)
        sigma = s + (float(r1 @ e) / norm2 if norm2 > 0 else 0.0)
        sigma = min(max(sigma, path.s_start), path.s_end)
        M0s, bv0s, g0s, Mms, bvms, gms, ems, J = table.at(sigma)
        xdot = r1 * sdot_c + edot
        sdot_p = float(r1 @ xdot) / norm2 if norm2 > 0 else 0.0
        # The controller (3.3–3.7) on the nominal model at the measured state.
        integral += e * dt
        tau, sddot_c, _ = modified_law(gains, alpha, reference, s, sdot_c, r1, r2s, e, edot, integral, M0s,
                                       bv0s * sdot_p**2 + g0s, J, tau_min, tau_max)
        applied = np.minimum(np.maximum(tau, lo_m), hi_m)  # (np.clip, without its dispatch)
        tau_list = tau.tolist()
        if any(v >= h for v, h in zip(tau_list, at_hi)) or any(v <= lo for v, lo in zip(tau_list, at_lo)):
            saturated += 1
            if not any(lo_b <= sigma <= hi_b for lo_b, hi_b in bands):
                saturated_outside += 1
        # The member over one period: constant acceleration, the reference moving with s̈_c.
        xddot = solve_vector(Mms, J @ applied - bvms * sdot_p**2 - gms - ems * sdot_p)
        eddot = xddot - (r1 * sddot_c + r2s * sdot_c**2)
        e = e + edot * dt + 0.5 * eddot * dt * dt
        edot = edot + eddot * dt
        sdot_next = max(sdot_c + sddot_c * dt, 0.0)
        # The discrete controller's next s leads the continuous motion by ½ s̈ dt² (semi-implicit Euler).
        e = e - r1 * (sdot_next * dt - (sdot_c * dt + 0.5 * sddot_c * dt * dt))
        edot = edot - r1 * (sdot_next - (sdot_c + sddot_c * dt))
        sdot_c = sdot_next
        s_c = s_c + sdot_c * dt
        offset = e[position_rows]
        deviation = math.sqrt(float(offset @ offset))  # (numpy.linalg.norm's own formula for a vector)
        times.append((k + 1) * dt)
        s_log.append(s_c)
        dev_log.append(deviation)
        if not np.isfinite(deviation) or deviation > lost_deviation:
            reason = f"lost the path at s = {s_c:.4g} (deviation {deviation * 1e3:.3g} mm)"
            break
        if s_c >= path.s_end - END_S_TOLERANCE * span:
            done = True
            reason = "reached the end"
            break
    deviations = np.array(dev_log)
    worst = float(deviations.max()) if deviations.size else 0.0
    count = max(len(dev_log), 1)
    return PredictedRun(member, done, worst, predicted(worst), saturated / count,
                        np.array(times), np.array(s_log), deviations, reason, saturated_outside / count)


#: Member predictions of one plan run in up to this many forked processes (default: one per core);
#: fewer than ``MIN_PARALLEL_MEMBERS`` members, one core, a daemonic process (a Dask worker), a
#: process with other threads (forking one risks a child stuck on a lock another thread held) or a
#: platform without fork run them here. Each prediction is the same computation either way.
PREDICTION_WORKERS: Optional[int] = None
MIN_PARALLEL_MEMBERS = 4
_JOB: Optional[tuple] = None  # what the forked workers read (set around one pool's life)


def _prediction_workers(count: int) -> int:
    import multiprocessing
    import os
    import threading

    if count < MIN_PARALLEL_MEMBERS or multiprocessing.current_process().daemon or threading.active_count() > 1:
        return 1
    if "fork" not in multiprocessing.get_all_start_methods():
        return 1
    return max(1, min(int(PREDICTION_WORKERS or os.cpu_count() or 1), count))


def _predict_one(i: int) -> PredictedRun:
    pn, stacked, path, trajectory, members, gains, lost, bands = _JOB
    return predict_member(pn, stacked, path, trajectory, members[i], pn.robot.force_min, pn.robot.force_max, gains,
                          lost, bands=bands)


def predict_members(pn: ParametricNodes, nominal: Sequence, path: Path, trajectory: PhaseTrajectory,
                    members: Sequence[Member], gains: ControllerGains = ControllerGains(),
                    tolerance: Optional[float] = None, bands: Sequence[tuple[float, float]] = ()) -> list[PredictedRun]:
    """:func:`predict_member` for every member (the robot's full limits are the controller's), in
    forked processes when there are several (:data:`PREDICTION_WORKERS`), in the members' order."""
    global _JOB
    lost = LOST_DEVIATION if tolerance is None else max(LOST_DEVIATION, 4.0 * tolerance)
    stacked = _nominal_arrays(nominal)
    members = list(members)
    workers = _prediction_workers(len(members))
    _JOB = (pn, stacked, path, trajectory, members, gains, lost, tuple(bands))
    try:
        if workers == 1:
            return [_predict_one(i) for i in range(len(members))]
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        chunk = -(-len(members) // workers)
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork")) as pool:
            return list(pool.map(_predict_one, range(len(members)), chunksize=chunk))
    finally:
        _JOB = None
