"""Both robots: the model against finite differences and analytic identities."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

FD_STEP = 1e-6


def random_state(robot, seed: int, spread: float = 0.03, speed: float = 0.3):
    rng = np.random.default_rng(seed)
    x = robot.task.integrate(robot.home_x, spread * rng.standard_normal(robot.dim))
    return x, speed * rng.standard_normal(robot.dim)


@pytest.mark.parametrize("seed", range(3))
def test_J_transpose_is_gradient_of_actuator_coordinates(robot, seed):
    x, _ = random_state(robot, seed)
    state = robot.dynamics(x)
    q0 = state.q
    numeric = np.zeros((robot.dim, robot.n_actuators))
    for i in range(robot.dim):
        e = np.zeros(robot.dim)
        e[i] = FD_STEP
        plus = robot.active_coordinates(robot.task.integrate(x, e), q0)
        minus = robot.active_coordinates(robot.task.integrate(x, -e), q0)
        numeric[i] = (plus - minus) / (2 * FD_STEP)
    assert np.max(np.abs(numeric - state.J)) <= 1e-6 * np.max(np.abs(state.J))


@pytest.mark.parametrize("seed", range(3))
def test_mass_matrix_symmetric_positive_definite(robot, seed):
    x, v = random_state(robot, seed)
    M = robot.dynamics(x, v).M
    assert np.allclose(M, M.T, atol=1e-12 * np.abs(M).max())
    assert np.linalg.eigvalsh(M).min() > 0.0


@pytest.mark.parametrize("seed", range(3))
def test_gravity_part_is_gradient_of_potential_energy(robot, seed):
    x, _ = random_state(robot, seed)
    state = robot.dynamics(x)
    data = robot.model.createData()

    def potential(xx):
        q = robot.configuration(xx, state.q)
        return pin.computePotentialEnergy(robot.model, data, q)

    gradient = np.zeros(robot.dim)
    for i in range(robot.dim):
        e = np.zeros(robot.dim)
        e[i] = 1e-5
        gradient[i] = (potential(robot.task.integrate(x, e)) - potential(robot.task.integrate(x, -e))) / 2e-5
    assert np.allclose(gradient, state.b_gravity, rtol=1e-6, atol=1e-6 * np.abs(state.b_gravity).max())


@pytest.mark.parametrize("seed", range(3))
def test_velocity_part_is_quadratic(robot, seed):
    x, v1 = random_state(robot, seed)
    _, v2 = random_state(robot, seed + 100)
    bv = lambda v: robot.dynamics(x, v).b_velocity  # noqa: E731
    scale = np.abs(bv(v1)).max() + np.abs(bv(v2)).max()
    assert np.allclose(bv(2.5 * v1), 6.25 * bv(v1), atol=1e-9 * scale)
    assert np.allclose(bv(-v1), bv(v1), atol=1e-9 * scale)
    # Parallelogram law holds exactly for quadratic forms.
    assert np.allclose(bv(v1 + v2) + bv(v1 - v2), 2 * bv(v1) + 2 * bv(v2), atol=1e-8 * scale)
    assert np.allclose(robot.dynamics(x, v1).b_gravity, robot.dynamics(x).b_gravity, atol=1e-12 * scale)


@pytest.mark.parametrize("seed", range(3))
def test_velocity_map_consistent_with_finite_differences(robot, seed):
    """q̇ = Φ ẋ is the derivative of the inverse kinematics along ẋ, and satisfies the closures."""
    x, v = random_state(robot, seed)
    state = robot.dynamics(x, v)
    h = 1e-6
    q_plus = robot.configuration(robot.task.integrate(x, h * v), state.q)
    q_minus = robot.configuration(robot.task.integrate(x, -h * v), state.q)
    numeric = pin.difference(robot.model, q_minus, q_plus) / (2 * h)
    assert np.allclose(numeric, state.qdot, atol=1e-6 * np.abs(state.qdot).max())
    assert np.allclose(state.J.T @ v, state.qdot_active, atol=1e-12)


def test_forward_kinematics_inverts_inverse_kinematics(robot):
    x, _ = random_state(robot, 7)
    q_active = robot.active_coordinates(x)
    x_back = robot.task_coordinates(q_active, robot.home_q)
    assert np.allclose(robot.task.difference(x, x_back), 0.0, atol=1e-9)


def test_closure_residual_reported(robot):
    x, v = random_state(robot, 3)
    assert robot.dynamics(x, v).closure_residual < 1e-10


@pytest.mark.parametrize("force_svd", ["", "inverse", "null space"])
@pytest.mark.parametrize("seed", range(3))
def test_dynamics_along_equals_one_state_at_a_time(robot, seed, force_svd, monkeypatch):
    """The batched sampler (chord steps, stacked projections, acceptance tests after the loop) against
    robot.dynamics state by state, on a short random walk of task states: the same q, M, b_velocity,
    b_gravity, J and q̈_d up to rounding. ``force_svd`` makes every fast inverse fail one of
    VelocityMap's tests, so both take the SVD path: "inverse" (the sampler's in-loop fallback) or
    "null space" (its recomputation after the loop, on robots with redundant closure rows)."""
    from pmsing.model import task_dynamics
    from pmsing.model.task_dynamics import task_dynamics_along

    if force_svd == "inverse":
        monkeypatch.setattr(task_dynamics, "MAX_FAST_INVERSE_ENTRY", 0.0)
    if force_svd == "null space":  # (a robot without redundant closure rows never consults it)
        monkeypatch.setattr(task_dynamics, "NULL_SPACE_TOLERANCE", -1.0)
    svd_path = force_svd == "inverse" or (force_svd == "null space" and robot.redundant_rows.size > 0)
    rng = np.random.default_rng(seed)
    states = [robot.home_x]
    for _ in range(11):
        states.append(robot.task.integrate(states[-1], 0.004 * rng.standard_normal(robot.dim)))
    X = np.array(states)
    Xdot = 0.3 * rng.standard_normal((X.shape[0], robot.dim))
    along = task_dynamics_along(robot, X, Xdot)
    robot.reset_warm_start()
    for k in range(X.shape[0]):
        one = robot.dynamics(X[k], Xdot[k])
        scale = 1.0 + np.abs(one.M).max()
        assert np.allclose(along.q[k], one.q, rtol=0, atol=1e-10)
        assert np.allclose(along.M[k], one.M, rtol=0, atol=1e-11 * scale)
        assert np.allclose(along.b_velocity[k], one.b_velocity, rtol=0, atol=1e-11 * (1 + np.abs(one.b_velocity).max()))
        assert np.allclose(along.b_gravity[k], one.b_gravity, rtol=0, atol=1e-11 * (1 + np.abs(one.b_gravity).max()))
        assert np.allclose(along.J[k], one.J, rtol=0, atol=1e-11)
        assert np.allclose(along.qddot_drift[k], one.qddot_drift, rtol=0,
                           atol=1e-10 * (1 + np.abs(one.qddot_drift).max()))
        assert (one.square_inverse is None) == svd_path


@pytest.mark.parametrize("seed", [7, 8, 9])
def test_dynamics_along_open_chain_equals_one_state_at_a_time(seed):
    """The open-chain shortcuts (q = x, Φ constant, no kinematics) — the batched sampler's and
    ClosedChainRobot.dynamics' — against the general per-state path (inverse kinematics and the
    velocity map) on the UR5 in joint coordinates, and M ẍ + b against Pinocchio's RNEA."""
    import pinocchio as pin

    from pmsing.model import WorkspaceError, load_robot
    from pmsing.model.example_robots import example_robot_path
    from pmsing.model.task_dynamics import _in_joint_space, task_dynamics_along

    ur5 = load_robot(example_robot_path("ur5"), open_chain=True)
    general = load_robot(example_robot_path("ur5"), open_chain=True)
    general._joint_phi = None  # the general path: kinematics, velocity map, drift
    assert _in_joint_space(ur5) and ur5._joint_phi is not None
    rng = np.random.default_rng(seed)
    X = ur5.home_x + 0.3 * rng.standard_normal((9, ur5.dim))
    Xdot = rng.standard_normal((9, ur5.dim))
    along = task_dynamics_along(ur5, X, Xdot)
    for k in range(X.shape[0]):
        one, reference = ur5.dynamics(X[k], Xdot[k]), general.dynamics(X[k], Xdot[k])
        assert reference.square_inverse is not None  # (the general path really ran)
        assert np.allclose(along.q[k], reference.q, rtol=0, atol=1e-12)
        assert np.allclose(one.q, reference.q, rtol=0, atol=1e-12) and np.allclose(one.qdot, reference.qdot, atol=1e-12)
        for name in ("M", "b_velocity", "b_gravity", "J"):
            expected = getattr(reference, name)
            scale = 1e-12 * (1 + np.abs(expected).max())
            assert np.allclose(getattr(along, name)[k], expected, rtol=0, atol=scale), name
            assert np.allclose(getattr(one, name), expected, rtol=0, atol=scale), name
        xddot = rng.standard_normal(ur5.dim)
        tau = pin.rnea(ur5.model, ur5.model.createData(), one.q, one.qdot, one.phi @ xddot)
        assert np.allclose(one.M @ xddot + one.b, one.phi.T @ tau, rtol=0, atol=1e-10 * (1 + np.abs(tau).max()))
    with pytest.raises(WorkspaceError, match="outside its limits"):
        ur5.dynamics(np.full(ur5.dim, 10.0))
    # Along states, the first one outside its limits fails, as state by state, with its index.
    bad = int(rng.integers(1, X.shape[0]))
    X_bad = X.copy()
    X_bad[bad:, int(rng.integers(ur5.dim))] = 10.0
    with pytest.raises(WorkspaceError) as along_error:
        task_dynamics_along(ur5, X_bad, Xdot)
    with pytest.raises(WorkspaceError) as one_error:
        ur5.dynamics(X_bad[bad], Xdot[bad])
    assert along_error.value.node_index == bad and str(along_error.value) == str(one_error.value)
    with pytest.raises(WorkspaceError, match="not finite"):
        ur5.dynamics(np.full(ur5.dim, np.nan))


