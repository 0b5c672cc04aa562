"""Robots from other sources: MJCF files, Pinocchio models, revolute loop closures, planar-pose tasks.

The same machine described twice (pmsing URDF and MJCF; a robot file and the Pinocchio model built
from it) must give the same model; closures and tasks are checked by finite differences."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest

from pmsing import load_robot
from pmsing.model import ClosedChainRobot, DegreeOfFreedomError, RobotFileFormatError
from pmsing.model.robot_file import ClosureDeclaration

from conftest import PLANAR, ROBOTS, STEWART

FIVE_BAR_URDF, FIVE_BAR_MJCF = ROBOTS / "five_bar.urdf", ROBOTS / "five_bar.xml"
FIVE_BAR_PATH = ROBOTS / "paths" / "five_bar_through_singularity.yaml"
FIVE_BAR_SINGULAR_X = np.array([0.1, 0.15])  # distal links collinear (documented in five_bar.urdf)


def _same_model(a: ClosedChainRobot, b: ClosedChainRobot, states) -> float:
    worst = 0.0
    for x, xdot in states:
        da, db = a.dynamics(x, xdot), b.dynamics(x, xdot)
        for field in ("M", "b", "J", "q_active"):
            A, B = np.asarray(getattr(da, field)), np.asarray(getattr(db, field))
            worst = max(worst, float(np.max(np.abs(A - B)) / max(np.max(np.abs(A)), 1e-300)))
    return worst


@pytest.fixture(scope="module")
def five_bars():
    return load_robot(FIVE_BAR_URDF), load_robot(FIVE_BAR_MJCF, task="ee:x,y")


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_five_bar_urdf_and_mjcf_are_the_same_machine(five_bars, seed):
    urdf, mjcf = five_bars
    rng = np.random.default_rng(seed)
    states = [(np.array([0.1, 0.26]) + rng.uniform(-0.06, 0.06, 2), rng.normal(size=2)) for _ in range(20)]
    assert _same_model(urdf, mjcf, states) < 1e-9
    assert mjcf.force_min.tolist() == [-15, -15] and mjcf.force_max.tolist() == [15, 15]  # gear × ctrlrange
    assert np.allclose(mjcf.model.gravity.linear, [0, -9.81, 0])  # <option gravity>, which Pinocchio ignores


def test_five_bar_verdict_is_the_same_in_both_formats(five_bars):
    from pmsing.analysis import verify_path
    from pmsing.path import load_path

    path = load_path(str(FIVE_BAR_PATH))
    results = [verify_path(robot, path, grid_points=400) for robot in five_bars]
    assert all(r.trackable for r in results)
    assert np.allclose(results[0].singular_s, [5 / 7], atol=1e-6)
    assert np.allclose(results[0].singular_s, results[1].singular_s, atol=1e-9)


def test_five_bar_singular_pose_and_jacobian_by_finite_differences(five_bars):
    _, robot = five_bars
    state = robot.dynamics(FIVE_BAR_SINGULAR_X, [0.0, 0.0])
    sigma = np.linalg.svd(state.J, compute_uv=False)
    assert sigma.min() / sigma.max() < 1e-8
    x = np.array([0.12, 0.24])
    J = robot.dynamics(x, [0.0, 0.0]).J
    h = 1e-5  # central differences: truncation ~h² ≈ 1e-9 here; the IK's own accuracy limits smaller steps
    columns = [(robot.active_coordinates(x + h * e) - robot.active_coordinates(x - h * e)) / (2 * h) for e in np.eye(2)]
    assert np.max(np.abs(J.T - np.array(columns).T)) < 1e-7 * np.max(np.abs(J))  # Jᵀ = ∂q_a/∂x


@pytest.mark.parametrize("robot_file", [PLANAR, STEWART])
def test_from_pinocchio_equals_the_robot_file(robot_file):
    """The tree built by Pinocchio from the robot file, its closures as RigidConstraintModels, the same
    actuators, limits and task: the same M, b, J, q_a, exactly."""
    robot = load_robot(robot_file)
    declarations = robot.robot_file.declarations
    model = pin.buildModelFromXML(robot.robot_file.urdf_text)
    constraints = [c.rigid_constraint_models(robot.model)[0] for c in robot.closures]
    task = declarations.task
    spec = f"{task.frame}:{','.join(task.axes)}" if task.type == "translation" else f"{task.frame}:{task.type}"
    other = ClosedChainRobot.from_pinocchio(
        model, constraints, robot.actuated_joints, {a.joint: (a.force_min, a.force_max) for a in declarations.actuators},
        spec, gravity=declarations.gravity, home_x=robot.home_x, home_seed=declarations.home_seed)
    rng = np.random.default_rng(3)
    states = []
    for _ in range(10):
        dx = rng.uniform(-0.01, 0.01, robot.task.dim)
        states.append((robot.task.integrate(robot.home_x, dx), rng.normal(size=robot.task.dim) * 0.1))
    assert _same_model(robot, other, states) == 0.0


def test_from_pinocchio_refuses_what_a_file_would():
    model = pin.buildModelFromXML(load_robot(PLANAR).robot_file.urdf_text)
    bad = pin.Model(model)
    bad.inertias[1] = pin.Inertia(-1.0, np.zeros(3), np.eye(3))
    with pytest.raises(RobotFileFormatError, match="mass"):
        ClosedChainRobot.from_pinocchio(bad, [], ["leg1_slide"], {"leg1_slide": (-1, 1)}, "end_effector:x,y")
    with pytest.raises(RobotFileFormatError, match="min < max"):
        ClosedChainRobot.from_pinocchio(model, [], ["leg1_slide"], {"leg1_slide": (1, -1)}, "end_effector:x,y")
    with pytest.raises(RobotFileFormatError, match="AXES"):
        ClosedChainRobot.from_pinocchio(model, [], ["leg1_slide"], {"leg1_slide": (-1, 1)}, "end_effector:q")


def _four_bar(closure_type: str) -> ClosedChainRobot:
    """A four-bar whose coupler hangs on a spherical joint: only a hinge at C (a revolute closure)
    leaves the planar four-bar's one degree of freedom. Ground AD = 0.3, crank AB = 0.1, coupler
    BC = 0.3, rocker DC = 0.2 (m); the crank is actuated."""
    model = pin.Model()
    model.name = "spatial_four_bar"
    crank = np.deg2rad(60.0)  # at q = 0 the crank points at 60°: a generic (non-singular) assembly
    B, D = 0.1 * np.array([np.cos(crank), np.sin(crank), 0.0]), np.array([0.3, 0.0, 0.0])
    # C with |C − B| = 0.3 and |C − D| = 0.2, above the ground line (intersection of two circles).
    base = np.linalg.norm(D - B)
    along = (0.3 ** 2 - 0.2 ** 2 + base ** 2) / (2 * base)
    unit = (D - B) / base
    C = B + along * unit + np.sqrt(0.3 ** 2 - along ** 2) * np.array([-unit[1], unit[0], 0.0])

    def rod(vector, mass):
        length = np.linalg.norm(vector)
        return pin.Inertia(mass, 0.5 * vector, np.eye(3) * mass * length ** 2 / 12 + 1e-6 * np.eye(3))

    a = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "A")
    model.appendBodyToJoint(a, rod(B, 0.3), pin.SE3.Identity())  # the crank rod, from A to B
    b = model.addJoint(a, pin.JointModelSpherical(), pin.SE3(np.eye(3), B), "B")
    model.appendBodyToJoint(b, rod(C - B, 0.4), pin.SE3.Identity())
    d = model.addJoint(0, pin.JointModelRZ(), pin.SE3(np.eye(3), D), "D")
    model.appendBodyToJoint(d, rod(C - D, 0.3), pin.SE3.Identity())
    model.addFrame(pin.Frame("coupler_C", b, model.getFrameId("B"), pin.SE3(np.eye(3), C - B), pin.FrameType.OP_FRAME))
    model.addFrame(pin.Frame("rocker_C", d, model.getFrameId("D"), pin.SE3(np.eye(3), C - D), pin.FrameType.OP_FRAME))
    closure = ClosureDeclaration(name="hinge_C", type=closure_type, link_a="coupler_C", link_b="rocker_C")
    return ClosedChainRobot.from_pinocchio(model, [closure], ["A"], {"A": (-5.0, 5.0)}, "rocker_C:y",
                                           gravity=[0.0, -9.81, 0.0])


def test_revolute_closure_closes_the_spatial_four_bar():
    robot = _four_bar("revolute")
    assert robot.model.nv == 5 and len(robot.independent_rows) == 4  # 5 − 4 = 1 = mobility
    with pytest.raises(DegreeOfFreedomError):
        _four_bar("point")  # the coupler could spin about BC: 5 − 3 = 2 degrees of freedom
    with pytest.raises(DegreeOfFreedomError):
        _four_bar("frame")  # the hinge locked: no motion left


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_revolute_closure_jacobian_and_drift_by_finite_differences(seed):
    robot = _four_bar("revolute")
    closure, model = robot.closures[0], robot.model
    data = model.createData()
    rng = np.random.default_rng(seed)
    q = pin.integrate(model, robot.home_q, rng.normal(size=model.nv) * 0.3)  # off the constraint manifold too
    v = rng.normal(size=model.nv)

    def residual(qq):
        pin.framesForwardKinematics(model, data, qq)
        return closure.residual(data)

    def jacobian(qq):
        pin.computeJointJacobians(model, data, qq)
        pin.updateFramePlacements(model, data)
        return closure.jacobian(model, data)

    h = 1e-6
    numeric = np.array([(residual(pin.integrate(model, q, h * e)) - residual(pin.integrate(model, q, -h * e))) / (2 * h)
                        for e in np.eye(model.nv)]).T
    assert np.allclose(jacobian(q), numeric, atol=1e-7)
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    pin.updateFramePlacements(model, data)
    drift = closure.drift(model, data)
    numeric_drift = (jacobian(pin.integrate(model, q, h * v)) - jacobian(pin.integrate(model, q, -h * v))) @ v / (2 * h)
    assert np.allclose(drift, numeric_drift, atol=1e-6)


def test_se2_task_jacobian_by_finite_differences():
    from pmsing.model.task_space import SE2Task

    robot = _four_bar("revolute")
    model = robot.model
    task = SE2Task(model.getFrameId("coupler_C"), "coupler_C")
    data = model.createData()
    q = pin.integrate(model, robot.home_q, np.random.default_rng(4).normal(size=model.nv) * 0.2)
    q[model.joints[model.getJointId("B")].idx_q:][:4] = [0, 0, np.sin(0.1), np.cos(0.1)]  # a 0.2 rad turn about z only
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    J = task.jacobian(model, data)
    x0 = task.coordinates(data, q)
    h = 1e-6
    columns = []
    for e in np.eye(model.nv):
        pin.framesForwardKinematics(model, data, pin.integrate(model, q, h * e))
        plus = task.coordinates(data, q)
        pin.framesForwardKinematics(model, data, pin.integrate(model, q, -h * e))
        minus = task.coordinates(data, q)
        columns.append(task.difference(minus, plus) / (2 * h))
    assert np.allclose(J, np.array(columns).T, atol=1e-7)
    crank = q[model.joints[model.getJointId("A")].idx_q]
    assert abs(x0[2] - (crank + 0.2)) < 1e-12  # θ = crank angle + the coupler's own turn


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "pmsing", *args], capture_output=True, text=True, timeout=120)


def test_mjcf_command_line_and_bad_input(tmp_path):
    ok = _cli("verify", str(FIVE_BAR_MJCF), "--task", "ee:x,y", "--path", str(FIVE_BAR_PATH), "--grid", "300", "--json")
    assert ok.returncode == 0, ok.stderr
    cases = {
        "no task": (["verify", str(FIVE_BAR_MJCF), "--path", str(FIVE_BAR_PATH)], "give --task"),
        "unknown task frame": (["verify", str(FIVE_BAR_MJCF), "--task", "nope:x,y", "--path", str(FIVE_BAR_PATH)],
                               "'nope'"),
    }
    text = FIVE_BAR_MJCF.read_text()
    variants = {
        "motor on a missing joint": (text.replace('<motor name="m2" joint="a2"', '<motor name="m2" joint="a9"'), "'a9'"),
        "servo actuator": (text.replace('<motor name="m2" joint="a2" gear="1"/>', '<position name="m2" joint="a2"/>'),
                           "servo"),
        "motor without limits": (text.replace('<motor ctrlrange="-15 15" ctrllimited="true"/>', ''), "--actuator"),
        "include": (text.replace("<worldbody>", '<include file="/etc/passwd"/><worldbody>'), "<include>"),
        "mesh outside": (text.replace("<worldbody>", '<asset><mesh name="m" file="../../x.stl"/></asset><worldbody>'),
                         "outside"),
        "tendon equality": (text.replace("</equality>", '<joint joint1="a1" joint2="a2"/></equality>'), "connect, weld"),
        "missing body": (text.replace('body2="distal2"', 'body2="nothing"'), "'nothing'"),
    }
    for name, (body, expected) in variants.items():
        path = tmp_path / f"{name.replace(' ', '_')}.xml"
        path.write_text(body)
        cases[name] = (["verify", str(path), "--task", "ee:x,y", "--path", str(FIVE_BAR_PATH)], expected)
    for name, (args, expected) in cases.items():
        result = _cli(*args)
        assert result.returncode == 1, (name, result.stderr)
        assert expected in result.stderr and "Traceback" not in result.stderr, (name, result.stderr)
        assert len(result.stderr.strip().splitlines()) == 1, (name, result.stderr)
    fixed = _cli("verify", str(tmp_path / "motor_without_limits.xml"), "--task", "ee:x,y", "--actuator", "a1=-15:15",
                 "--actuator", "a2=-15:15", "--path", str(FIVE_BAR_PATH), "--grid", "300", "--json")
    assert fixed.returncode == 0, fixed.stderr


def test_five_bar_spec_and_gepetto_layout_are_the_same_machine(five_bars):
    urdf, _ = five_bars
    spec = load_robot(ROBOTS / "five_bar_spec.yaml")
    gepetto = load_robot(ROBOTS / "five_bar_gepetto", task="ee:x,y")
    assert gepetto.robot_file.notices and "URDF effort" in gepetto.robot_file.notices[0]
    assert gepetto.force_max.tolist() == [15.0, 15.0]
    rng = np.random.default_rng(5)
    states = [(np.array([0.1, 0.26]) + rng.uniform(-0.06, 0.06, 2), rng.normal(size=2)) for _ in range(20)]
    assert _same_model(urdf, spec, states) < 1e-12
    # The Gepetto collection's gravity is −9.81 along z, across this robot's plane: only b's gravity part differs.
    for x, xdot in states:
        a, b = urdf.dynamics(x, xdot), gepetto.dynamics(x, xdot)
        for field in ("M", "J", "q_active", "b_velocity"):
            A, B = getattr(a, field), getattr(b, field)
            assert np.max(np.abs(A - B)) <= 1e-12 * max(np.max(np.abs(A)), 1.0), field
        assert np.max(np.abs(b.b_gravity)) < 1e-12


def test_spec_and_layout_bad_input(tmp_path):
    import shutil

    layout = tmp_path / "layout"
    shutil.copytree(ROBOTS / "five_bar_gepetto", layout)
    (layout / "robot.yaml").write_text("closed_loop: [['closedloop3D_A', 'nowhere']]\ntype: ['3d']\nname_mot: ['a1', 'a2']\n")
    with pytest.raises(RobotFileFormatError, match="'nowhere'"):
        load_robot(layout, task="ee:x,y")
    (layout / "robot.yaml").write_text("closed_loop: [['closedloop3D_A', 'closedloop3D_B']]\ntype: ['4d']\nname_mot: ['a1']\n")
    with pytest.raises(RobotFileFormatError, match="3d or 6d"):
        load_robot(layout, task="ee:x,y")
    (layout / "robot.yaml").write_text("closed_loop: &a [['x', 'y']]\ntype: *a\n")
    with pytest.raises(RobotFileFormatError, match="anchors"):
        load_robot(layout, task="ee:x,y")
    shutil.copy(FIVE_BAR_MJCF, tmp_path / "five_bar.xml")
    spec = tmp_path / "spec.yaml"
    spec.write_text("model: five_bar.xml\ntask: ee:x,y\nactuators:\n  - {joint: a1, min: -10, max: 10}\n")
    with pytest.raises(RobotFileFormatError, match="contradicts the MJCF motor"):
        load_robot(spec)
    spec.write_text("model: five_bar.xml\ntask: ee:x,y\ngravity: [0, 0, -9.81]\n")
    with pytest.raises(RobotFileFormatError, match="gravity .* contradicts"):
        load_robot(spec)
    spec.write_text("model: ../five_bar.xml\ntask: ee:x,y\n")
    with pytest.raises(RobotFileFormatError, match="outside"):
        load_robot(spec)
    spec.write_text("model: five_bar.xml\ntask: ee:x,y\nactuators:\n  - {joint: a1, min: -15, max: 15}\n")
    agreeing = load_robot(spec)  # repeating what the file states is fine
    assert agreeing.actuated_joints == ("a1", "a2")
    spec.write_text("model: five_bar.xml\ntask: ee:x,y\ncolour: red\n")
    with pytest.raises(RobotFileFormatError, match="unknown key 'colour'"):
        load_robot(spec)


def test_mujoco_simulates_the_mjcf_five_bar_as_pmsing_does():
    """An independent simulator: MuJoCo runs robots/five_bar.xml, pmsing's plant runs five_bar.urdf, both
    from home under the same open-loop motor torques for 0.2 s (holding torque plus a 4 Hz swing).
    MuJoCo's equality is made stiff: solref (0.0004 s, 1) — the smallest time constant MuJoCo accepts at
    its 0.2 ms step — and solimp (0.9999, 0.99999, 0.001); RK4 as in the file."""
    mujoco = pytest.importorskip("mujoco")
    from pmsing.simulation import PlantParameters
    from pmsing.simulation.plant import ClosedChainPlant

    robot = load_robot(FIVE_BAR_URDF)
    state = robot.dynamics(robot.home_x, [0.0, 0.0])
    holding = np.linalg.solve(state.J, state.b)

    def torque(t):
        return holding + np.array([0.6, -0.4]) * np.sin(2 * np.pi * 4 * t)

    plant = ClosedChainPlant(robot.copy(), PlantParameters(1.0))
    plant.reset(robot.home_x, np.zeros(2))
    model = mujoco.MjModel.from_xml_path(str(FIVE_BAR_MJCF))
    model.eq_solref[:] = [0.0004, 1.0]
    model.eq_solimp[:] = [0.9999, 0.99999, 0.001, 0.5, 2.0]
    data = mujoco.MjData(model)
    steps = round(1e-3 / model.opt.timestep)
    ee = model.body("ee").id
    ours, theirs = [], []
    for k in range(200):
        plant.step(torque(k * 1e-3), 1e-3)
        ours.append(plant.measure()[0])
        data.ctrl[:] = torque(k * 1e-3)
        for _ in range(steps):
            mujoco.mj_step(model, data)
        theirs.append(data.xpos[ee][:2].copy())
    ours, theirs = np.array(ours), np.array(theirs)
    assert np.linalg.norm(ours[-1] - ours[0]) > 0.01  # it moved by more than a centimetre
    assert np.max(np.linalg.norm(ours - theirs, axis=1)) < 1e-3


def test_five_bar_is_tracked_through_its_singular_pose(five_bars):
    """The zoo's five-bar (MJCF): planned with a 25 % margin, tracked with masses +10 %. (Its path runs
    over s ∈ [0, 1]: with α = 40 per unit of s, not scaled to the path, the motion stopped 0.1 % before
    the end — see ControllerGains.)"""
    from pmsing.path import load_path
    from pmsing.simulation import PlantParameters
    from pmsing.simulation.closed_loop import simulate
    from pmsing.trajectory import plan

    _, robot = five_bars
    path = load_path(str(FIVE_BAR_PATH))
    trajectory = plan(robot, path, "time-optimal", margin=0.25, grid_points=500)
    run = simulate(robot, path, trajectory, "modified", PlantParameters(1.1))
    assert run.reached_end and run.max_deviation < 0.4e-3, run  # (README: 0.35 mm)


THREE_RRR = ROBOTS / "planar_3rrr.urdf"
THREE_RRR_PATH = ROBOTS / "paths" / "planar_3rrr_rotation.yaml"


@pytest.fixture(scope="module")
def three_rrr():
    return load_robot(THREE_RRR)


def test_3rrr_se2_task_singular_pose_and_jacobian(three_rrr):
    """The se2 task (x, y, θ): 7 tree DOF − 4 independent closure rows = 3; the documented singular pose
    (centred, θ* from the law of cosines) has σ_min/σ_max < 1e-8; Jᵀ = ∂q_a/∂x by central differences."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("generate_3rrr", ROBOTS / "generate_3rrr.py")
    generator = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(generator)
    theta = generator.singular_angle()
    assert abs(theta - np.arccos((0.45 ** 2 + 0.5 ** 2 - 0.3 ** 2) / (2 * 0.45 * 0.5))) < 1e-15
    robot = three_rrr
    assert robot.task.dim == 3 and len(robot.independent_rows) == 4
    sigma = np.linalg.svd(robot.dynamics([0.0, 0.0, theta], [0, 0, 0]).J, compute_uv=False)
    assert sigma.min() / sigma.max() < 1e-8
    x = np.array([0.02, -0.01, 0.45])
    J = robot.dynamics(x, [0, 0, 0]).J
    h = 1e-5
    columns = [(robot.active_coordinates(x + h * e) - robot.active_coordinates(x - h * e)) / (2 * h) for e in np.eye(3)]
    assert np.max(np.abs(J.T - np.array(columns).T)) < 1e-7 * np.max(np.abs(J))


