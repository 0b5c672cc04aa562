"""Bad robot files and task coordinates: each error has its own type and a clear message."""

from __future__ import annotations

import pathlib
import subprocess
import sys

import numpy as np
import pytest

from pmsing.model import (
    DegreeOfFreedomError,
    RobotFileFormatError,
    RobotFileNotFoundError,
    TaskCoordinateError,
    UnknownFrameError,
    UnknownJointError,
    WorkspaceError,
    load_robot,
)

from conftest import PLANAR

CLOSURE = """<closure name="end_effector_joint" type="point" link_a="end_effector" link_b="leg2_upper"
             damping="0" joints_in_series="2"/>"""


def variant(tmp_path: pathlib.Path, old: str, new: str, name: str = "variant.urdf") -> pathlib.Path:
    text = PLANAR.read_text()
    assert old in text
    target = tmp_path / name
    target.write_text(text.replace(old, new))
    return target


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "pmsing", *args], capture_output=True, text=True, timeout=120)


def assert_one_line_error(result: subprocess.CompletedProcess, fragment: str) -> None:
    assert result.returncode != 0
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("pmsing: error:")
    assert fragment in lines[0]
    assert "Traceback" not in result.stderr


def bad_files(tmp_path: pathlib.Path) -> dict[str, tuple[pathlib.Path, type, str]]:
    noblock = tmp_path / "noblock.urdf"
    noblock.write_text(PLANAR.read_text().replace("<pmsing version", "<other version").replace("</pmsing>", "</other>"))
    secret = tmp_path / "secret.txt"
    secret.write_text("TOP-SECRET-CONTENT")
    xxe = tmp_path / "xxe.urdf"
    xxe.write_text(
        f'<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY leak SYSTEM "file://{secret}">]>\n'
        + PLANAR.read_text().split("?>", 1)[1].replace('<robot name="planar_2rpr">', '<robot name="&leak;">')
    )
    malformed = tmp_path / "malformed.urdf"
    malformed.write_text(PLANAR.read_text()[:-40])
    return {
        "missing": (tmp_path / "nope.urdf", RobotFileNotFoundError, "no such robot file"),
        "malformed": (malformed, RobotFileFormatError, "malformed XML"),
        "xxe": (xxe, RobotFileFormatError, "unsafe XML"),
        "unknown_link": (
            variant(tmp_path, 'link_b="leg2_upper"', 'link_b="leg3_upper"', "unknown_link.urdf"),
            UnknownFrameError, "leg3_upper",
        ),
        "unknown_joint": (
            variant(tmp_path, '<actuator joint="leg2_slide"', '<actuator joint="leg2_telescope"', "unknown_joint.urdf"),
            UnknownJointError, "leg2_telescope",
        ),
        "fixed_joint_actuated": (
            variant(tmp_path, '<actuator joint="leg2_slide"', '<actuator joint="leg1_tip"', "fixed_joint.urdf"),
            UnknownJointError, "leg1_tip",
        ),
        "dof_mismatch": (
            variant(tmp_path, CLOSURE, CLOSURE.replace('type="point"', 'type="frame"').replace(
                ' damping="0" joints_in_series="2"', ""), "dof.urdf"),
            DegreeOfFreedomError, "independent closure rows",
        ),
        "no_closure": (variant(tmp_path, CLOSURE, "", "no_closure.urdf"), DegreeOfFreedomError, "task has 2 coordinates"),
        "frame_closure_damping": (
            variant(tmp_path, CLOSURE, CLOSURE.replace('type="point"', 'type="frame"'), "frame_damping.urdf"),
            RobotFileFormatError, "point and revolute closures",
        ),
        "negative_closure_damping": (
            variant(tmp_path, 'damping="0" joints_in_series', 'damping="-1" joints_in_series', "negative_damping.urdf"),
            RobotFileFormatError, "must not be negative",
        ),
        "fractional_joints_in_series": (
            variant(tmp_path, 'joints_in_series="2"', 'joints_in_series="1.5"', "series.urdf"),
            RobotFileFormatError, "joints_in_series",
        ),
        "asymmetric_limits_reversed": (
            variant(tmp_path, 'joint="leg1_slide" min="-1800" max="2100"', 'joint="leg1_slide" min="2100" max="-1800"',
                    "limits.urdf"),
            RobotFileFormatError, "must be below",
        ),
        "no_pmsing_block": (noblock, RobotFileFormatError, "exactly one <pmsing>"),
    }