@pytest.mark.parametrize("seed", [4, 5, 6])
def test_open_chain_in_permuted_joint_order_selects_rows_and_columns(seed):
    """Task coordinates in another order than the tree's (a permuted JointTask): the joint-space
    shortcuts take M, b and g by indexing; they must equal the general path's Φᵀ M_t Φ etc."""
    from pmsing.model import load_robot
    from pmsing.model.example_robots import example_robot_path
    from pmsing.model.task_dynamics import _in_joint_space, joint_space_selection, task_dynamics_along
    from pmsing.model.task_space import JointTask

    rng = np.random.default_rng(seed)
    robots = [load_robot(example_robot_path("ur5"), open_chain=True) for _ in range(2)]
    order = rng.permutation(robots[0].dim)
    assert not np.array_equal(order, np.arange(order.size))
    for robot in robots:
        task = robot.task
        robot.task = JointTask([task.joint_names[i] for i in order], task.idx_q[order], task.idx_v[order],
                               robot.model.nv)
    fast, general = robots
    fast._joint_phi, general._joint_phi = joint_space_selection(fast), None
    assert _in_joint_space(fast) and not np.array_equal(fast._joint_phi, np.eye(fast.dim))
    X = fast.home_q[order] + 0.3 * rng.standard_normal((6, fast.dim))
    Xdot = rng.standard_normal((6, fast.dim))
    along = task_dynamics_along(fast, X, Xdot)
    for k in range(X.shape[0]):
        one, reference = fast.dynamics(X[k], Xdot[k]), general.dynamics(X[k], Xdot[k])
        assert reference.square_inverse is not None  # (the general path really ran)
        phi = reference.phi
        assert np.array_equal(phi, fast._joint_phi)
        for name in ("M", "b_velocity", "b_gravity", "J"):
            expected = getattr(reference, name)
            scale = 1e-12 * (1 + np.abs(expected).max())
            assert np.allclose(getattr(along, name)[k], expected, rtol=0, atol=scale), name
            assert np.allclose(getattr(one, name), expected, rtol=0, atol=scale), name
        # and exactly the product by the selection matrix (the rows and columns of the joints)
        M_tree = pin.crba(fast.model, fast.model.createData(), one.q)
        M_tree = np.triu(M_tree) + np.triu(M_tree, 1).T
        assert np.array_equal(one.M, phi.T @ M_tree @ phi) and np.array_equal(along.M[k], one.M)