def test_3rrr_rotation_through_its_singular_pose_is_tracked(three_rrr):
    from pmsing.analysis import verify_path
    from pmsing.path import load_path
    from pmsing.simulation import PlantParameters
    from pmsing.simulation.closed_loop import simulate
    from pmsing.trajectory import plan

    path = load_path(str(THREE_RRR_PATH))
    result = verify_path(three_rrr, path, grid_points=500)
    assert result.trackable and np.allclose(result.singular_s, [(0.634184 - 0.30) / 0.70], atol=1e-5)
    trajectory = plan(three_rrr, path, "time-optimal", margin=0.25, grid_points=500)
    run = simulate(three_rrr, path, trajectory, "modified", PlantParameters(1.1))
    # (README: position 5e-10 mm, rotation 1.8 mrad)
    assert run.reached_end and run.max_deviation < 2e-3 and run.max_rotation_deviation < 2e-3, run


STEWART_MJCF = ROBOTS / "stewart_platform.xml"


def _load_generator(name: str):
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, ROBOTS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_generated_robot_files_are_up_to_date():
    stewart = _load_generator("generate_stewart")
    assert (ROBOTS / "stewart_platform.urdf").read_text() == stewart.generate()
    assert STEWART_MJCF.read_text() == stewart.generate_mjcf()
    three = _load_generator("generate_3rrr")
    assert (ROBOTS / "planar_3rrr.urdf").read_text() == three.urdf()
    assert (ROBOTS / "planar_3rrr.sdf").read_text() == three.sdf()


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_stewart_urdf_and_mjcf_are_the_same_machine(stewart, seed):
    """The MJCF twin: legs as hinge-hinge-slide bodies (slide ref = home length, so the coordinate is the
    leg length), the platform a free body held by six connects. Differences come from the 1e-9 kg
    universal-joint crosses (Pinocchio needs an inertia) and the files' 10 printed digits."""
    mjcf = load_robot(STEWART_MJCF, task="platform:se3")
    assert np.allclose(mjcf.home_x, stewart.home_x, atol=1e-12)
    rng = np.random.default_rng(seed)
    states = [(stewart.task.integrate(stewart.home_x, rng.uniform(-0.02, 0.02, 6)), rng.normal(size=6) * 0.1)
              for _ in range(20)]
    assert _same_model(stewart, mjcf, states) < 1e-9


