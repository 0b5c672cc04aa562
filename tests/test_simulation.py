"""The plant and the controllers: consistency, Examples 16 and 17, the Stewart platform."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from pmsing.path import load_path
from pmsing.simulation import ClosedChainPlant, PlantParameters
from pmsing.simulation.closed_loop import simulate
from pmsing.trajectory import plan

from conftest import PLANAR, ROBOTS

EX16 = PlantParameters(1.10, 1.0, 3.0)
EX17 = PlantParameters(1.15, 3.0, 6.0)


def test_nominal_plant_holds_still_under_the_reduced_models_gravity_forces(planar):
    plant = ClosedChainPlant(planar, PlantParameters())
    x = np.array([0.5, 0.25])
    plant.reset(x, np.zeros(2))
    state = planar.dynamics(x)
    tau = np.linalg.solve(state.J, state.b)  # J τ = b at rest
    for _ in range(200):
        plant.step(tau, 1e-3)
    position, velocity = plant.measure()
    assert np.allclose(position, x, atol=1e-9) and np.allclose(velocity, 0.0, atol=1e-8)
    assert plant.max_closure_drift < 1e-9


def test_heavier_plant_sags(planar):
    plant = ClosedChainPlant(planar, PlantParameters(mass_scale=1.2))
    x = np.array([0.5, 0.25])
    plant.reset(x, np.zeros(2))
    state = planar.dynamics(x)
    for _ in range(100):
        plant.step(np.linalg.solve(state.J, state.b), 1e-3)
    position, _ = plant.measure()
    gravity_direction = np.array([2.0, -8.0]) / np.linalg.norm([2.0, -8.0])
    assert (position - x) @ gravity_direction > 1e-4


def test_damping_dissipates_as_declared_at_every_joint(planar, stewart):
    """Power of the plant's damping forces = −Σ d q̇_j² over tree joints − Σ d_c ‖ω_a − ω_b‖² over point
    closures, with the relative angular velocity from Pinocchio's frame velocities (a second path)."""
    import pinocchio as pin

    from pmsing.model.task_space import LWA

    rng = np.random.default_rng(3)
    for robot, per_joint_factor in ((planar, 0.5), (stewart, 1.0)):  # the leg pair: 2 joints in series
        plant = ClosedChainPlant(robot, PlantParameters(1.0, 1.5, 4.0))
        assert len(plant.closure_damping) == sum(c.rows == 3 for c in robot.closures) > 0
        q = robot.home_q
        v = robot.dynamics(robot.home_x, rng.standard_normal(robot.dim) * 0.3).qdot
        power = float(v @ plant.damping_force(q, v))
        data = robot.model.createData()
        pin.forwardKinematics(robot.model, data, q, v)
        expected = -float(np.sum(plant.damping * v * v))
        for c in robot.closures:
            w = (pin.getFrameVelocity(robot.model, data, c.frame_a, LWA).angular
                 - pin.getFrameVelocity(robot.model, data, c.frame_b, LWA).angular)
            expected -= 1.5 * per_joint_factor * float(w @ w)
        assert power < 0 and power == pytest.approx(expected, rel=1e-12)
        assert any(c.rows == 3 for c in robot.closures)


def test_saturation(planar):
    plant = ClosedChainPlant(planar)
    plant.reset(np.array([0.5, 0.25]), np.zeros(2))
    applied = plant.step(np.array([1e6, -1e6]), 1e-3)
    assert np.allclose(applied, [2100.0, -1800.0])


def test_example_16_modified_tracks_path_2(planar):
    path = load_path("thesis:2")
    result = simulate(planar, path, plan(planar, path, "eta", grid_points=600), "modified", EX16)
    assert result.reached_end and result.max_deviation < 2e-3, result


@pytest.mark.parametrize("number,tracks", [(2, False), (3, True)])
def test_example_16_conventional_tracks_path_3_only(planar, number, tracks):
    """Thesis Ex. 16: the conventional controller is satisfactory on path 3 only (path 5 in the experiments)."""
    path = load_path(f"thesis:{number}")
    result = simulate(planar, path, plan(planar, path, "eta", grid_points=600), "conventional", EX16)
    assert (result.reached_end and result.max_deviation < 2e-3) == tracks, result


def test_conventional_with_trapezoid_loses_path_2(planar):
    path = load_path("thesis:2")
    result = simulate(planar, path, plan(planar, path, "trapezoid"), "conventional", PlantParameters())
    assert not result.reached_end and result.final_s < 0.0  # lost before the first singular position


def test_example_17_with_margin_planned_trajectory(planar):
    path = load_path("thesis:3")
    trajectory = plan(planar, path, "time-optimal", margin=0.4, grid_points=600)
    result = simulate(planar, path, trajectory, "modified", EX17)
    assert result.reached_end and result.max_deviation < 2e-3, result