@pytest.mark.parametrize("seed", range(3))
def test_residuals_from_live_views_match_fresh_placements(robot, seed):
    """Closures and tasks read frame placements through cached live views (FramePlacements): after a
    pickle round trip and with a second Data in between, each residual equals one computed from
    freshly read placements (a stale or copied view would keep the old configuration)."""
    import pickle

    rng = np.random.default_rng(seed)
    model = robot.model
    closures, task = pickle.loads(pickle.dumps((robot.closures, robot.task)))
    datas = [model.createData(), model.createData()]
    for step in range(4):
        data = datas[step % 2]
        q = pin.integrate(model, robot.home_q, 0.2 * rng.standard_normal(model.nv))
        pin.framesForwardKinematics(model, data, q)
        for owner in (*closures, *robot.closures):
            a, b = data.oMf[owner.frame_a], data.oMf[owner.frame_b]
            assert np.array_equal(owner.residual(data)[:3], a.translation - b.translation)
        for t in (task, robot.task):
            # coordinates() reads data.oMf afresh: the residual against them vanishes only if the
            # views show this configuration.
            assert np.max(np.abs(t.residual(data, q, t.coordinates(data, q)))) <= 1e-12


@pytest.mark.parametrize("seed", range(4))
def test_sampler_fails_where_the_state_by_state_model_fails(planar, seed):
    """Lines that leave the leg pair's workspace (a leg beyond its stroke): the batched sampler
    (joint limits tested for all states after its loop) raises at the same s with the same message
    as the model evaluated state by state along the line, warm-started from the previous state."""
    from pmsing.model import WorkspaceError
    from pmsing.path import PiecewiseExpressionPath
    from pmsing.path.exceptions import PathWorkspaceError
    from pmsing.path_dynamics import PathDynamics

    rng = np.random.default_rng(seed)
    start = planar.home_x
    angle = rng.uniform(0.0, 2.0 * np.pi)
    reach = rng.uniform(0.6, 1.2)
    x0, y0 = (float(v) for v in start)
    dx, dy = float(reach * np.cos(angle)), float(reach * np.sin(angle))
    path = PiecewiseExpressionPath([0.0, 1.0], [[f"{x0!r} + {dx!r}*s", f"{y0!r} + {dy!r}*s"]], name=f"leaving-{seed}")
    s_nodes = np.linspace(0.0, 1.0, 1000)  # (fine enough for the sampler's chord steps to hold)
    dynamics = PathDynamics(planar, path)
    with pytest.raises(PathWorkspaceError) as batched:
        dynamics.sample(s_nodes)
    planar.reset_warm_start()
    expected = None
    for s in s_nodes:
        r, r1, _ = path.derivatives(float(s))
        try:
            planar.dynamics(r, r1)
        except WorkspaceError as exc:
            expected = (float(s), str(exc))
            break
    assert expected is not None
    assert batched.value.s == expected[0]
    assert str(batched.value).endswith(expected[1])