def test_stewart_verdict_is_the_same_in_both_formats(stewart):
    from pmsing.analysis import verify_path
    from pmsing.path import load_path

    path = load_path(str(ROBOTS / "paths" / "stewart_through_singularity.yaml"))
    mjcf = load_robot(STEWART_MJCF, task="platform:se3")
    results = [verify_path(robot, path, grid_points=300) for robot in (stewart, mjcf)]
    assert results[0].trackable == results[1].trackable is True
    assert np.allclose(results[0].singular_s, results[1].singular_s, atol=1e-7)


def test_modified_controller_does_not_depend_on_the_paths_parametrization(three_rrr, tmp_path):
    """The same rotation over s ∈ [0, 1] and over s ∈ [0, 7]: the time-optimal plans last the same, and
    with α scaled to the path's s range (ControllerGains.alpha_for) the simulated runs coincide; on the
    thesis's paths (s ∈ [−2, 5]) α is the thesis's 40 exactly."""
    from pmsing.control.controllers import ControllerGains
    from pmsing.path import load_path
    from pmsing.simulation import PlantParameters
    from pmsing.simulation.closed_loop import simulate
    from pmsing.trajectory import plan

    assert ControllerGains().alpha_for(load_path("thesis:2")) == 40.0
    long_path = tmp_path / "long.yaml"
    long_path.write_text('type: expressions\npieces:\n  - s: [0, 7]\n    x: ["0", "0", "0.30 + 0.1*s"]\n')
    short, long_ = load_path(str(THREE_RRR_PATH)), load_path(str(long_path))
    plans = [plan(three_rrr, p, "time-optimal", margin=0.25, grid_points=400) for p in (short, long_)]
    assert abs(plans[0].duration - plans[1].duration) < 1e-9 * plans[0].duration
    runs = [simulate(three_rrr, p, t, "modified", PlantParameters(1.1)) for p, t in zip((short, long_), plans)]
    assert all(r.reached_end for r in runs)
    n = min(len(r.time) for r in runs)
    assert np.max(np.abs(runs[0].x[:n] - runs[1].x[:n])) < 1e-4
    assert abs(runs[0].max_rotation_deviation - runs[1].max_rotation_deviation) < 1e-6


