"""Predicted path deviation of a member: the modified controller on the reduced dynamics along the path.

The plant a member stands for is M_m(x) ẍ + b_m(x, ẋ) + e_m ṡ = J(x) τ with τ saturated at the
member's (derated) limits; the controller (3.1–3.7) uses the nominal model. pmsing predicts the
deviation ‖x − r(s)‖ by running that controller, step for step at the control rate, on the
*reduced* dynamics linearised about the path:

* the state is the task-space error e = x ⊖ r(s_c) and ė = ẋ − r′(s_c) ṡ_c, with s_c, ṡ_c the
  controller's own path states (advanced by the period's mean ṡ, as
  :class:`~pmsing.control.ModifiedController`);
* M, b, J of both the controller's model and the member are taken on the path at the plant's own
  path parameter σ = s_c + r′ᵀe / ‖r′‖² (first order), from the plane's nodes, linear in s between
  them; b's velocity term uses the plant's path speed ṡ_p = r′ᵀẋ/‖r′‖²;
* forces are held over each control period (zero-order hold); the member's error acceleration
  is taken as linear over the period, from its value at the start to the one the held forces give
  at the end (applied one step late, since the end's model values are the next step's). Without
  that the nominal member of path 2's margin-0.25 plan predicted 0 against the full plant's 0.136 mm
  at 1 kHz; with it, 0.137 mm (and 0.0331 against 0.0331 mm at 4 kHz);
* the reference then moves on to the controller's next s, which is where the continuous motion
  under that s̈_c ends except where the clamp ṡ ≥ 0 acts. (Until 0.3.0.dev4 the controller's
  semi-implicit Euler step led the plant by ½ s̈ dt² a step, and the predictor kept that lead: at
  1 kHz it was most of the deviation on the nominal plant.)

What this leaves out: the dependence of M, b, J on the deviation itself (second order in e except
close to a singular position, where σ_min(J) changes fastest across the path), closure drift, and
the full tree's internal motion (the full plant is the simulator's). The prediction reported is
``PREDICTION_FACTOR`` × the reduced run's maximum plus ``PREDICTION_FLOOR``; docs/robustness.md
states how that factor was chosen and how it is checked against the full plant.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from typing import Optional, Sequence

import numpy as np

from ..control import ControllerGains
from ..control.controllers import matvec, modified_law_batch, path_state_step
from ..linalg import solve_vector
from ..path.base import Path
from ..simulation.closed_loop import CONTROL_RATE, END_S_TOLERANCE, LOST_DEVIATION, TIME_ALLOWANCE
from ..trajectory.profile import HermiteCurve, PhaseTrajectory
from . import forked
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


def _node_rows(blocks: Sequence[np.ndarray], order: np.ndarray) -> np.ndarray:
    """Per-node quantities side by side, one row per node in ``order`` (interpolated linearly in s by
    :func:`predict_batch`)."""
    return np.concatenate([b.reshape(b.shape[0], -1) for b in blocks], axis=1)[order]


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
    return predict_batch(pn, nominal, path, trajectory, [member], tau_min, tau_max, gains, lost_deviation, rate,
                         bands)[0]


def _batch_dot(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Row-wise dot products xₖ·yₖ (each row's own sum, whatever the number of rows)."""
    return np.einsum("ij,ij->i", x, y)


