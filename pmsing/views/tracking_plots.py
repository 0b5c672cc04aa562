"""Figures of motions over time: actuator forces against their limits (the thesis's Fig. 2.38), the
simulated (s, ṡ) over the phase plane, and the deviation ‖x − r‖ along the path.

Inputs are a planned trajectory (its feed-forward forces) and/or a simulation run
(:class:`~pmsing.simulation.closed_loop.SimulationResult`); singular positions are drawn where the
motion crosses them, so the reader sees what happens there.
"""

from __future__ import annotations

import os
from typing import Optional, Sequence

import numpy as np

from ..model import ClosedChainRobot
from ..path.base import Path
from ..path_dynamics import PathDynamics
from ..trajectory.profile import PhaseTrajectory
from .figure_file import new_figure, save_figure

#: Samples per second of a plan's force curves (at most MAX_FORCE_SAMPLES samples in all).
FORCE_PLOT_RATE = 500.0
MAX_FORCE_SAMPLES = 4000
#: Newton steps and the search window (fraction of the path) of the projection of x onto the path.
PROJECTION_STEPS = 8
PROJECTION_WINDOW = 0.05

#: The tracking figure clips its ṡ axis at CLIP_HEADROOM × the motion's top speed when the UVC rises
#: above AUTO_CLIP_RATIO × that speed (near singular poses it spikes to hundreds of 1/s).
AUTO_CLIP_RATIO = 4.0
CLIP_HEADROOM = 3.0

_PLAN_COLOUR, _RUN_COLOUR, _LIMIT_COLOUR, _SINGULAR_COLOUR = "#444444", "#1f77b4", "#cc0000", "#888888"


def _crossing_times(times: np.ndarray, s: np.ndarray, singular_s: Sequence[float]) -> list[float]:
    """Times at which s(t) passes each singular position (linear interpolation between samples)."""
    out = []
    for value in singular_s:
        k = np.flatnonzero((s[:-1] - value) * (s[1:] - value) <= 0)
        if k.size:
            i = int(k[0])
            ds = s[i + 1] - s[i]
            fraction = 0.0 if ds == 0 else (value - s[i]) / ds
            out.append(float(times[i] + fraction * (times[i + 1] - times[i])))
    return out