def test_3rrr_sdf_is_the_same_machine(three_rrr):
    """The SDF twin (link poses at home, revolute loop joints → revolute closures; read by pmsing): the
    same M, b, J; the SDF's joint coordinates are offsets from home, so q_a differs by a constant."""
    sdf = load_robot(ROBOTS / "planar_3rrr.sdf", task="platform:se2")
    assert [c.type for c in sdf.closures] == ["revolute", "revolute"] and len(sdf.independent_rows) == 4
    assert sdf.robot_file.notices and all("SDF effort" in n for n in sdf.robot_file.notices)
    offset = three_rrr.dynamics(three_rrr.home_x, [0, 0, 0]).q_active - sdf.dynamics(three_rrr.home_x, [0, 0, 0]).q_active
    rng = np.random.default_rng(7)
    for _ in range(20):
        x, xdot = three_rrr.home_x + rng.uniform(-0.03, 0.03, 3), rng.normal(size=3) * 0.1
        a, b = three_rrr.dynamics(x, xdot), sdf.dynamics(x, xdot)
        for field in ("M", "b", "J"):
            A, B = getattr(a, field), getattr(b, field)
            assert np.max(np.abs(A - B)) <= 1e-8 * np.max(np.abs(A)), field  # 12 printed digits in the files
        assert np.max(np.abs(a.q_active - b.q_active - offset)) < 1e-9


