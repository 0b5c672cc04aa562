"""`pmsing demo`, `pmsing view` and `pmsing animate` from the command line."""

from __future__ import annotations

import json
import subprocess
import sys

from conftest import PLANAR, ROBOTS


def run(*args, timeout=180):
    return subprocess.run([sys.executable, "-m", "pmsing", *args], capture_output=True, text=True, timeout=timeout)


def test_demo_writes_plot_and_animation(tmp_path):
    result = run("demo", "--out", str(tmp_path / "demo"), "--json")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout[result.stdout.index("{"):])
    assert summary["trackable"] and summary["reached_end"] and summary["max_deviation"] < 2e-3
    assert summary["elapsed_s"] < 60
    for key in ("phase_plane_png", "animation_html", "trajectory_json"):
        assert (tmp_path / "demo").joinpath(summary[key].rsplit("/", 1)[-1]).stat().st_size > 10_000


def test_view_serves_and_prints_url():
    result = run("view", str(PLANAR), "--seconds", "0.5")
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("meshcat: http://127.0.0.1:")


def test_animate_stewart_simulated(tmp_path):
    traj = tmp_path / "t.json"
    spec = str(ROBOTS / "paths" / "stewart_through_singularity.yaml")
    stewart = str(ROBOTS / "stewart_platform.urdf")
    assert run("plan", stewart, "--path", spec, "--method", "time-optimal", "--margin", "0.5", "--grid", "300",
               "--out", str(traj)).returncode == 0
    html = tmp_path / "stewart.html"
    result = run("animate", stewart, "--path", spec, "--trajectory", str(traj), "--simulate", "--mass-scale", "1.1",
                 "--html", str(html), "--json")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["frames"] > 10 and html.stat().st_size > 100_000
