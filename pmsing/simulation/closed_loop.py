"""Closed-loop runs: a controller on the plant at a fixed control rate, with the tracking record.

Deviation ‖x − r‖ is the position error (m) of the task frame; for SE(3) tasks the orientation error
(rad) is reported separately as ``max_rotation_deviation``.
"""

from __future__ import annotations

import dataclasses
import time
from typing import Callable, Optional

import numpy as np

from ..control import ControllerGains, ConventionalController, ModifiedController
from ..model import ClosedChainRobot
from ..path.base import Path
from ..trajectory.profile import PhaseTrajectory
from ..validation import check_number
from .exceptions import SimulationError
from .plant import ClosedChainPlant, PlantParameters

#: Control rate (Hz).
CONTROL_RATE = 1000.0
#: The control rates a simulation accepts (Hz): at 100 Hz a period is already the closed loop's
#: time constant (1/√K_p = 10 ms with the default gains); a run's step count is bounded separately
#: (``MAX_TRAJECTORY_DURATION`` at ``CONTROL_RATE``).
MIN_CONTROL_RATE, MAX_CONTROL_RATE = 100.0, 20000.0
#: A run is abandoned as lost when ‖x − r‖ exceeds this (m or rad-weighted).
LOST_DEVIATION = 0.01
#: An actuator within this fraction of its range from a limit counts as saturated.
SATURATION_BAND = 1e-6
#: The end counts as reached when the final deviation is below this (m).
END_TOLERANCE = 0.005
#: The modified controller has reached the end when s is this close to sf (fraction of the path).
END_S_TOLERANCE = 1e-3
#: Extra time allowed beyond the trajectory's duration (factor, plus seconds).
TIME_ALLOWANCE = (3.0, 1.0)
#: Longest trajectory a run accepts (s): one simulated second costs 0.35–0.8 s of wall time at 1 kHz.
MAX_TRAJECTORY_DURATION = 600.0


@dataclasses.dataclass
class SimulationResult:
    """What a closed-loop run did."""

    controller: str
    reached_end: bool
    final_s: float
    max_deviation: float
    rms_deviation: float
    saturated_fraction: float
    elapsed_s: float
    simulated_s: float
    max_closure_drift: float
    reason: str
    max_rotation_deviation: float
    time: np.ndarray
    s: np.ndarray
    x: np.ndarray
    reference: np.ndarray
    tau: np.ndarray
    q: np.ndarray  # the plant's tree configuration at every control step (for animations)
    #: Per step: the controller's s and ṡ, the planned trajectory's s and ṡ at t (both recorded only
    #: with ``record_reference``: the planned state costs a time-law inversion per step), ‖x − r‖ (m),
    #: the actuated joints' q and q̇, per-actuator saturation flags, the closure drift (m, rad).
    path_s: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))
    path_sdot: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))
    reference_s: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))
    reference_sdot: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))
    deviation: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))
    q_active: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 0)))
    qdot_active: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 0)))
    saturated: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 0), dtype=bool))
    closure_drift: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))

    def __repr__(self) -> str:
        return (f"SimulationResult({self.controller}, reached_end={self.reached_end}, final_s={self.final_s:.4g}, "
                f"max_deviation={self.max_deviation * 1e3:.3g} mm, saturated={self.saturated_fraction:.1%})")

    def as_dict(self) -> dict:
        return {"controller": self.controller, "reached_end": self.reached_end, "final_s": self.final_s,
                "max_deviation": self.max_deviation, "rms_deviation": self.rms_deviation,
                "saturated_fraction": self.saturated_fraction, "elapsed_s": self.elapsed_s,
                "simulated_s": self.simulated_s, "max_closure_drift": self.max_closure_drift, "reason": self.reason,
                "max_rotation_deviation": self.max_rotation_deviation}


def check_control_rate(rate: object, name: str = "rate", error: type[Exception] = SimulationError) -> float:
    """A control rate in Hz within [MIN_CONTROL_RATE, MAX_CONTROL_RATE], or ``error`` in one line."""
    return float(check_number(rate, name, MIN_CONTROL_RATE, MAX_CONTROL_RATE, hint="in Hz", error=error))


def planned_control_rate(trajectory: PhaseTrajectory) -> Optional[float]:
    """The control rate (Hz) a robust plan's deviations were predicted for — its ``meta.control_rate``,
    1 kHz for robust plans that do not say (the only rate before it could be chosen) —, None for
    other trajectories. A file's value outside [MIN_CONTROL_RATE, MAX_CONTROL_RATE] is refused."""
    meta = trajectory.meta
    if not meta.get("robust"):
        return None
    return check_control_rate(meta.get("control_rate", CONTROL_RATE), "the trajectory's control_rate")


def control_rate_for(trajectory: PhaseTrajectory) -> float:
    """The rate (Hz) to run ``trajectory`` at: a robust plan's :func:`planned_control_rate`, else
    CONTROL_RATE."""
    planned = planned_control_rate(trajectory)
    return CONTROL_RATE if planned is None else planned