def test_stewart_through_its_singular_pose(stewart):
    path = load_path(str(ROBOTS / "paths" / "stewart_through_singularity.yaml"))
    trajectory = plan(stewart, path, "time-optimal", margin=0.5, grid_points=500)
    tracked = simulate(stewart, path, trajectory, "modified", EX16)
    assert tracked.reached_end and tracked.max_deviation < 2e-3, tracked
    assert tracked.max_closure_drift < 1e-6
    trapezoid = simulate(stewart, path, plan(stewart, path, "trapezoid", sdot_peak=4.0), "conventional", EX16)
    assert not trapezoid.reached_end and trapezoid.saturated_fraction > 0


def test_cli_simulate(tmp_path):
    out = tmp_path / "eta.json"
    subprocess.run([sys.executable, "-m", "pmsing", "plan", str(PLANAR), "--path", "thesis:5", "--method", "eta",
                    "--grid", "400", "--out", str(out)], check=True, capture_output=True, timeout=300)
    result = subprocess.run([sys.executable, "-m", "pmsing", "simulate", str(PLANAR), "--path", "thesis:5",
                             "--trajectory", str(out), "--mass-scale", "1.1",  # the default: modified
                             "--damping", "1,3", "--json"], check=True, capture_output=True, text=True, timeout=300)
    report = json.loads(result.stdout)
    assert {"reached_end", "final_s", "max_deviation", "rms_deviation", "saturated_fraction", "elapsed_s"} <= report.keys()
    assert report["reached_end"] and report["max_deviation"] < 2e-3 and report["controller"] == "modified"
    bad = subprocess.run([sys.executable, "-m", "pmsing", "simulate", str(PLANAR), "--path", "thesis:5",
                          "--trajectory", str(out), "--controller", "modified", "--damping", "1"],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode != 0 and len(bad.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("margin", [0.25, 0.36])
def test_example_18_trajectories_track_converged_in_the_control_rate(planar, margin):
    """Ex. 18 (+20 %, damping 3 and 6, path 2): trajectories planned away from the type (b) lower
    boundary curve near the singular position (margin 0.25) and in the narrow corridor just above it
    (0.36; 0.365 is no longer trackable) both reach the end within 2 mm, and the 1 kHz run's maximum
    deviation is the 4 kHz run's within 1 %: the controller's path state advances with the period's
    mean ṡ, as the held forces move the plant, so the period adds no lag of its own. (The thesis's
    trajectory 2 stalls; pmsing's did at 1 kHz only until 0.3.0.dev4, whose semi-implicit Euler step
    let the reference lead the plant by ½ s̈ dt² a step: 1.89 mm at 1 kHz against 1.57 mm at 4 kHz for
    margin 0.25, and a stall at s = −0.154 for 0.36 that was gone at 2 kHz.)"""
    path = load_path("thesis:2")
    ex18 = PlantParameters(1.20, 3.0, 6.0)
    trajectory = plan(planar, path, "time-optimal", margin=margin)
    runs = [simulate(planar, path, trajectory, "modified", ex18, rate=rate) for rate in (1000.0, 4000.0)]
    for run in runs:
        assert run.reached_end and run.max_deviation < 2e-3, run
    assert abs(runs[0].max_deviation - runs[1].max_deviation) < 0.01 * runs[1].max_deviation, runs


def test_cli_simulate_rate(tmp_path):
    """``--rate`` runs the controller at that rate: 2000 steps a simulated second instead of 1000
    (the run's own time stamps), with the same end reached; a rate out of range is a one-line error."""
    out = tmp_path / "eta.json"
    subprocess.run([sys.executable, "-m", "pmsing", "plan", str(PLANAR), "--path", "thesis:5", "--method", "eta",
                    "--grid", "400", "--out", str(out)], check=True, capture_output=True, timeout=300)
    runs = {}
    for rate in ("1000", "2000"):
        table = tmp_path / f"run{rate}.csv"
        done = subprocess.run([sys.executable, "-m", "pmsing", "simulate", str(PLANAR), "--path", "thesis:5",
                               "--trajectory", str(out), "--mass-scale", "1.1", "--rate", rate, "--json",
                               "--out", str(table)], check=True, capture_output=True, text=True, timeout=300)
        report = json.loads(done.stdout)
        assert report["reached_end"], report
        t = np.genfromtxt(table, delimiter=",", names=True)["t"]
        runs[rate] = (report, np.median(np.diff(t)))
    assert runs["1000"][1] == pytest.approx(1e-3) and runs["2000"][1] == pytest.approx(5e-4)
    bad = subprocess.run([sys.executable, "-m", "pmsing", "simulate", str(PLANAR), "--path", "thesis:5",
                          "--trajectory", str(out), "--rate", "50"], capture_output=True, text=True, timeout=120)
    assert bad.returncode != 0 and len(bad.stderr.strip().splitlines()) == 1 and "rate" in bad.stderr


def test_simulation_rate_is_bounded(planar):
    from pmsing.simulation import SimulationError

    path = load_path("thesis:5")
    trajectory = plan(planar, path, "eta", grid_points=400)
    for bad in (0.0, 50.0, float("nan"), 1e6):
        with pytest.raises(SimulationError, match="rate"):
            simulate(planar, path, trajectory, rate=bad)
