"""Algorithms I and II and the canonical form against the thesis's Examples 1–4 and each other."""

from __future__ import annotations

import numpy as np
import pytest

from pmsing.feasibility import (
    FeasibilityError, algorithm_one, algorithm_two, inverse_dynamics, joint_bounds, pseudo_inverse, rows_at,
    sddot_interval,
)

TAU_MIN, TAU_MAX = np.array([-1800.0, -1800.0]), np.array([2100.0, 2100.0])
# Printed inputs (the printed J of Examples 1–4 is the transpose of the physical J: fed as printed).
EX1 = dict(a_c=np.array([-1.03, 0.59]), b_c=np.array([-299.0, -253.0]), J=np.array([[0.979, 0.206], [-0.975, 0.224]]))
EX2 = dict(a_c=np.array([0.39, 1.03]), b_c=np.array([-1451.0, 542.0]), J=np.array([[1.0, 0.0], [-1.0, 0.0]]))


def close(value, reference, rel=0.01):
    return abs(value - reference) <= rel * abs(reference)


def canonical(ex, w=None):
    """Canonical rows with c = 0, g = b_c: the s̈ interval at the example's own ṡ."""
    rows = rows_at(ex["a_c"], np.zeros(2), ex["b_c"], ex["J"], TAU_MIN, TAU_MAX)
    return sddot_interval(rows.P, rows.q, 0.0 if w is None else w)


def test_example_1_algorithm_one():
    result = algorithm_one(EX1["a_c"], EX1["b_c"], EX1["J"], TAU_MIN, TAU_MAX)
    assert close(result.sddot_min, -2542.0) and close(result.sddot_max, 506.0)
    facets = {(f.actuator, f.bound): f for f in result.facets}
    # Printed h_c: min 1 [2101, -0.4] miss; min 2 [506, 0.344] hit; max 1 [-2542, 0.8] hit; max 2 miss.
    assert close(facets[(0, "min")].h_c[0], 2101.0) and not facets[(0, "min")].crosses
    assert close(facets[(1, "min")].h_c[1], 0.344) and facets[(1, "min")].crosses
    assert close(facets[(0, "max")].h_c[1], 0.8) and facets[(0, "max")].crosses
    assert not facets[(1, "max")].crosses and facets[(1, "max")].h_c[1] > 1.0


def test_example_3_algorithm_two():
    result = algorithm_two(EX1["a_c"], EX1["b_c"], EX1["J"], TAU_MIN, TAU_MAX)
    assert close(result.sddot_min, -2542.0) and close(result.sddot_max, 506.0)
    a_hat = np.linalg.solve(EX1["J"], EX1["a_c"])
    b_hat = np.linalg.solve(EX1["J"], EX1["b_c"])
    assert np.allclose(a_hat, [-0.840, -1.025], rtol=0.01)
    assert np.allclose(b_hat, [-35.2, -1282.0], rtol=0.01)
    bounds = joint_bounds(EX1["a_c"], EX1["b_c"], EX1["J"], TAU_MIN, TAU_MAX)
    # Printed [-2542, 2101] and [-3297, 506]; the three-figure inputs move -3297 by 1.05 %.
    assert np.allclose(bounds, [[-2542.0, 2101.0], [-3297.0, 506.0]], rtol=0.011)


def test_example_2_singular_single_acceleration():
    result = algorithm_one(EX2["a_c"], EX2["b_c"], EX2["J"], TAU_MIN, TAU_MAX)
    assert result.feasible and close(result.sddot_min, 639.0) and close(result.sddot_max, 639.0)
    lo, hi = canonical(EX2)
    assert close(lo, 639.0) and hi == pytest.approx(lo, rel=1e-9)
    with pytest.raises(FeasibilityError):
        algorithm_two(EX2["a_c"], EX2["b_c"], EX2["J"], TAU_MIN, TAU_MAX)