def plot_forces(robot: ClosedChainRobot, path: Path, filename: Optional[str | os.PathLike[str]] = None,
                trajectory: Optional[PhaseTrajectory] = None, run=None, singular_s: Sequence[float] = (),
                title: Optional[str] = None):
    """Actuator forces over time, one panel per actuator, with the limits as red lines (Fig. 2.38).

    ``trajectory``: its feed-forward forces (2.5), sampled at FORCE_PLOT_RATE; ``run``: the forces the
    simulated controller applied, with the steps at a limit marked. Singular positions are dotted
    verticals at the times the motion crosses them. Save to ``filename`` (.png, .svg, .pdf) if given.
    """
    if trajectory is None and run is None:
        raise ValueError("plot_forces needs a trajectory, a run, or both")
    m = robot.n_actuators
    columns = 1 if m <= 3 else 2
    rows = int(np.ceil(m / columns))
    fig = new_figure(filename, (10, 1.9 * rows + 1.4))
    axes = np.atleast_1d(fig.subplots(rows, columns, sharex=True, squeeze=False)).ravel()
    crossings: list[float] = []
    planned = None
    if trajectory is not None:
        count = int(min(MAX_FORCE_SAMPLES, max(2.0, trajectory.duration * FORCE_PLOT_RATE + 1)))
        times = np.linspace(0.0, trajectory.duration, count)
        s, tau, _ = _planned(robot, path, trajectory, times)
        planned = (times, tau)
        crossings = _crossing_times(times, s, singular_s)
    if run is not None and not crossings:
        crossings = _crossing_times(run.time, run.s, singular_s)
    for j, ax in enumerate(axes):
        if j >= m:
            ax.set_visible(False)
            continue
        joint, unit = robot.actuated_joints[j], robot.actuator_unit(robot.actuated_joints[j])
        if planned is not None:
            ax.plot(planned[0], planned[1][:, j], color=_PLAN_COLOUR, lw=1.4, ls="--" if run is not None else "-",
                    label="planned (feed-forward)")
        if run is not None:
            ax.plot(run.time, run.tau[:, j], color=_RUN_COLOUR, lw=1.2, label="simulated (applied)")
            if run.saturated.size:
                hits = run.saturated[:, j]
                if np.any(hits):
                    ax.plot(run.time[hits], run.tau[hits, j], "o", ms=2.5, color="#ff7f0e", label="at a limit")
        for value, label in ((robot.force_min[j], "limits"), (robot.force_max[j], None)):
            ax.axhline(value, color=_LIMIT_COLOUR, lw=1.2, label=label)
        for k, tc in enumerate(crossings):
            ax.axvline(tc, color=_SINGULAR_COLOUR, ls=":", lw=1.0, label="singular position" if k == 0 else None)
        span = robot.force_max[j] - robot.force_min[j]
        ax.set_ylim(robot.force_min[j] - 0.12 * span, robot.force_max[j] + 0.12 * span)
        ax.set_ylabel(f"{joint}\n({unit})", fontsize=8)
        ax.grid(alpha=0.25)
    for ax in axes[-columns:]:
        ax.set_xlabel("t (s)")
    handles, labels = axes[0].get_legend_handles_labels()
    for ax in axes[1:m]:  # "at a limit" may appear on another actuator only
        for h, label in zip(*ax.get_legend_handles_labels()):
            if label not in labels:
                handles.append(h)
                labels.append(label)
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    what = " and ".join(w for w, given in (("planned", trajectory is not None), ("simulated", run is not None)) if given)
    fig.suptitle(title or f"actuator forces, {what} — {os.path.basename(str(path.name))} on {robot.name}", fontsize=10)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    save_figure(fig, filename)
    return fig


def _planned(robot: ClosedChainRobot, path: Path, trajectory: PhaseTrajectory, times: np.ndarray):
    from ..trajectory.check import forces_over_time

    return forces_over_time(PathDynamics(robot, path), trajectory, times)


def project_onto_path(robot: ClosedChainRobot, path: Path, x: np.ndarray, s_guess: np.ndarray) -> np.ndarray:
    """The path parameter of the path pose nearest to each measured pose, found from ``s_guess`` (the
    reference the controller tracked at that instant) by Gauss–Newton on ½‖x ⊖ r(s)‖² in the task's
    tangent coordinates (m, and rad weighted as m for SE(3) poses): Δs = r′·e / ‖r′‖², each step
    limited to PROJECTION_WINDOW of the path. A stationary point of the path (r′ = 0) keeps the guess."""
    lo, hi = path.s_start, path.s_end
    window = PROJECTION_WINDOW * (hi - lo)
    out = np.empty(len(s_guess))
    for i, (pose, guess) in enumerate(zip(np.asarray(x, dtype=float), np.asarray(s_guess, dtype=float))):
        s = float(guess)
        for _ in range(PROJECTION_STEPS):
            r, r1, _ = path.derivatives(s)
            error = robot.task.difference(r, pose)  # x ⊖ r(s), the tangent from the path to the pose
            speed2 = float(np.dot(r1, r1))
            if not speed2 > 1e-24:
                break
            step = float(np.clip(np.dot(r1, error) / speed2, -window, window))
            s_next = min(hi, max(lo, s + step))
            if abs(s_next - s) <= 1e-12 * (hi - lo):
                s = s_next
                break
            s = s_next
        out[i] = s
    return out


