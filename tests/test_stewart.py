"""The Gough–Stewart platform: design checks and the documented Type-II singular pose."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from conftest import STEWART_SINGULAR_X


def sigma_ratio(state) -> float:
    return state.sigma_min_J / state.sigma_max_J


def test_home_is_well_conditioned(stewart):
    state = stewart.dynamics(stewart.home_x)
    assert sigma_ratio(state) > 1e-2
    assert np.all((state.q_active > 0.55) & (state.q_active < 1.15))


def test_documented_singular_pose(stewart):
    state = stewart.dynamics(STEWART_SINGULAR_X, q_seed=stewart.home_q)
    assert sigma_ratio(state) < 1e-6
    # Within the legs' strokes: the singular pose is reachable.
    lower = stewart.model.lowerPositionLimit[stewart.active_idx_q]
    upper = stewart.model.upperPositionLimit[stewart.active_idx_q]
    assert np.all((state.q_active > lower) & (state.q_active < upper))


def test_rotation_about_vertical_approaches_singularity(stewart):
    """σ_min(J) decreases monotonically to 0 as the platform turns from 0° to 90° about z."""
    ratios = []
    stewart.reset_warm_start()
    for psi in np.radians(np.linspace(0.0, 90.0, 10)):
        x = np.concatenate([[0.0, 0.0, 0.7], pin.Quaternion(pin.rpy.rpyToMatrix(0, 0, psi)).coeffs()])
        ratios.append(sigma_ratio(stewart.dynamics(x)))
    assert np.all(np.diff(ratios) < 0)
    assert ratios[-1] < 1e-6


def test_singular_direction_is_a_platform_twist(stewart):
    """At the singular pose J has a left null vector: a twist the legs cannot resist or produce."""
    state = stewart.dynamics(STEWART_SINGULAR_X, q_seed=stewart.home_q)
    U, S, _ = np.linalg.svd(state.J)
    direction = U[:, -1]
    assert np.linalg.norm(state.J.T @ direction) < 1e-6 * S[0]


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_translation_keeps_platform_level(stewart, axis):
    dx = np.zeros(6)
    dx[axis] = 0.05
    x = stewart.task.integrate(stewart.home_x, dx)
    q = stewart.configuration(x, stewart.home_q)
    pin.framesForwardKinematics(stewart.model, stewart.data, q)
    assert np.allclose(stewart.task.coordinates(stewart.data, q), x, atol=1e-10)