def test_example_4_inverse_dynamics():
    assert np.allclose(pseudo_inverse(EX2["J"], 1e-9), [[0.5, -0.5], [0.0, 0.0]])
    tau = inverse_dynamics(EX2["J"], EX2["a_c"], EX2["b_c"], 639.0)
    assert np.allclose(tau, [-1202.0, 0.0], rtol=0.01, atol=1.0)
    # With s̈ = 500 the required force has a component in the singular direction: not producible.
    force = EX2["a_c"] * 500.0 + EX2["b_c"]
    produced = EX2["J"] @ inverse_dynamics(EX2["J"], EX2["a_c"], EX2["b_c"], 500.0)
    assert np.linalg.norm(produced - force) > 100.0


def test_canonical_form_matches_example_1():
    lo, hi = canonical(EX1)
    reference = algorithm_two(EX1["a_c"], EX1["b_c"], EX1["J"], TAU_MIN, TAU_MAX)
    assert lo == pytest.approx(reference.sddot_min, rel=1e-12)
    assert hi == pytest.approx(reference.sddot_max, rel=1e-12)


@pytest.mark.parametrize("seed", range(40))
def test_three_formulations_agree_on_random_data(seed):
    rng = np.random.default_rng(seed)
    n = 2 + seed % 3
    J = rng.standard_normal((n, n))
    a_c, c, g = rng.standard_normal(n), rng.standard_normal(n), 50 * rng.standard_normal(n)
    tau_min, tau_max = -rng.uniform(50, 200, n), rng.uniform(50, 200, n)
    w = rng.uniform(0, 20)
    b_c = c * w + g
    one = algorithm_one(a_c, b_c, J, tau_min, tau_max)
    two = algorithm_two(a_c, b_c, J, tau_min, tau_max)
    rows = rows_at(a_c, c, g, J, tau_min, tau_max)
    lo, hi = sddot_interval(rows.P, rows.q, w)
    assert one.feasible == two.feasible == (not np.isnan(lo))
    if two.feasible:
        for value in (one.sddot_min, lo):
            assert value == pytest.approx(two.sddot_min, rel=1e-7, abs=1e-7)
        for value in (one.sddot_max, hi):
            assert value == pytest.approx(two.sddot_max, rel=1e-7, abs=1e-7)


@pytest.mark.parametrize("seed", range(20))
def test_singular_canonical_matches_algorithm_one(seed):
    """Rank-deficient J: Algorithm I and the exact canonical form find the same single s̈."""
    rng = np.random.default_rng(100 + seed)
    u = rng.standard_normal(2)
    J = np.column_stack([u, -u * rng.uniform(0.5, 2)])  # rank 1
    tau_min, tau_max = -rng.uniform(500, 2000, 2), rng.uniform(500, 2000, 2)
    a_c = rng.standard_normal(2)
    b_c = 100 * rng.standard_normal(2)
    one = algorithm_one(a_c, b_c, J, tau_min, tau_max)
    rows = rows_at(a_c, np.zeros(2), b_c, J, tau_min, tau_max)
    lo, hi = sddot_interval(rows.P, rows.q, 0.0)
    assert rows.singular
    assert one.feasible == (not np.isnan(lo))
    if one.feasible:
        assert lo == pytest.approx(hi, rel=1e-9, abs=1e-9)
        assert lo == pytest.approx(one.sddot_min, rel=1e-7, abs=1e-6)
        # The force is producible: J J# f = f for the required force at that s̈.
        force = a_c * lo + b_c
        tau = pseudo_inverse(J, 1e-9) @ force
        assert np.allclose(J @ tau, force, atol=1e-6 * np.abs(force).max())


def test_bad_inputs():
    with pytest.raises(FeasibilityError):
        algorithm_one([1.0], [1.0, 2.0], np.eye(2), TAU_MIN, TAU_MAX)
    with pytest.raises(FeasibilityError):
        algorithm_two([np.nan, 0.0], [1.0, 2.0], np.eye(2), TAU_MIN, TAU_MAX)
    with pytest.raises(FeasibilityError):
        algorithm_two([1.0, 0.0], [1.0, 2.0], np.eye(2), TAU_MAX, TAU_MIN)


