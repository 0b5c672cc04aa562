"""Exports: a simulated run as CSV and Parquet, a planned trajectory sampled in actuator space, a ROS 2
JointTrajectory document, and the verification's curves — each read back by an independent reader
(pandas, a YAML parser) and checked against an independent computation."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import yaml

from pmsing import load_robot
from pmsing.path import load_path

from conftest import PLANAR

pd = pytest.importorskip("pandas")
pytest.importorskip("pyarrow")


def run(*args):
    return subprocess.run([sys.executable, "-m", "pmsing", *args], capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    folder = tmp_path_factory.mktemp("exports")
    trajectory = folder / "t.json"
    result = run("plan", str(PLANAR), "--path", "thesis:2", "--method", "time-optimal", "--margin", "0.25",
                 "--out", str(trajectory), "--export", str(folder / "t.csv"), "--rate", "250")
    assert result.returncode == 0, result.stderr
    result = run("plan", str(PLANAR), "--path", "thesis:2", "--method", "time-optimal", "--margin", "0.25",
                 "--out", str(trajectory), "--export", str(folder / "t.yaml"), "--rate", "250")
    assert result.returncode == 0, result.stderr
    return folder, trajectory


@pytest.mark.parametrize("suffix", ["csv", "parquet"])
def test_run_export_matches_the_summary(planned, suffix):
    folder, trajectory = planned
    out = folder / f"run.{suffix}"
    result = run("simulate", str(PLANAR), "--path", "thesis:2", "--trajectory", str(trajectory), "--controller",
                 "modified", "--mass-scale", "1.1", "--damping", "1,3", "--out", str(out), "--json")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    table = pd.read_csv(out) if suffix == "csv" else pd.read_parquet(out)
    assert table["deviation"].max() == summary["max_deviation"]
    flags = table[[c for c in table.columns if c.startswith("saturated_")]].to_numpy().astype(bool)
    assert flags.any(axis=1).mean() == summary["saturated_fraction"]
    assert table["closure_drift"].max() == pytest.approx(summary["max_closure_drift"], rel=0, abs=0)
    assert np.all(np.diff(table["t"]) > 0) and len(table) > 100
    # The deviation column is the distance of the two position columns (an independent recomputation).
    distance = np.hypot(table["x_x"] - table["x_ref_x"], table["x_y"] - table["x_ref_y"])
    assert np.allclose(distance, table["deviation"], rtol=1e-12, atol=1e-15)


def test_trajectory_export_follows_the_inverse_kinematics(planned):
    folder, _ = planned
    table = pd.read_csv(folder / "t.csv")
    path = load_path("thesis:2")
    assert table["t"].iloc[0] == 0.0 and np.all(np.diff(table["t"]) > 0)
    for k in range(0, len(table), 7):
        s = table["s"].iloc[k]
        x = path.position(s)
        assert np.allclose([table["x_x"].iloc[k], table["x_y"].iloc[k]], x, atol=1e-12)
        legs = np.linalg.norm(x - np.array([[0.0, 0.0], [1.0, 0.0]]), axis=1)  # the leg lengths, by hand
        assert np.allclose([table["q_leg1_slide"].iloc[k], table["q_leg2_slide"].iloc[k]], legs, atol=1e-9)
    # q̇_a by hand: each leg's rate is its unit vector times the end effector's velocity r′(s) ṡ.
    for k in range(0, len(table), 11):
        s, sdot = table["s"].iloc[k], table["sdot"].iloc[k]
        x, velocity = path.position(s), path.first(s) * sdot
        for base, joint in (([0.0, 0.0], "leg1_slide"), ([1.0, 0.0], "leg2_slide")):
            unit = (x - base) / np.linalg.norm(x - base)
            assert table[f"qdot_{joint}"].iloc[k] == pytest.approx(float(unit @ velocity), abs=1e-9)


def test_ros2_yaml(planned):
    folder, _ = planned
    document = yaml.safe_load((folder / "t.yaml").read_text())
    assert document["joint_names"] == ["leg1_slide", "leg2_slide"]
    points = document["points"]
    times = [p["time_from_start"]["sec"] + 1e-9 * p["time_from_start"]["nanosec"] for p in points]
    assert all(b > a for a, b in zip(times, times[1:]))
    assert all(0 <= p["time_from_start"]["nanosec"] < 10**9 for p in points)
    robot, path = load_robot(PLANAR), load_path("thesis:2")
    table = pd.read_csv(folder / "t.csv")
    for k in range(0, len(points), 9):
        s = table["s"].iloc[k]
        assert np.allclose(points[k]["positions"], robot.active_coordinates(path.position(s)), atol=1e-9)
        assert {"positions", "velocities", "accelerations", "effort"} <= points[k].keys()
        assert len(points[k]["effort"]) == 2


def test_curves_export(tmp_path):
    out = tmp_path / "curves.csv"
    result = run("verify", str(PLANAR), "--path", "thesis:5", "--export", str(out), "--json")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    table = pd.read_csv(out, keep_default_na=False)
    uvc = table[table["curve"] == "UVC"]
    assert np.array_equal(uvc["s"].to_numpy(), np.array(report["uvc"]["s"]))
    assert np.array_equal(uvc["sdot"].to_numpy(), np.array(report["uvc"]["sdot"]))
    points = table[table["curve"] == "switching point"]
    assert len(points) == len(report["switching_points"])
    assert set(table["curve"]) >= {"UVC", "upper (a)", "upper (b)"}


def test_bad_export_names_fail_before_work(tmp_path):
    result = run("plan", str(PLANAR), "--path", "thesis:2", "--method", "trapezoid", "--out", str(tmp_path / "t.json"),
                 "--export", str(tmp_path / "t.xlsx"))
    assert result.returncode == 1 and ".csv or .parquet" in result.stderr and not (tmp_path / "t.json").exists()
    result = run("plan", str(PLANAR), "--path", "thesis:2", "--method", "trapezoid", "--out", str(tmp_path / "t.json"),
                 "--export", str(tmp_path / "t.csv"), "--rate", "0")
    assert result.returncode == 2 and "rate 0 must be" in result.stderr