def _plant_path_speed(R1: np.ndarray, sdot_c: np.ndarray, edot: np.ndarray, positive: np.ndarray,
                      safe: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(ṡ_p, ṡ_p² as a column) of every member: the plant's path speed r′ᵀẋ/‖r′‖², ẋ = r′ ṡ_c + ė
    (0 where r′ vanishes)."""
    xdot = R1 * sdot_c[:, None] + edot
    sdot_p = np.where(positive, _batch_dot(R1, xdot) / safe, 0.0)
    return sdot_p, (sdot_p**2)[:, None]


def _error_acceleration(Js, Mms, bvms, gms, ems, forces, sdot_p, sdot_p2, R1, R2, sddot_c, sdot_c2) -> np.ndarray:
    """ë = ẍ − (r′ s̈_c + r″ ṡ_c²) of every member: its task acceleration under ``forces``,
    M_m ẍ = J τ − b_m ṡ_p² − g_m − e_m ṡ_p (one LAPACK solve per member, stacked), less the
    reference's."""
    rhs = matvec(Js, forces) - bvms * sdot_p2 - gms - ems * sdot_p[:, None]
    return solve_vector(Mms, rhs) - (R1 * sddot_c[:, None] + R2 * sdot_c2)


def predict_batch(pn: ParametricNodes, nominal: Sequence, path: Path, trajectory: PhaseTrajectory,
                  members: Sequence[Member], tau_min: np.ndarray, tau_max: np.ndarray,
                  gains: ControllerGains = ControllerGains(), lost_deviation: float = LOST_DEVIATION,
                  rate: float = CONTROL_RATE, bands: Sequence[tuple[float, float]] = ()) -> list[PredictedRun]:
    """:func:`predict_member` for several members in lockstep: every step advances all members still
    running, their small matrix products, inverses and solves stacked into one call each. Each
    member's arithmetic is its own (stacked LAPACK and gemv calls per matrix, elementwise operations,
    row-wise sums): a member run alone or with others gives the same bits (tested)."""
    robot = pn.robot
    task = robot.task
    count = len(members)
    if count == 0:
        return []
    M0, bv0, g0, r2 = nominal if isinstance(nominal, _NominalArrays) else _nominal_arrays(nominal)
    order = np.argsort(pn.s, kind="stable")
    grid = pn.s[order]
    shared_table = _node_rows([M0, bv0, g0, pn.J], order)
    per_member = []
    for member in members:
        a_m, c_m, g_m, e_m = pn.coefficients(member)
        M_m = pn.mass_matrix(member)
        # b's velocity part per unit ṡ²: c − M r″ (2.5), for the member (the model's: _nominal_arrays).
        bvm = c_m - np.einsum("kij,kj->ki", M_m, r2)
        per_member.append(_node_rows([M_m, bvm, g_m, e_m], order))
    member_table = np.stack(per_member)  # (members, nodes, columns)
    last = grid.size - 2
    n, na = task.dim, tau_min.size
    derating = np.array([m.derating for m in members])
    lo_m, hi_m = derating[:, None] * tau_min[None, :], derating[:, None] * tau_max[None, :]
    saturation_slack = SATURATION_TOLERANCE * (hi_m - lo_m)
    at_hi, at_lo = hi_m - saturation_slack, lo_m + saturation_slack
    reference = HermiteCurve(trajectory.s, trajectory.sdot**2, trajectory.sddot,
                             np.arange(trajectory.s.size, dtype=float), "reference")
    alpha = gains.alpha_for(path)
    dt = 1.0 / rate
    position_rows = task.position_rows
    s_start, s_end = path.s_start, path.s_end
    span = s_end - s_start
    end_s = s_end - END_S_TOLERANCE * span
    s_c = np.full(count, float(trajectory.s[0]))
    sdot_c = np.full(count, float(trajectory.sdot[0]))
    e, edot, integral = np.zeros((count, n)), np.zeros((count, n)), np.zeros((count, n))
    # The last period's held forces, s̈_c and error acceleration at its start (for the correction below).
    held, held_sddot, held_eddot = np.zeros((count, na)), np.zeros(count), np.zeros((count, n))
    steps = int(np.ceil((TIME_ALLOWANCE[0] * trajectory.duration + TIME_ALLOWANCE[1]) / dt))
    s_logs: list[list[float]] = [[] for _ in range(count)]
    dev_logs: list[list[float]] = [[] for _ in range(count)]
    saturated = [0] * count
    saturated_outside = [0] * count
    reasons = ["time limit reached before the end of the path"] * count
    done = [False] * count
    running = list(range(count))
    band_list = list(bands)
    for k in range(steps):
        if not running:
            break
        act = np.array(running)
        s = np.minimum(np.maximum(s_c[act], s_start), s_end)
        R1, R2 = path.tangents_at(s.tolist())
        E, Ed, sd = e[act], edot[act], sdot_c[act]
        norm2 = _batch_dot(R1, R1)
        positive = norm2 > 0
        safe = np.where(positive, norm2, 1.0)
        sigma = np.minimum(np.maximum(s + np.where(positive, _batch_dot(R1, E) / safe, 0.0), s_start), s_end)
        # The nodes' quantities at σ, linear between the nodes around it (for every member at once).
        i_arr = np.minimum(np.maximum(np.searchsorted(grid, sigma, side="left") - 1, 0), last)
        h = grid[i_arr + 1] - grid[i_arr]
        with np.errstate(divide="ignore", invalid="ignore"):
            w_arr = np.where(h <= 0, 0.0, np.minimum(np.maximum((sigma - grid[i_arr]) / h, 0.0), 1.0))[:, None]
        row = shared_table[i_arr] * (1.0 - w_arr) + shared_table[i_arr + 1] * w_arr
        mine = member_table[act, i_arr] * (1.0 - w_arr) + member_table[act, i_arr + 1] * w_arr
        M0s = row[:, :n * n].reshape(-1, n, n)
        bv0s, g0s = row[:, n * n:n * n + n], row[:, n * n + n:n * n + 2 * n]
        Js = row[:, n * n + 2 * n:].reshape(-1, n, na)
        Mms = mine[:, :n * n].reshape(-1, n, n)
        bvms, gms, ems = mine[:, n * n:n * n + n], mine[:, n * n + n:n * n + 2 * n], mine[:, n * n + 2 * n:]
        sd2 = (sd**2)[:, None]
        sdot_p, sdot_p2 = _plant_path_speed(R1, sd, Ed, positive, safe)
        if k:
            # The last period's error acceleration changed while its forces were held: its value
            # here under those forces (the reference's r′ s̈_c + r″ ṡ_c² here) against the value at
            # the period's start. Taken as linear over the period, that adds Δ dt²/6 to e and
            # Δ dt/2 to ė (the full plant has it: on the nominal member 0.14 mm at 1 kHz).
            change = _error_acceleration(Js, Mms, bvms, gms, ems, held[act], sdot_p, sdot_p2, R1, R2,
                                         held_sddot[act], sd2) - held_eddot[act]
            E = E + change * (dt * dt / 6.0)
            Ed = Ed + change * (0.5 * dt)
            sdot_p, sdot_p2 = _plant_path_speed(R1, sd, Ed, positive, safe)
        integral[act] += E * dt
        # The controller (3.3–3.7) on the nominal model at the measured state, for all at once.
        b_model = bv0s * sdot_p2 + g0s
        tau, sddot_c, _ = modified_law_batch(gains, alpha, reference, s, sd, R1, R2, E, Ed, integral[act],
                                             M0s, b_model, Js, tau_min, tau_max)
        applied = np.minimum(np.maximum(tau, lo_m[act]), hi_m[act])  # (np.clip, without its dispatch)
        at_limit = ((tau >= at_hi[act]) | (tau <= at_lo[act])).any(axis=1).tolist()
        sigma_list = sigma.tolist()
        # The member over one period: the error acceleration at its start (linear over it with the
        # correction above), the reference moving with s̈_c.
        eddot = _error_acceleration(Js, Mms, bvms, gms, ems, applied, sdot_p, sdot_p2, R1, R2, sddot_c, sd2)
        held[act], held_sddot[act], held_eddot[act] = applied, sddot_c, eddot
        E = E + Ed * dt + 0.5 * eddot * dt * dt
        Ed = Ed + eddot * dt
        # The controller's next s (ModifiedController's step) departs from the continuous motion
        # only where its clamp ṡ ≥ 0 acts.
        sdot_next, step = path_state_step(sd, sddot_c, dt)
        E = E - R1 * (step - (sd * dt + 0.5 * sddot_c * dt * dt))[:, None]
        Ed = Ed - R1 * (sdot_next - (sd + sddot_c * dt))[:, None]
        e[act], edot[act], sdot_c[act] = E, Ed, sdot_next
        s_c[act] = s_c[act] + step
        offset = E[:, position_rows]
        deviation = np.sqrt(_batch_dot(offset, offset)).tolist()
        s_now = s_c[act].tolist()
        still = []
        for j, m in enumerate(running):
            if at_limit[j]:
                saturated[m] += 1
                if not any(lo_b <= sigma_list[j] <= hi_b for lo_b, hi_b in band_list):
                    saturated_outside[m] += 1
            d = deviation[j]
            s_logs[m].append(s_now[j])
            dev_logs[m].append(d)
            if not math.isfinite(d) or d > lost_deviation:
                reasons[m] = f"lost the path at s = {s_now[j]:.4g} (deviation {d * 1e3:.3g} mm)"
                continue
            if s_now[j] >= end_s:
                done[m] = True
                reasons[m] = "reached the end"
                continue
            still.append(m)
        running = still
    out = []
    for m, member in enumerate(members):
        deviations = np.array(dev_logs[m])
        worst = float(deviations.max()) if deviations.size else 0.0
        steps_run = max(len(dev_logs[m]), 1)
        times = (np.arange(len(dev_logs[m])) + 1) * dt
        out.append(PredictedRun(member, done[m], worst, predicted(worst), saturated[m] / steps_run, times,
                                np.array(s_logs[m]), deviations, reasons[m], saturated_outside[m] / steps_run))
    return out


#: Member predictions of one plan run in lockstep (:func:`predict_batch`), in up to this many forked
#: processes (default: one per core) with at least ``MIN_PARALLEL_MEMBERS`` members each; fewer
#: members, one core, a daemonic process (a Dask worker), a process with other threads (forking one
#: risks a child stuck on a lock another thread held) or a platform without fork run them here in
#: one batch. Each member's prediction is the same computation either way (:func:`predict_batch`).
PREDICTION_WORKERS: Optional[int] = None
MIN_PARALLEL_MEMBERS = 32


def _prediction_workers(count: int) -> int:
    import os

    if count < 2 * MIN_PARALLEL_MEMBERS or not forked.fork_allowed():
        return 1
    return max(1, min(int(PREDICTION_WORKERS or os.cpu_count() or 1), count // MIN_PARALLEL_MEMBERS))


def _predict_chunk(job: tuple, chunk: tuple[int, int]) -> list[PredictedRun]:
    pn, stacked, path, trajectory, members, gains, lost, bands, rate = job
    return predict_batch(pn, stacked, path, trajectory, members[chunk[0]:chunk[1]], pn.robot.force_min,
                         pn.robot.force_max, gains, lost, rate, bands=bands)


def predict_members(pn: ParametricNodes, nominal: Sequence, path: Path, trajectory: PhaseTrajectory,
                    members: Sequence[Member], gains: ControllerGains = ControllerGains(),
                    tolerance: Optional[float] = None, bands: Sequence[tuple[float, float]] = (),
                    rate: float = CONTROL_RATE) -> list[PredictedRun]:
    """:func:`predict_member` for every member (the robot's full limits are the controller's) at the
    control ``rate`` (Hz), in lockstep, in forked processes when there are many
    (:data:`PREDICTION_WORKERS`), in the members' order."""
    lost = LOST_DEVIATION if tolerance is None else max(LOST_DEVIATION, 4.0 * tolerance)
    stacked = _nominal_arrays(nominal)
    members = list(members)
    workers = _prediction_workers(len(members))
    size = -(-len(members) // workers)
    chunks = [(i, min(i + size, len(members))) for i in range(0, len(members), size)] or [(0, 0)]
    predict = functools.partial(_predict_chunk, (pn, stacked, path, trajectory, members, gains, lost, tuple(bands),
                                                 float(rate)))
    parts = map(predict, chunks) if workers == 1 else forked.forked_map(predict, chunks, workers)
    return [run for part in parts for run in part]