@pytest.mark.parametrize("spec", ["thesis:2", "thesis:5", "planar_away_from_singularity.yaml"])
def test_batched_feasible_sets_equal_the_per_node_ones(spec):
    """The phase plane's batched rows, w-intervals and s̈ table give the per-node functions' results."""
    from pmsing.analysis.phase_plane import build_phase_plane
    from pmsing.feasibility.canonical import w_interval
    from pmsing.model import load_robot
    from pmsing.path import load_path
    from pmsing.path_dynamics import PathDynamics

    from conftest import ROBOTS

    path = load_path(spec if spec.startswith("thesis") else str(ROBOTS / "paths" / spec))
    dynamics = PathDynamics(load_robot(ROBOTS / "planar_2rpr.urdf"), path)
    plane = build_phase_plane(dynamics, 300)
    # Thesis paths mix singular and regular nodes (rows of different counts); the other has only regular ones.
    assert any(r.singular for r in plane.rows) == spec.startswith("thesis")
    for k, c in enumerate(plane.coefficients):
        single = rows_at(c.a, c.c, c.g, c.J, dynamics.tau_min, dynamics.tau_max)
        assert np.array_equal(single.P, plane.rows[k].P) and np.array_equal(single.q, plane.rows[k].q)
        assert np.array_equal(w_interval(single.P, single.q), [plane.w_min[k], plane.w_max[k]], equal_nan=True)
        top = plane.w_max[k] if np.isfinite(plane.w_max[k]) else 1.0
        for w in (0.0, 0.5 * top, top, 2.0 * top + 1.0):
            expected = sddot_interval(single.P, single.q, w)
            assert np.array_equal(plane.sddot(k, w), expected, equal_nan=True)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_float_w_range_equals_the_numpy_one(seed):
    """The controllable-set recursion's pure-float twins of w_interval and _normalise give the same
    bits as the numpy functions on random polygons (flat rows, parallel rows, empty sets, both clamps)."""
    from pmsing.feasibility.canonical import _normalise, normalised_rows, w_interval, w_range

    rng = np.random.default_rng(seed)
    empty = 0
    for _ in range(3000):
        m = int(rng.integers(1, 9))
        P, q = rng.normal(size=(m, 2)), rng.normal(size=m)
        P[0, 0] = 0.0  # w_interval needs a row without u (every phase-plane polygon has the bound rows)
        if m > 2 and rng.random() < 0.3:
            P[2] = P[1] * rng.choice([-1.0, 2.0])  # parallel or opposite rows
        alpha, beta, rhs = normalised_rows(P[:, 0].tolist(), P[:, 1].tolist(), q.tolist())
        P, q = _normalise(P, q)
        assert np.array_equal(P[:, 0], alpha) and np.array_equal(P[:, 1], beta) and np.array_equal(q, rhs)
        for clamp in (True, False):
            expected = w_interval(P, q, clamp)
            assert np.array_equal(expected, w_range(P[:, 0].tolist(), P[:, 1].tolist(), q.tolist(), clamp),
                                  equal_nan=True)
            empty += bool(np.isnan(expected[0]))
    assert empty > 100  # the empty-set branches were exercised


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_batched_w_intervals_equal_the_scalar_one_on_random_sets(seed):
    """w_intervals (opposite-sign pairs gathered per node, padded) against w_interval node by node, on
    random row sets of different sizes (flat rows, empty sets): the same bits."""
    from pmsing.feasibility.canonical import Rows, w_interval, w_intervals

    rng = np.random.default_rng(seed)
    sets = []
    for _ in range(2000):
        m = int(rng.integers(1, 14))
        P, q = rng.normal(size=(m, 2)), rng.normal(size=m)
        P[0, 0] = 0.0
        if rng.random() < 0.3:
            P[int(rng.integers(0, m)), 0] = 0.0
        sets.append(Rows(P=P, q=q, singular=False, sigma_ratio=1.0))
    expected = np.array([w_interval(r.P, r.q) for r in sets])
    assert np.isnan(expected[:, 0]).sum() > 50 and np.isfinite(expected[:, 0]).sum() > 50
    assert np.array_equal(w_intervals(sets), expected, equal_nan=True)