@pytest.mark.parametrize(
    "case",
    ["missing", "malformed", "xxe", "unknown_link", "unknown_joint", "fixed_joint_actuated", "dof_mismatch",
     "no_closure", "frame_closure_damping", "negative_closure_damping", "fractional_joints_in_series",
     "asymmetric_limits_reversed", "no_pmsing_block"],
)
def test_bad_robot_file(tmp_path, case):
    path, error, fragment = bad_files(tmp_path)[case]
    with pytest.raises(error, match=fragment):
        load_robot(path)
    result = run_cli("inspect", str(path))
    assert_one_line_error(result, fragment)
    assert "TOP-SECRET-CONTENT" not in result.stdout + result.stderr


def test_pose_outside_workspace(planar):
    with pytest.raises(WorkspaceError, match="outside its limits"):
        planar.dynamics([0.5, 0.9])  # legs would need 1.03 m, stroke is 0.7 m
    with pytest.raises(WorkspaceError):
        planar.dynamics([5.0, 5.0], q_seed=planar.home_q)
    assert_one_line_error(run_cli("inspect", str(PLANAR), "--x", "0.5,0.9"), "outside")
    # A leading minus in the space form is read as a value, not as an option.
    assert_one_line_error(run_cli("inspect", str(PLANAR), "--x", "-0.05,0.4"), "outside")


@pytest.mark.parametrize(
    "option,value,fragment",
    [("--x", "0.5", "expected 2 numbers"), ("--x", "a,b", "not a comma-separated list"), ("--x", "nan,0.2", "non-finite"),
     ("--xdot", "1,2,3", "expected 2 numbers")],
)
def test_malformed_task_arguments(option, value, fragment):
    assert_one_line_error(run_cli("inspect", str(PLANAR), f"{option}={value}"), fragment)


def test_task_parse_errors(planar, stewart):
    with pytest.raises(TaskCoordinateError):
        planar.task.parse([0.1, 0.2, 0.3])
    with pytest.raises(TaskCoordinateError, match="quaternion"):
        stewart.task.parse([0, 0, 0.7, 0, 0, 0, 2.0])
    x = stewart.task.parse([0, 0, 0.7, 0, 0, 0.38268, 0.92388])
    assert np.linalg.norm(x[3:]) == pytest.approx(1.0)


FIVE_BAR = """<?xml version="1.0"?>
<robot name="fivebar">
  <link name="base"/>
""" + "".join(f"""  <link name="{n}"><inertial><origin xyz="0.15 0 0"/><mass value="1"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.008"/></inertial></link>
""" for n in ("l1", "l2", "m1", "m2")) + """  <link name="ee"/>
  <joint name="a1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="50" velocity="10"/></joint>
  <joint name="a2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.3 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="50" velocity="10"/></joint>
  <joint name="b1" type="revolute"><parent link="base"/><child link="m1"/><origin xyz="0.2 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="50" velocity="10"/></joint>
  <joint name="b2" type="revolute"><parent link="m1"/><child link="m2"/><origin xyz="0.3 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="50" velocity="10"/></joint>
  <joint name="ee_fixed" type="fixed"><parent link="l2"/><child link="ee"/><origin xyz="0.3 0 0"/></joint>
  <pmsing version="1">
    <task frame="ee" type="translation" axes="x y"/>
    <closure name="tip" type="point" link_a="ee" link_b="m2" xyz_b="0.3 0 0"/>
    <actuator joint="a1" min="-40" max="40"/>
    <actuator joint="b1" min="-40" max="40"/>
    <home x="0.1 0.35"/>
  </pmsing>
</robot>
"""


def test_five_bar_without_seeds_loads(tmp_path):
    """Every link along +x at the zero configuration: the closure loses rank there (1 row instead of
    2), which is the seed's degeneracy, not the mechanism's. It loads without <seed> values, the same
    way twice, and Jᵀ equals ∂q_a/∂x by central differences of the inverse kinematics."""
    target = tmp_path / "fivebar.urdf"
    target.write_text(FIVE_BAR)
    robot = load_robot(target)
    again = load_robot(target)
    assert np.array_equal(robot.independent_rows, again.independent_rows)
    x = np.array([0.12, 0.33])
    state = robot.dynamics(x)
    h = 1e-4  # truncation ~h² = 1e-8; the IK's residual tolerance divided by h stays below 1e-7
    numeric = np.column_stack([(robot.active_coordinates(x + h * e) - robot.active_coordinates(x - h * e)) / (2 * h)
                               for e in np.eye(2)])
    assert np.allclose(state.J.T, numeric, rtol=1e-6, atol=1e-7)