def plot_tracking_phase(verification, run, filename: Optional[str | os.PathLike[str]] = None,
                        trajectory: Optional[PhaseTrajectory] = None, ylim: Optional[float] = None,
                        title: Optional[str] = None):
    """The simulated motion in the phase plane: the verification's UVC, LVC, boundary curves and
    singular positions, the planned trajectory, and the simulated (s, ṡ) — s of the path point nearest
    to the measured end effector (:func:`project_onto_path`), ṡ its time derivative."""
    from .phase_plane_plot import draw_phase_plane

    plane = verification.plane
    robot, path = plane.dynamics.robot, plane.dynamics.path
    s = project_onto_path(robot, path, run.x, run.s)
    sdot = np.gradient(s, run.time) if s.size > 1 else np.zeros_like(s)
    if ylim is None:  # a UVC spiking near a singular pose would squash the motion: clip the view
        motion_top = max(float(np.nanmax(sdot)) if sdot.size else 0.0,
                         float(np.max(trajectory.sdot)) if trajectory is not None else 0.0)
        finite = plane.uvc[np.isfinite(plane.uvc) & ~plane.capped()]
        if motion_top > 0 and finite.size and float(finite.max()) > AUTO_CLIP_RATIO * motion_top:
            ylim = float(np.ceil(CLIP_HEADROOM * motion_top))
    fig = new_figure(filename, (10, 6.0))
    ax = fig.add_subplot()
    top = draw_phase_plane(ax, verification, trajectories=[("planned", trajectory)] if trajectory is not None else (),
                           ylim=ylim, title=title)
    ax.plot(s, sdot, color="#e7298a", lw=1.6, zorder=7,
            label=f"simulated, {run.controller} controller ({run.reason})")
    if ylim is None:
        ax.set_ylim(0, max(top, 1.05 * float(np.nanmax(sdot)) if sdot.size else top))
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.11), fontsize=7, ncol=4, frameon=False)
    fig.tight_layout()
    save_figure(fig, filename)
    return fig


def plot_deviation(robot: ClosedChainRobot, path: Path, run, filename: Optional[str | os.PathLike[str]] = None,
                   singular_s: Sequence[float] = (), lost_deviation: Optional[float] = None,
                   title: Optional[str] = None):
    """‖x − r(s)‖ in mm over the controller's s (log scale), singular positions dotted; for SE(3)
    tasks the position part. ``lost_deviation`` (m) draws the threshold beyond which a run is lost."""
    fig = new_figure(filename, (10, 4.2))
    ax = fig.add_subplot()
    deviation_mm = np.maximum(np.asarray(run.deviation, dtype=float) * 1e3, 1e-6)
    ax.semilogy(run.s, deviation_mm, color=_RUN_COLOUR, lw=1.3, label=f"{run.controller} controller")
    k_max = int(np.argmax(deviation_mm))
    ax.plot(run.s[k_max], deviation_mm[k_max], "v", color="#d62728", ms=7,
            label=f"max {deviation_mm[k_max]:.3g} mm at s = {run.s[k_max]:.4g}")
    for k, value in enumerate(singular_s):
        ax.axvline(value, color=_SINGULAR_COLOUR, ls=":", lw=1.0, label="singular position" if k == 0 else None)
    # The run starts on the path (deviation 0): the view starts a decade below the typical deviation.
    typical = float(np.percentile(deviation_mm, 5))
    top = max(float(deviation_mm.max()), (lost_deviation or 0.0) * 1e3)
    ax.set_ylim(10.0 ** np.floor(np.log10(max(typical, 1e-5)) - 1.0), 2.0 * top)
    if lost_deviation is not None:
        ax.axhline(lost_deviation * 1e3, color=_LIMIT_COLOUR, lw=1.0, ls="--",
                   label=f"lost beyond {lost_deviation * 1e3:g} mm")
    span = path.s_end - path.s_start
    ax.set_xlim(path.s_start - 0.01 * span, path.s_end + 0.01 * span)
    ax.set_xlabel("s of the reference point r(s) the controller tracks")
    ax.set_ylabel("‖x − r(s)‖ (mm)")
    ax.grid(alpha=0.25, which="both")
    ax.set_title(title or f"deviation from the path — {os.path.basename(str(path.name))} on {robot.name}: "
                          f"{run.reason}", fontsize=10)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), fontsize=8, ncol=4, frameon=False)
    fig.tight_layout()
    save_figure(fig, filename)
    return fig
