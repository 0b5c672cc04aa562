"""Figures of motions (``pmsing plot``): the quantities drawn are checked against independent
computations, and the figures have the elements a reader needs (limits, singular positions, legends)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from pmsing.path import load_path
from pmsing.path_dynamics import PathDynamics
from pmsing.trajectory import plan

from conftest import PLANAR


@pytest.fixture(scope="module")
def path2_plan(planar):
    path = load_path("thesis:2")
    return path, plan(planar, path, "time-optimal", margin=0.25, grid_points=300)


def test_planned_forces_match_the_task_space_model(planar, path2_plan):
    """forces_over_time (path coefficients a s̈ + c ṡ² + g) against the export's second path: the task
    model M ẍ + b at x = r(s), ẋ = r′ṡ, ẍ = r′s̈ + r″ṡ², solved for τ through J."""
    from pmsing.export.trajectory_export import trajectory_columns
    from pmsing.trajectory.check import forces_over_time

    path, trajectory = path2_plan
    columns = trajectory_columns(planar, path, trajectory, rate=200.0)
    s, tau, excess = forces_over_time(PathDynamics(planar, path), trajectory, columns["t"])
    assert np.allclose(s, columns["s"], atol=1e-12)
    reference = np.column_stack([columns[f"tau_{j}"] for j in planar.actuated_joints])
    scale = np.max(np.abs(reference))
    assert np.max(np.abs(tau - reference)) <= 1e-7 * scale
    assert np.all(excess <= 1e-6 * (planar.force_max - planar.force_min).min())  # the plan is feasible


def test_time_at_inverts_state_at_time(path2_plan):
    _, trajectory = path2_plan
    for t in np.linspace(0.0, trajectory.duration, 37):
        s, _, _ = trajectory.state_at_time(float(t))
        assert abs(trajectory.time_at(s) - t) <= 1e-9 * max(1.0, trajectory.duration)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_projection_onto_the_path_recovers_the_foot_of_the_normal(planar, seed):
    """A point displaced along the path's normal at r(s0) by less than the curvature radius projects
    back to s0 (analytic foot of the perpendicular), from a guess up to 2 % of the path away."""
    from pmsing.views.tracking_plots import project_onto_path

    path = load_path("thesis:2")
    rng = np.random.default_rng(seed)
    s0 = rng.uniform(path.s_start + 0.2, path.s_end - 0.2, 25)
    points = []
    for s in s0:
        r, r1 = path.position(s), path.first(s)
        normal = np.array([-r1[1], r1[0]]) / np.linalg.norm(r1)
        points.append(r + rng.uniform(-2e-3, 2e-3) * normal)
    guess = s0 + rng.uniform(-0.02, 0.02, s0.size) * (path.s_end - path.s_start)
    assert np.max(np.abs(project_onto_path(planar, path, np.array(points), guess) - s0)) < 1e-8


def test_force_figure_has_limits_and_singular_crossings(planar, path2_plan, tmp_path):
    from pmsing.views.tracking_plots import plot_forces

    path, trajectory = path2_plan
    singular = [-0.3288, 3.4704]
    fig = plot_forces(planar, path, tmp_path / "forces.png", trajectory=trajectory, singular_s=singular)
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert len(axes) == planar.n_actuators
    for j, ax in enumerate(axes):
        horizontal = [line for line in ax.get_lines() if list(line.get_xdata()) == [0, 1]]  # axhline
        levels = {round(float(line.get_ydata()[0]), 6) for line in horizontal}
        assert {round(planar.force_min[j], 6), round(planar.force_max[j], 6)} <= levels
        crossings = [line.get_xdata()[0] for line in ax.get_lines() if line.get_linestyle() == ":"]
        assert len(crossings) == 2  # both singular positions, at the times the plan reaches them
        assert np.allclose(crossings, [trajectory.time_at(v) for v in singular], atol=2 / 500)
    assert (tmp_path / "forces.png").stat().st_size > 20_000


def _plot(*args, cwd):
    return subprocess.run([sys.executable, "-m", "pmsing", "plot", *args], capture_output=True, text=True,
                          timeout=300, cwd=cwd)


def test_plot_command_draws_every_kind(tmp_path):
    traj = tmp_path / "t.json"
    made = subprocess.run([sys.executable, "-m", "pmsing", "plan", str(PLANAR), "--path", "thesis:3", "--method",
                           "time-optimal", "--margin", "0.25", "--grid", "300", "--out", str(traj)],
                          capture_output=True, text=True, timeout=300)
    assert made.returncode == 0, made.stderr
    for kind in ("forces", "tracking", "deviation"):
        out = tmp_path / f"{kind}.png"
        extra = ["--simulate"] if kind == "forces" else []
        result = _plot(kind, str(PLANAR), "--path", "thesis:3", "--trajectory", str(traj), *extra,
                       "--mass-scale", "1.1", "--out", str(out), "--json", cwd=tmp_path)
        assert result.returncode == 0, result.stderr
        summary = json.loads(result.stdout)
        assert summary["kind"] == kind and out.stat().st_size > 20_000
        assert len(summary["singular_s"]) == 2 and summary["run"]["reached_end"]
    bad = _plot("forces", str(PLANAR), "--path", "thesis:3", "--trajectory", str(traj), "--out",
                str(tmp_path / "f.gif"), cwd=tmp_path)
    assert bad.returncode == 1 and "not one of .png, .svg, .pdf" in bad.stderr and "Traceback" not in bad.stderr
    wrong_path = _plot("deviation", str(PLANAR), "--path", "thesis:2", "--trajectory", str(traj), "--out",
                       str(tmp_path / "d.png"), cwd=tmp_path)
    assert wrong_path.returncode == 1 and "Traceback" not in wrong_path.stderr


def test_deviation_figure_marks_the_maximum(planar, path2_plan, tmp_path):
    from pmsing.simulation import PlantParameters
    from pmsing.simulation.closed_loop import simulate
    from pmsing.views.tracking_plots import plot_deviation

    path, trajectory = path2_plan
    run = simulate(planar, path, trajectory, "modified", PlantParameters(1.1))
    fig = plot_deviation(planar, path, run, tmp_path / "d.png", singular_s=[-0.3288, 3.4704], lost_deviation=0.01)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any(label.startswith(f"max {run.max_deviation * 1e3:.3g} mm") for label in labels)
    assert "singular position" in labels and "lost beyond 10 mm" in labels
    assert fig.axes[0].get_yscale() == "log"