def test_sdf_bad_input(tmp_path):
    text = (ROBOTS / "planar_3rrr.sdf").read_text()
    cases = {
        "loop over a prismatic joint": (text.replace('<joint name="p3" type="revolute">', '<joint name="p3" type="prismatic">'),
                                        "cannot close a loop"),
        "missing link": (text.replace("<child>platform</child></joint>\n  </model>", "<child>nothing</child></joint>\n  </model>")
                         .replace('<joint name="p3" type="revolute"><parent>distal3</parent><child>platform</child>',
                                  '<joint name="p3" type="revolute"><parent>distal3</parent><child>nothing</child>'),
                         "'nothing'"),
        "relative pose": (text.replace("<pose>0 0 0 0 0 0</pose></link>", '<pose relative_to="proximal1">0 0 0 0 0 0</pose></link>'),
                          "relative_to"),
        "include": (text.replace("<model ", "<include><uri>model://x</uri></include><model "), "<include>"),
    }
    for name, (body, fragment) in cases.items():
        path = tmp_path / f"{name.replace(' ', '_')}.sdf"
        path.write_text(body)
        with pytest.raises(RobotFileFormatError, match=fragment):
            load_robot(path, task="platform:se2")


def test_gepetto_layout_conventions(tmp_path, five_bars):
    """As the collection writes them: loop frames named by joints (Pinocchio's joint frames), meshes as
    package:///NAME.stl (onshape-to-robot's form: the robot's own folder)."""
    import shutil

    layout = tmp_path / "layout"
    shutil.copytree(ROBOTS / "five_bar_gepetto", layout)
    (layout / "robot.yaml").write_text("closed_loop: [['loop_A', 'loop_B']]\ntype: ['3d']\nname_mot: ['a1', 'a2']\n"
                                       "joint_name: []\njoint_type: []\n")
    urdf = (layout / "robot.urdf").read_text()
    (layout / "part.stl").write_bytes(b"solid part\nendsolid part\n")
    urdf = urdf.replace('<geometry><sphere radius="0.025"/></geometry>', '<geometry><mesh filename="package:///part.stl"/></geometry>')
    (layout / "robot.urdf").write_text(urdf)
    robot = load_robot(layout, task="ee:x,y")
    assert str(layout / "part.stl") in robot.robot_file.urdf_text
    urdf_robot, _ = five_bars
    x, xdot = np.array([0.11, 0.27]), np.array([0.2, -0.1])
    assert np.allclose(robot.dynamics(x, xdot).J, urdf_robot.dynamics(x, xdot).J, rtol=1e-9, atol=1e-12)