@pytest.mark.parametrize("seed", range(3))
def test_inverse_and_condition_against_numpy(seed):
    """The per-step inverse and 1-norm condition (the controllers' and rows_at's fast-path test),
    against numpy.linalg.inv and numpy.linalg.norm(·, 1) on random 1 × 1 … 6 × 6 matrices across
    six decades of scale; an exactly singular matrix has no inverse and an infinite condition."""
    from pmsing.feasibility.canonical import FAST_PATH_CONDITION, _inverse_and_condition, regular_inverse

    rng = np.random.default_rng(seed)
    for _ in range(300):
        n = int(rng.integers(1, 7))
        J = rng.standard_normal((n, n)) * 10.0 ** rng.uniform(-3, 3)
        inverse, condition = _inverse_and_condition(J)
        reference = np.linalg.inv(J)
        assert np.array_equal(inverse, reference)  # the same LAPACK routine
        expected = np.linalg.norm(J, 1) * np.linalg.norm(reference, 1)
        assert condition == pytest.approx(expected, rel=1e-14)
        if abs(expected / FAST_PATH_CONDITION - 1.0) > 1e-12:
            assert (regular_inverse(J) is not None) == (expected <= FAST_PATH_CONDITION)
    ill = np.diag([1.0, 1e-7])  # condition 1e7: inverted, but not regular
    assert _inverse_and_condition(ill)[1] == pytest.approx(1e7) and regular_inverse(ill) is None
    for n in (2, 3, 5):
        J = rng.standard_normal((n, n))
        J[-1] = 2.0 * J[0]
        J[-1, 0] = 2.0 * J[0, 0]  # exactly dependent rows
        J[:, -1] = 0.0
        assert _inverse_and_condition(J) == (None, np.inf) and regular_inverse(J) is None
    assert _inverse_and_condition(np.ones((2, 3))) == (None, np.inf)


@pytest.mark.parametrize("seed", range(3))
def test_stacked_one_norm_condition_equals_numpy_reductions(seed):
    """The stacked 1-norm condition (the batched fast-path test of rows and of the planner's
    self-check), added row by row, against numpy's reductions over axis −2 bit for bit — stacks of
    1 × 1 … 7 × 7 matrices over sixteen decades, with nan and ±inf entries — and against
    numpy.linalg.norm(·, 1) on finite ones."""
    from pmsing.feasibility.canonical import _one_norm_condition

    rng = np.random.default_rng(seed)
    for m in range(1, 8):
        n = int(rng.integers(1, 500))
        J = rng.standard_normal((n, m, m)) * 10.0 ** rng.uniform(-8, 8, (n, 1, 1))
        inverse = rng.standard_normal((n, m, m)) * 10.0 ** rng.uniform(-8, 8, (n, 1, 1))
        finite = _one_norm_condition(J, inverse)
        for i in rng.choice(n, min(n, 5), replace=False):
            assert finite[i] == pytest.approx(np.linalg.norm(J[i], 1) * np.linalg.norm(inverse[i], 1), rel=1e-15)
        J[rng.random(n) < 0.05, 0, -1] = np.nan
        J[rng.random(n) < 0.05, -1, 0] = np.inf
        inverse[rng.random(n) < 0.05, 0, 0] = -np.inf
        with np.errstate(invalid="ignore"):
            reference = np.abs(J).sum(axis=-2).max(axis=-1) * np.abs(inverse).sum(axis=-2).max(axis=-1)
            assert np.array_equal(_one_norm_condition(J, inverse), reference, equal_nan=True)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_slab_rows_of_repeated_blocks_equal_those_of_the_repeated_jacobians(seed):
    """slab_rows_arrays(..., repeats=k) inverts J once for k blocks of (a, c, g, limits): the same
    indices, rows and ratios as passing J repeated k times — with exactly singular and ill-conditioned
    J among the nodes (the per-node fallback and the condition test)."""
    from pmsing.feasibility.canonical import slab_rows_arrays

    rng = np.random.default_rng(seed)
    count, n, blocks = 40, 2, 3
    J = rng.normal(size=(count, n, n))
    J[3] = [[1.0, 2.0], [2.0, 4.0]]  # exactly singular: numpy's batched inverse raises
    J[7, 1] = J[7, 0] * (1 + 1e-13)  # ill-conditioned: off the fast path
    A, C, G = (rng.normal(size=(blocks * count, n)) for _ in range(3))
    lo = rng.uniform(-3.0, -1.0, size=(blocks * count, n))
    hi = rng.uniform(1.0, 3.0, size=(blocks * count, n))
    once = slab_rows_arrays(A, C, G, J, lo, hi, 50.0, repeats=blocks)
    tiled = slab_rows_arrays(A, C, G, np.tile(J, (blocks, 1, 1)), lo, hi, 50.0)
    assert np.array_equal(once[0], tiled[0]) and 3 not in once[0] % count and 7 not in once[0] % count
    assert np.array_equal(once[1], tiled[1]) and np.array_equal(once[2], tiled[2]) and once[3] == tiled[3]


