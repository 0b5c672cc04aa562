"""`pmsing inspect` through the command line, compared with the library and the thesis."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import PLANAR, ROBOTS, STEWART, STEWART_SINGULAR_X, path2

KEYS = {"x", "xdot", "M", "b", "J", "q_active", "sigma_min_J", "closure_residual"}


def inspect_json(*args: str) -> dict:
    result = subprocess.run([sys.executable, "-m", "pmsing", "inspect", *args, "--json"],
                            capture_output=True, text=True, timeout=120, check=True)
    return json.loads(result.stdout)


def fmt(values) -> str:
    return ",".join(f"{v:.12g}" for v in values)


def test_thesis_example_1_through_cli():
    r, rp, rpp = path2(1.0)
    report = inspect_json(str(PLANAR), "--x", fmt(r), "--xdot", fmt(rp * 20.0))
    assert KEYS <= report.keys()
    M = np.array(report["M"])
    assert np.max(np.abs(M - [[12.9, -0.0054], [-0.0054, 11.5]])) / np.linalg.norm(M) < 0.01
    b_c = M @ rpp * 400.0 + np.array(report["b"])
    assert np.max(np.abs(b_c - [-299.0, -253.0])) / np.linalg.norm([-299.0, -253.0]) < 0.04


@pytest.mark.parametrize("form", ["space", "equals"])
def test_negative_values_both_forms(form):
    x = "0.45,-0.1"
    args = ["--x", x] if form == "space" else [f"--x={x}"]
    report = inspect_json(str(PLANAR), *args, "--xdot", "-0.1,-0.2")
    assert report["x"] == [0.45, -0.1]
    assert report["xdot"] == [-0.1, -0.2]


@pytest.mark.parametrize("option,value,message", [
    ("--tolerance", "-1mm", "tolerance '-1mm' must be a length"),
    ("--margin", "-0.1", "margin -0.1 must be a number in [0, 1)"),
    ("--grid", "-5", "grid"),
])
def test_a_negative_value_gets_the_options_own_message(option, value, message):
    """A negative value after an option (space form) reaches the option's range check: one line, exit
    2 — not argparse's "expected one argument" with the usage."""
    args = ["plan", str(PLANAR), "--path", "thesis:2", "--method", "time-optimal", "--out", "never.json",
            option, value]
    if option == "--tolerance":
        args += ["--uncertainty", str(ROBOTS / "uncertainty" / "example17.yaml")]
    result = subprocess.run([sys.executable, "-m", "pmsing", *args], capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and "expected one argument" not in lines[0], result.stderr


def test_default_is_home_pose_at_rest():
    report = inspect_json(str(PLANAR))
    assert report["x"] == pytest.approx([0.5, 0.25])
    assert report["xdot"] == [0.0, 0.0]
    assert report["closure_residual"] < 1e-10


def cli_active(robot_path, x) -> np.ndarray:
    return np.array(inspect_json(str(robot_path), "--x", fmt(x))["q_active"])


@pytest.mark.parametrize("robot,x,rows,rtol,atol_scaled", [
    (PLANAR, [0.45, 0.12], 2, 1e-6, False),
    # Stewart: the translation rows (the pose is position + quaternion).
    (STEWART, [0.02, -0.01, 0.72, 0.0, 0.0, 0.0, 1.0], 3, 1e-5, True),
])
def test_finite_differences_of_J_through_cli(robot, x, rows, rtol, atol_scaled):
    """Rows of Jᵀ = ∂q_a/∂x by central finite differences of q_a through the CLI."""
    x = np.array(x)
    J = np.array(inspect_json(str(robot), "--x", fmt(x))["J"])
    atol = 1e-6 * np.abs(J).max() if atol_scaled else 1e-6
    h = 1e-6
    for i in range(rows):
        e = np.zeros(x.size)
        e[i] = h
        row = (cli_active(robot, x + e) - cli_active(robot, x - e)) / (2 * h)
        assert np.allclose(row, J[i], rtol=rtol, atol=atol)


def test_stewart_singular_pose_through_cli():
    report = inspect_json(str(STEWART), "--x", fmt(STEWART_SINGULAR_X))
    sv = np.linalg.svd(np.array(report["J"]), compute_uv=False)
    assert report["sigma_min_J"] == pytest.approx(sv[-1], abs=1e-12)
    assert sv[-1] < 1e-6 * sv[0]


def test_summary_output():
    result = subprocess.run([sys.executable, "-m", "pmsing", "inspect", str(PLANAR), "--x", "0.5601,0"],
                            capture_output=True, text=True, timeout=120, check=True)
    assert "force singular" in result.stdout
    assert "q_active" in result.stdout


def test_verify_json_imports_only_what_it_needs():
    """The quick CLI: verify loads neither scipy, matplotlib, meshcat nor pandas; --help not even numpy."""
    probe = ("import sys, io, contextlib\nfrom pmsing.cli.main import main\n"
             "with contextlib.redirect_stdout(io.StringIO()): main(sys.argv[1:])\n"
             "print(' '.join(sorted({m.split('.')[0] for m in sys.modules})))")
    loaded = subprocess.run([sys.executable, "-c", probe, "verify", str(PLANAR), "--path", "thesis:2", "--json"],
                            capture_output=True, text=True, timeout=120, check=True).stdout.split()
    assert "pinocchio" in loaded and not {"scipy", "matplotlib", "meshcat", "pandas", "yaml"} & set(loaded)
    bare = ("import sys, io, contextlib\nfrom pmsing.cli.main import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n    try: main(['--help'])\n    except SystemExit: pass\n"
            "print(' '.join(sorted({m.split('.')[0] for m in sys.modules})))")
    loaded = subprocess.run([sys.executable, "-c", bare], capture_output=True, text=True, timeout=60,
                            check=True).stdout.split()
    assert not {"numpy", "pinocchio", "scipy"} & set(loaded)