def test_five_bar_assembly_modes_are_found_without_seeds(five_bars):
    """At the home pose each leg's elbow has two positions (two circle intersections): four modes, the
    other elbow turned by 2γ, γ = acos((a² + r² − b²)/(2ar)) (a = 0.25, b = 0.3, r = |E − A|)."""
    urdf, mjcf = five_bars
    r = np.hypot(0.1, 0.3)
    two_gamma = 2 * np.arccos((0.25 ** 2 + r ** 2 - 0.3 ** 2) / (2 * 0.25 * r))
    for robot in (urdf, mjcf):
        modes = robot.assembly_modes()
        actuated = sorted(tuple(np.round(m.q_active, 9)) for m in modes)
        expected = sorted(tuple(np.round(v, 9)) for v in ([0, 0], [-two_gamma, 0], [0, two_gamma], [-two_gamma, two_gamma]))
        assert len(modes) == 4 and np.allclose(actuated, expected, atol=1e-9)
    chosen = urdf.with_mode(1)
    assert np.allclose(chosen.home_x, urdf.home_x) and np.allclose(chosen.copy().home_q, chosen.home_q)
    assert np.allclose(chosen.dynamics(chosen.home_x, [0, 0]).q_active, urdf.assembly_modes()[1].q_active)
    with pytest.raises(Exception, match="assembly mode 7 does not exist"):
        urdf.with_mode(7)
    listed = _cli("inspect", str(FIVE_BAR_URDF), "--modes", "--json")
    assert listed.returncode == 0 and len(__import__("json").loads(listed.stdout)["modes"]) == 4