@pytest.mark.parametrize("count", [5, 200])
@pytest.mark.parametrize("seed", [11, 12, 13])
def test_tree_bias_equals_pinocchio_one_state_at_a_time(robot, seed, count):
    """h_t and g_t of many states (the batched RNEA from BATCHED_BIAS_STATES states on, a loop
    below): bit for bit Pinocchio's per-state ``rnea`` at zero acceleration and
    ``computeGeneralizedGravity``, and ``nonLinearEffects`` (its own recursion) up to rounding —
    on random configurations and velocities, written into C-ordered arrays in place."""
    from pmsing.model.task_dynamics import BATCHED_BIAS_STATES, tree_bias

    assert (count >= BATCHED_BIAS_STATES) == (count == 200)
    model = robot.model
    data = model.createData()
    rng = np.random.default_rng(seed)
    Q = np.array([pin.integrate(model, robot.home_q, 0.2 * rng.standard_normal(model.nv)) for _ in range(count)])
    Qdot = rng.standard_normal((count, model.nv))
    H, G = np.full((count, model.nv), np.nan), np.full((count, model.nv), np.nan)
    tree_bias(robot, Q, Qdot, H, G)
    zero = np.zeros(model.nv)
    for k in range(count):
        assert np.array_equal(H[k], pin.rnea(model, data, Q[k], Qdot[k], zero))
        assert np.array_equal(G[k], pin.computeGeneralizedGravity(model, data, Q[k]))
        nle = pin.nonLinearEffects(model, data, Q[k], Qdot[k])
        assert np.allclose(H[k], nle, rtol=0, atol=1e-12 * (1 + np.abs(nle).max()))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_joint_space_coefficients_equal_the_robots_dynamics(seed):
    """An open chain in joint coordinates (the UR5): the path coefficients at any s, taken from the
    joint-space terms alone, are those of robot.dynamics at (r, r′) bit for bit — a = M r′,
    c = M r″ + b_velocity, g = b_gravity, J, M, q, Φ, q̈_d = 0 —, J read-only; a path point outside
    the joint limits is refused with the robot's own message."""
    from pmsing.model import load_robot
    from pmsing.model.example_robots import example_robot_path
    from pmsing.path import load_path
    from pmsing.path.exceptions import PathWorkspaceError
    from pmsing.path_dynamics import PathDynamics

    from conftest import ROOT

    ur5 = load_robot(example_robot_path("ur5"), open_chain=True)
    path = load_path(str(ROOT / "robots" / "paths" / "ur5_joint_spline.yaml"))
    dynamics = PathDynamics(ur5, path)
    rng = np.random.default_rng(seed)
    for s in rng.uniform(path.s_start, path.s_end, 25).tolist():
        c = dynamics.at(s)
        r, r1, r2 = path.derivatives(s, 0)
        state = ur5.dynamics(r, r1)
        for mine, theirs in [(c.a, state.M @ r1), (c.c, state.M @ r2 + state.b_velocity), (c.g, state.b_gravity),
                             (c.J, state.J), (c.M, state.M), (c.q, state.q), (c.phi, state.phi),
                             (c.qddot_drift, state.qddot_drift)]:
            assert mine.shape == theirs.shape and np.array_equal(mine, theirs)
        assert not c.J.flags.writeable and np.array_equal(ur5._q_warm, state.q)
    # (this robot's own copy: every joint's window moved above the path, the first joint is outside)
    for name in ("_lower", "_lower_slack", "_upper", "_upper_slack"):
        getattr(ur5, name)[:] = 100.0 if "lower" in name else 101.0
    ur5._limit_triples = [(i, 100.0, 101.0) for i, _, _ in ur5._limit_triples]
    with pytest.raises(PathWorkspaceError) as lean:
        dynamics.at(0.5)
    r, r1, _ = path.derivatives(0.5, 0)
    with pytest.raises(Exception) as direct:
        ur5.dynamics(r, r1)
    assert str(lean.value).endswith(str(direct.value)) and "outside its limits" in str(direct.value)
