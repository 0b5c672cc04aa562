"""Second computation path: Pinocchio's constrained forward dynamics on the full tree."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest


def tree_task_acceleration(robot, q, qdot, tau):
    """ẍ from pin.constraintDynamics with the closures as rigid constraints."""
    model = robot.model
    data = model.createData()
    constraints = robot.rigid_constraint_models()
    constraint_data = pin.StdVec_RigidConstraintData()
    for c in constraints:
        constraint_data.append(c.createData())
    pin.initConstraintDynamics(model, data, constraints, constraint_data)
    tau_tree = np.zeros(model.nv)
    tau_tree[robot.active_idx_v] = tau
    settings = pin.ProximalSettings(1e-14, 1e-12, 50)
    qddot = pin.constraintDynamics(model, data, q, qdot, tau_tree, constraints, constraint_data, settings)
    pin.forwardKinematics(model, data, q, qdot, qddot)
    pin.updateFramePlacements(model, data)
    # With the true q̈, the task "drift" is the full task acceleration.
    return robot.task.drift(model, data)


@pytest.mark.parametrize("seed", range(10))
def test_reduced_model_matches_constrained_forward_dynamics(robot, seed):
    rng = np.random.default_rng(seed)
    x = robot.task.integrate(robot.home_x, 0.04 * rng.standard_normal(robot.dim))
    xdot = 0.5 * rng.standard_normal(robot.dim)
    tau = rng.uniform(robot.force_min, robot.force_max)
    state = robot.dynamics(x, xdot)
    reduced = np.linalg.solve(state.M, state.J @ tau - state.b)
    reference = tree_task_acceleration(robot, state.q, state.qdot, tau)
    assert np.linalg.norm(reduced - reference) <= 1e-6 * np.linalg.norm(reference)