def test_sdf_loop_that_over_constrains_is_refused(tmp_path):
    """A fixed loop joint (a weld) where the 3-RRR needs a hinge: no motion left — one line, exit 1."""
    text = (ROBOTS / "planar_3rrr.sdf").read_text()
    path = tmp_path / "welded.sdf"
    path.write_text(text.replace('<joint name="p3" type="revolute">', '<joint name="p3" type="fixed">'))
    with pytest.raises(DegreeOfFreedomError, match="independent closure rows"):
        load_robot(path, task="platform:se2")
    result = _cli("inspect", str(path), "--task", "platform:se2")
    assert result.returncode == 1 and len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr


DELTA = ROBOTS / "delta.urdf"
DELTA_PATH = ROBOTS / "paths" / "delta_vertical.yaml"
DELTA_SINGULAR_X = np.array([0.05, 0.0, -0.1546966608])


def test_delta_structure_singular_pose_and_jacobian():
    """21 tree DOF − 18 independent point-closure rows = 3 (translation); at the documented pose
    det J changes sign along the path and σ_min/σ_max < 1e-8 while the closures stay regular; Jᵀ =
    ∂q_a/∂x by central differences."""
    import pinocchio as pin

    robot = load_robot(DELTA)
    assert robot.model.nv == 21 and len(robot.independent_rows) == 18 and robot.task.dim == 3
    assert (ROBOTS / "delta.urdf").read_text() == _load_generator("generate_delta").urdf()
    sigma = np.linalg.svd(robot.dynamics(DELTA_SINGULAR_X, [0, 0, 0]).J, compute_uv=False)
    assert sigma.min() / sigma.max() < 1e-8
    above, below = (np.linalg.det(robot.dynamics(DELTA_SINGULAR_X + [0, 0, dz], [0, 0, 0]).J) for dz in (1e-4, -1e-4))
    assert above * below < 0
    q = robot.configuration(DELTA_SINGULAR_X)
    pin.computeJointJacobians(robot.model, robot.data, q)
    pin.updateFramePlacements(robot.model, robot.data)
    A = np.vstack([c.jacobian(robot.model, robot.data) for c in robot.closures] + [robot.task.jacobian(robot.model, robot.data)])
    s = np.linalg.svd(A, compute_uv=False)
    assert s.max() / s.min() < 1e4  # not a constraint singularity
    x = np.array([0.03, -0.02, -0.33])
    J = robot.dynamics(x, [0, 0, 0]).J
    h = 1e-5
    columns = [(robot.active_coordinates(x + h * e) - robot.active_coordinates(x - h * e)) / (2 * h) for e in np.eye(3)]
    assert np.max(np.abs(J.T - np.array(columns).T)) < 1e-7 * np.max(np.abs(J))


def test_delta_is_tracked_through_its_singular_pose():
    from pmsing.analysis import verify_path
    from pmsing.path import load_path
    from pmsing.simulation import PlantParameters
    from pmsing.simulation.closed_loop import simulate
    from pmsing.trajectory import plan

    robot, path = load_robot(DELTA), load_path(str(DELTA_PATH))
    result = verify_path(robot, path, grid_points=500)
    assert result.trackable and np.allclose(result.singular_s, [(0.40 - 0.1546966608) / 0.30], atol=1e-6)
    trajectory = plan(robot, path, "time-optimal", margin=0.25, grid_points=500)
    run = simulate(robot, path, trajectory, "modified", PlantParameters(1.1))
    assert run.reached_end and run.max_deviation < 0.6e-3, run  # (README: 0.55 mm)
