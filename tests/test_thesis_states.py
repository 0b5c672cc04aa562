"""The 2-DOF leg pair against the thesis's printed numbers (Examples 1 and 2, path 2)."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import path2

# Printed values (thesis Examples 1 and 2; ../shared/data/thesis-figures.json).
EXAMPLES = {
    "ex1": dict(s=1.0, sdot=20.0, M=[[12.9, -0.0054], [-0.0054, 11.5]], a_c=[-1.03, 0.59], b_c=[-299.0, -253.0],
                r_prime=[-0.080, 0.051]),
    "ex2": dict(s=-0.3213, sdot=35.0, M=[[13.0, 0.0], [0.0, 11.5]], a_c=[0.39, 1.03], b_c=[-1451.0, 542.0],
                r_prime=[0.03, 0.09]),
}
BASES = np.array([[0.0, 0.0], [1.0, 0.0]])


def relative_error(value: np.ndarray, reference: np.ndarray) -> float:
    """Largest entry error over the reference's norm."""
    return float(np.max(np.abs(np.asarray(value) - reference)) / np.linalg.norm(reference))


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_printed_dynamics(planar, name):
    ex = EXAMPLES[name]
    r, rp, rpp = path2(ex["s"])
    assert np.allclose(rp, ex["r_prime"], atol=1e-3)
    state = planar.dynamics(r, rp * ex["sdot"])
    a_c = state.M @ rp
    b_c = state.M @ rpp * ex["sdot"] ** 2 + state.b
    assert relative_error(state.M, np.array(ex["M"])) < 0.01
    assert relative_error(a_c, np.array(ex["a_c"])) < 0.02
    assert relative_error(b_c, np.array(ex["b_c"])) < 0.04


@pytest.mark.parametrize("s", [1.0, -0.3213, 2.0, 3.4629, 4.5])
def test_columns_are_unit_leg_vectors(planar, s):
    r, _, _ = path2(s)
    state = planar.dynamics(r)
    for j in range(2):
        leg = r - BASES[j]
        assert np.allclose(state.J[:, j], leg / np.linalg.norm(leg), atol=1e-9)
        assert state.q_active[j] == pytest.approx(np.linalg.norm(leg), abs=1e-10)


def test_singular_on_the_x_axis(planar):
    """Path 2 crosses y = 0 at s = -0.3213: both legs collinear, J loses rank."""
    state = planar.dynamics([0.5601, 0.0])
    assert state.sigma_min_J < 1e-9
    assert planar.dynamics([0.5601, 0.05]).sigma_min_J > 0.1


def test_point_mass_and_gravity_static_balance(planar):
    """At rest, J τ = b = ∇V: with the declared gravity [2, -8] the payload alone needs 7·[−2, 8] N."""
    state = planar.dynamics([0.5, 0.25])
    assert np.allclose(state.b_velocity, 0.0, atol=1e-12)
    # Total mass of moving parts is 7 + 2·(5 + 3) kg, but only the payload moves with x rigidly:
    # b_gravity must lie between the payload's share and the total's.
    payload = -7.0 * np.array([2.0, -8.0])
    assert np.all(np.abs(state.b_gravity) >= np.abs(payload) - 1e-9)
    assert np.all(np.abs(state.b_gravity) <= 23.0 * np.abs(np.array([2.0, -8.0])) + 1e-9)