def simulate(robot: ClosedChainRobot, path: Path, trajectory: PhaseTrajectory, controller: str = "modified",
             plant_parameters: PlantParameters = PlantParameters(), gains: ControllerGains = ControllerGains(),
             progress: Optional[Callable[[int, int], None]] = None,
             lost_deviation: float = LOST_DEVIATION, record_reference: bool = False,
             rate: float = CONTROL_RATE) -> SimulationResult:
    """Track ``trajectory`` along ``path`` with ``controller`` on the plant; record the run.

    The controller runs at ``rate`` (Hz) and its forces are held over each period. The run is
    abandoned as lost when the position deviation exceeds ``lost_deviation`` (m).
    ``record_reference`` also records the path parameter and the planned state per step (exports).

    The trajectory must belong to the path (:func:`pmsing.trajectory.check.validate_for_path`)."""
    from ..trajectory.check import validate_for_path

    validate_for_path(trajectory, path)
    lost_deviation = check_number(lost_deviation, "lost-deviation", 0.0, 10.0, low_open=True, hint="in m",
                                  error=SimulationError)
    rate = check_control_rate(rate)
    if not trajectory.duration <= MAX_TRAJECTORY_DURATION:
        raise SimulationError(f"the trajectory lasts {trajectory.duration:.4g} s; simulations accept at most "
                              f"{MAX_TRAJECTORY_DURATION:g} s")
    if trajectory.duration * rate > MAX_TRAJECTORY_DURATION * CONTROL_RATE:
        raise SimulationError(f"the trajectory lasts {trajectory.duration:.4g} s; at {rate:g} Hz simulations "
                              f"accept at most {MAX_TRAJECTORY_DURATION * CONTROL_RATE / rate:.4g} s")
    start = time.perf_counter()
    nominal = robot.copy()  # the controller's model, with its own warm starts
    plant = ClosedChainPlant(robot.copy(), plant_parameters)
    x0 = path.position(path.s_start)
    plant.reset(x0, path.first(path.s_start) * trajectory.sdot[0])
    ctrl = (ModifiedController if controller == "modified" else ConventionalController)(nominal, path, trajectory, gains)
    dt = 1.0 / rate
    t_max = TIME_ALLOWANCE[0] * trajectory.duration + TIME_ALLOWANCE[1]
    steps = int(np.ceil(t_max / dt))
    times, s_log, x_log, r_log, tau_log, dev, saturated = [], [], [], [], [], [], 0
    q_log, path_log, reference_log, active_log, flags_log, drift_log = [], [], [], [], [], []
    limit_band = SATURATION_BAND * (plant.force_max - plant.force_min)
    max_rotation = 0.0
    reason = "time limit reached before the end of the path"
    t = 0.0
    done = False
    for k in range(steps):
        x, xdot = plant.measure()
        tau, s_ref, r = ctrl.command(t, x, xdot, dt)
        applied = plant.step(tau, dt)
        at_limit = np.minimum(np.abs(applied - plant.force_min), np.abs(applied - plant.force_max)) <= limit_band
        flags = (np.abs(applied - tau) > 1e-9 * (1 + np.abs(tau))) | at_limit
        if np.any(flags):
            saturated += 1
        error = robot.task.difference(r, x)
        deviation = float(np.linalg.norm(error[robot.task.position_rows]))
        rotation_error = error[robot.task.rotation_rows]
        if rotation_error.size:
            max_rotation = max(max_rotation, float(np.linalg.norm(rotation_error)))
        times.append(t), s_log.append(s_ref), x_log.append(x), r_log.append(r), tau_log.append(applied)
        q_log.append(plant.q.copy())
        dev.append(deviation)
        if record_reference:
            planned = trajectory.state_at_time(t)
            path_log.append((ctrl.s, ctrl.sdot) if controller == "modified" else planned[:2])
            reference_log.append(planned[:2])
        active_log.append((plant.q[robot.active_idx_q], plant.v[robot.active_idx_v]))
        flags_log.append(flags)
        drift_log.append(plant.last_closure_drift)
        t += dt
        if progress is not None and k % 100 == 0:
            progress(k, steps)
        if not np.isfinite(deviation) or deviation > lost_deviation:
            reason = f"lost the path at s = {s_ref:.4g} (deviation {deviation * 1e3:.3g} mm)"
            break
        finished = (ctrl.s >= path.s_end - END_S_TOLERANCE * (path.s_end - path.s_start)) if controller == "modified" \
            else (t >= trajectory.duration)
        if finished:
            done = True
            break
    x_end, _ = plant.measure()
    final_error = float(np.linalg.norm(robot.task.difference(path.position(path.s_end), x_end)[:3]))
    reached = done and final_error <= END_TOLERANCE and max(dev) <= lost_deviation
    if done:
        reason = "reached the end" if reached else f"ended {final_error * 1e3:.3g} mm from the path's end"
    if progress is not None:
        progress(steps, steps)
    deviations = np.array(dev)
    return SimulationResult(
        controller=controller, reached_end=bool(reached), final_s=float(s_log[-1]),
        max_deviation=float(deviations.max()), rms_deviation=float(np.sqrt(np.mean(deviations**2))),
        saturated_fraction=saturated / len(dev), elapsed_s=time.perf_counter() - start, simulated_s=t,
        max_closure_drift=plant.max_closure_drift, reason=reason, max_rotation_deviation=max_rotation,
        time=np.array(times), s=np.array(s_log),
        x=np.array(x_log), reference=np.array(r_log), tau=np.array(tau_log), q=np.array(q_log),
        path_s=np.array([p[0] for p in path_log]), path_sdot=np.array([p[1] for p in path_log]),
        reference_s=np.array([p[0] for p in reference_log]), reference_sdot=np.array([p[1] for p in reference_log]),
        deviation=deviations, q_active=np.array([a[0] for a in active_log]),
        qdot_active=np.array([a[1] for a in active_log]), saturated=np.array(flags_log, dtype=bool),
        closure_drift=np.array(drift_log))