@pytest.mark.parametrize("seed", range(3))
def test_stacked_regular_inverses_equal_one_by_one(seed):
    """regular_inverses (the batched controller law's test) against regular_inverse matrix by matrix:
    the same inverse bits where regular, the same regular/not decision — on stacks of random,
    ill-conditioned (1e7) and exactly singular 1 × 1 … 6 × 6 matrices; non-square stacks are never
    regular."""
    from pmsing.feasibility.canonical import regular_inverse, regular_inverses

    rng = np.random.default_rng(seed)
    for n in range(1, 7):
        J = rng.standard_normal((40, n, n)) * 10.0 ** rng.uniform(-3, 3, (40, 1, 1))
        J[5] = np.diag(np.r_[np.ones(n - 1), 1e-7]) if n > 1 else np.array([[1e-300]])
        J[9, :, -1] = 0.0  # exactly singular
        inverses, regular = regular_inverses(J)
        for k in range(J.shape[0]):
            alone = regular_inverse(J[k])
            assert bool(regular[k]) == (alone is not None)
            if alone is not None:
                assert np.array_equal(inverses[k], alone)
        assert not regular[9]
    inverses, regular = regular_inverses(np.ones((3, 2, 3)))
    assert not regular.any()


@pytest.mark.parametrize("seed", range(3))
def test_batched_modified_law_equals_one_state_at_a_time(seed):
    """modified_law_batch (the robust predictor's lockstep law) against modified_law on each state
    alone, bit for bit: τ, s̈ and feasibility, on random states of the leg pair's size with regular,
    ill-conditioned and singular J (the exact canonical form's branch) and states whose s̈ window is
    empty."""
    from pmsing.control import ControllerGains
    from pmsing.control.controllers import modified_law, modified_law_batch
    from pmsing.trajectory.profile import HermiteCurve

    rng = np.random.default_rng(seed)
    s_nodes = np.linspace(0.0, 1.0, 30)
    reference = HermiteCurve(s_nodes, 1.0 + rng.random(30), rng.standard_normal(30), np.arange(30.0), "ref")
    gains = ControllerGains()
    K, n = 25, 2
    s = rng.uniform(0, 1, K)
    sdot = rng.uniform(0, 3, K)
    r1, r2, e, edot, integral, b = (rng.standard_normal((K, n)) * scale
                                    for scale in (1.0, 1.0, 1e-3, 1e-2, 1e-5, 50.0))
    A = rng.standard_normal((K, n, n))
    M = A @ A.transpose(0, 2, 1) + np.eye(n)
    J = rng.standard_normal((K, n, n))
    J[3] = np.array([[1.0, 0.0], [0.0, 1e-8]])  # ill-conditioned: the canonical form's branch
    J[4] = np.array([[1.0, 2.0], [2.0, 4.0]])  # singular
    tau_min, tau_max = -np.array([500.0, 800.0]), np.array([600.0, 700.0])
    b[6] = 1e5  # no s̈ can hold it: the window is empty
    tau, sddot, feasible = modified_law_batch(gains, 40.0, reference, s.tolist(), sdot, r1, r2, e, edot, integral, M,
                                              b, J, tau_min, tau_max)
    assert not feasible[6] and feasible.sum() > K // 2
    for k in range(K):
        one = modified_law(gains, 40.0, reference, float(s[k]), float(sdot[k]), r1[k], r2[k], e[k], edot[k],
                           integral[k], M[k], b[k], J[k], tau_min, tau_max)
        assert np.array_equal(one[0], tau[k]) and one[1] == sddot[k] and one[2] == feasible[k], k
