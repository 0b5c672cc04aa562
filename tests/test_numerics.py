"""pmsing's own Brent root finder and minimiser and its pivoted-QR row selection, against scipy's
implementations (an independent reference) over many random problems and several seeds."""

from __future__ import annotations

import math
import os
import platform
import sys

import numpy as np
import pytest
import scipy.linalg
import scipy.optimize

from pmsing.brent import BracketError, NotConvergedError, find_root, minimize_bounded
from pmsing.linalg import independent_rows, square_solve

from conftest import ROOT


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_find_root_matches_scipy_brentq(seed):
    rng = np.random.default_rng(seed)
    evaluations = []
    for _ in range(200):
        a, b, c, shift = rng.uniform(-3, 3, 4)
        kind = rng.integers(4)

        def f(x, a=a, b=b, c=c, shift=shift, kind=kind):
            if kind == 0:
                return x ** 3 + a * x ** 2 + b * x + c
            if kind == 1:
                return math.sin(3 * x + a) + 0.3 * x - shift
            if kind == 2:
                return math.exp(x) - 2.0 - a * a
            return math.tanh(5 * (x - shift)) + 0.01 * b

        lo, hi = -4.0, 4.0
        if f(lo) * f(hi) >= 0:
            continue
        count = [0]

        def counted(x):
            count[0] += 1
            return f(x)

        ours = find_root(counted, lo, hi, xtol=1e-12)
        theirs = scipy.optimize.brentq(f, lo, hi, xtol=1e-12)
        assert abs(f(ours)) < 1e-9
        # Both find a root within tolerance; on the same bracket Brent's iteration finds the same one.
        assert abs(ours - theirs) <= 1e-9, (kind, ours, theirs)
        evaluations.append(count[0])
    assert evaluations and np.median(evaluations) <= 15  # superlinear, not bisection (≈ 43 steps)


def test_find_root_edge_cases():
    assert find_root(lambda x: x, 0.0, 1.0) == 0.0  # a root at an end
    with pytest.raises(BracketError):
        find_root(lambda x: x * x + 1, -1.0, 1.0)
    with pytest.raises(BracketError):
        find_root(lambda x: float("nan") if x > 0.3 else -1.0, 0.0, 1.0)
    with pytest.raises(NotConvergedError):
        find_root(lambda x: x - 1e-3, -1.0, 1.0, xtol=1e-15, maxiter=2)
    assert isinstance(BracketError("x"), ValueError)  # callers that caught scipy's ValueError still do


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_minimize_bounded_matches_scipy(seed):
    rng = np.random.default_rng(seed)
    for _ in range(150):
        centre, width, a = rng.uniform(-1, 1), rng.uniform(0.2, 2), rng.uniform(0, 1)

        def f(x, centre=centre, width=width, a=a):
            return (x - centre) ** 2 / width + a * math.cos(2 * x) * 0.05

        ours_x, ours_f = minimize_bounded(f, -2.0, 2.0, xatol=1e-10)
        theirs = scipy.optimize.minimize_scalar(f, bounds=(-2.0, 2.0), method="bounded", options={"xatol": 1e-10})
        assert abs(ours_f - f(ours_x)) == 0.0
        assert ours_f <= theirs.fun + 1e-12 and abs(ours_x - theirs.x) < 1e-6


def test_minimize_bounded_at_an_end():
    x, fx = minimize_bounded(lambda x: x, 0.0, 1.0, xatol=1e-8)
    assert 0 < x < 1e-6 and fx == x


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_independent_rows_match_scipy_pivoted_qr(seed):
    rng = np.random.default_rng(seed)
    for _ in range(40):
        m, n = rng.integers(2, 13), rng.integers(2, 13)
        rank = int(rng.integers(1, min(m, n) + 1))
        K = rng.normal(size=(m, rank)) @ rng.normal(size=(rank, n))
        K[rng.integers(m)] *= 1e-3  # uneven row norms exercise the pivoting
        ours_rank, ours_rows = independent_rows(K, 1e-9)
        _, R, pivots = scipy.linalg.qr(K.T, mode="economic", pivoting=True)
        diagonal = np.abs(np.diag(R))
        theirs_rank = int(np.sum(diagonal > 1e-9 * max(diagonal[0], 1.0)))
        assert ours_rank == theirs_rank == rank
        assert np.array_equal(ours_rows, np.sort(pivots[:rank]))
        assert np.linalg.matrix_rank(K[ours_rows]) == rank


def test_square_solve_and_singular_matrix():
    A = np.array([[2.0, 1.0], [1.0, 3.0]])
    assert np.allclose(square_solve(A, np.eye(2)) @ A, np.eye(2), atol=1e-15)
    assert square_solve(np.array([[1.0, 2.0], [2.0, 4.0]]), np.eye(2)) is None


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_max_abs_matches_numpy_and_keeps_every_nan(seed):
    """linalg.max_abs (the model's per-state bound checks) against numpy's reduction on random arrays
    of several shapes, and nan wherever a nan sits (Python's max alone drops it unless it is first)."""
    from pmsing.linalg import max_abs

    rng = np.random.default_rng(seed)
    for shape in [(1,), (3,), (4, 4), (2, 3, 2)]:
        values = rng.normal(scale=10.0, size=shape)
        assert max_abs(values) == np.abs(values).max()
        for k in range(values.size):
            poisoned = values.copy().reshape(-1)
            poisoned[k] = np.nan
            assert np.isnan(max_abs(poisoned.reshape(shape)))
    assert max_abs(np.zeros(0)) == 0.0


def test_gc_paused_restores_the_collectors_state():
    """verify/plan pause the cyclic collector for the call only: on again after a return and after an
    exception, and left off if the caller had it off."""
    import gc

    from pmsing.gc_pause import gc_paused

    seen = []

    @gc_paused
    def work(fail: bool):
        seen.append(gc.isenabled())
        if fail:
            raise RuntimeError("boom")
        return 1

    assert gc.isenabled()
    assert work(False) == 1 and gc.isenabled()
    with pytest.raises(RuntimeError):
        work(True)
    assert gc.isenabled() and seen == [False, False]
    gc.disable()
    try:
        work(False)
        assert not gc.isenabled()
    finally:
        gc.enable()


@pytest.mark.skipif(not sys.platform.startswith("linux") or platform.libc_ver()[0] != "glibc",
                    reason="glibc's mallopt only")
def test_the_first_verification_asks_glibc_to_keep_freed_memory():
    """The first verification or plan of a process asks glibc (mallopt) once to keep freed memory —
    and leaves the allocator alone with PMSING_KEEP_MEMORY=0 (any other value, hostile text too, is
    read as on) —, in fresh interpreters; each prints
    the module's state before and after a thesis path's verification. Asked afresh, glibc's
    mallopt accepts the two settings (it returns 1)."""
    import subprocess

    script = ("import pmsing.heap as h\n"
              "from pmsing.model import load_robot\n"
              "from pmsing.path import load_path\n"
              "from pmsing.analysis.verdict import verify_path\n"
              "before = dict(h._state)\n"
              "verify_path(load_robot('robots/planar_2rpr.urdf'), load_path('thesis:2'), 200)\n"
              "print(before, h._state, h._tune())\n")
    outputs = {}
    for keep in ("1", "0", " 0 ", "no\u00e9;rm -rf /"):  # (only "0", spaces aside, turns it off; any other text is inert)
        result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120,
                                cwd=ROOT, env={**os.environ, "PMSING_KEEP_MEMORY": keep})
        assert result.returncode == 0, result.stderr
        outputs[keep] = result.stdout.strip()
    assert outputs["1"] == outputs["no\u00e9;rm -rf /"] == "{} {'done': True} True"
    assert outputs["0"] == outputs[" 0 "] == "{} {'done': False} False"


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_rows_with_one_J_at_every_node_equal_each_node_alone(seed):
    """The stacked rows where every node has the same J (inverted once; J = I taken as it is)
    against rows_at at each node on its own (its own inverse and product): the same P and q — for a
    random regular J, the identity, repeated blocks of nodes, and a singular J (no fast rows)."""
    from pmsing.feasibility.canonical import rows_at, rows_at_arrays, slab_rows_arrays

    rng = np.random.default_rng(seed)
    n, count = int(rng.integers(1, 7)), 40
    tau_max = rng.uniform(0.5, 5.0, n)
    tau_min = -rng.uniform(0.5, 5.0, n)
    a, c, g = (rng.standard_normal((2 * count, n)) * 10.0 ** rng.uniform(-2, 2) for _ in range(3))
    regular = rng.standard_normal((n, n)) + n * np.eye(n)
    for J_one in (regular, np.eye(n)):
        for J in (np.broadcast_to(J_one, (count, n, n)), np.repeat(J_one[None], count, axis=0)):
            rows = rows_at_arrays(a[:count], c[:count], g[:count], J, tau_min, tau_max, 7.0)
            for i, one in enumerate(rows):
                alone = rows_at(a[i], c[i], g[i], J_one.copy(), tau_min, tau_max, 7.0)
                assert np.array_equal(one.P, alone.P) and np.array_equal(one.q, alone.q), (i, J_one)
                assert one.sigma_ratio == alone.sigma_ratio and not one.singular
            idx, P, q, ratios = slab_rows_arrays(a, c, g, J, tau_min, tau_max, 7.0, repeats=2)
            assert idx.tolist() == list(range(2 * count))
            for i in range(2 * count):
                alone = rows_at(a[i], c[i], g[i], J_one.copy(), tau_min, tau_max, 7.0)
                assert np.array_equal(P[i], alone.P) and np.array_equal(q[i], alone.q)
    singular = np.zeros((n, n))
    idx, P, q, ratios = slab_rows_arrays(a[:count], c[:count], g[:count], np.broadcast_to(singular, (count, n, n)),
                                         tau_min, tau_max, 7.0)
    assert idx.size == 0 and P.shape == (0, 2 * n + 4, 2)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_forces_with_identity_J_are_the_required_forces(seed):
    """J = I (a fully actuated open chain in joint coordinates): τ = f exactly and the excess is the
    largest bound violation, computed here by hand; a regular non-identity J solves J τ = f."""
    from pmsing.trajectory.check import forces_for

    rng = np.random.default_rng(seed)
    n, count = int(rng.integers(1, 7)), 500
    f = rng.standard_normal((count, n)) * 3.0
    tau_min, tau_max = -rng.uniform(0.5, 3.0, n), rng.uniform(0.5, 3.0, n)
    excess, unproducible, tau = forces_for(f, np.broadcast_to(np.eye(n), (count, n, n)), tau_min, tau_max)
    assert np.array_equal(tau, f) and not np.shares_memory(tau, f) and np.all(unproducible == 0)
    by_hand = [max(0.0, max(max(x - hi, lo - x) for x, lo, hi in zip(row, tau_min, tau_max))) for row in f.tolist()]
    assert excess.tolist() == by_hand
    J = rng.standard_normal((n, n)) + n * np.eye(n)
    _, _, tau = forces_for(f, np.broadcast_to(J, (count, n, n)), tau_min, tau_max)
    assert np.allclose(tau @ J.T, f, rtol=0, atol=1e-12 * (1 + np.abs(f).max()))


def test_same_throughout_and_is_identity():
    """The one-matrix-at-every-node test the samplers, rows, forces and singular positions share."""
    from pmsing.linalg import is_identity, same_throughout

    J = np.arange(4.0).reshape(2, 2)
    assert same_throughout(np.broadcast_to(J, (5, 2, 2))) and same_throughout(np.repeat(J[None], 5, axis=0))
    stack = np.repeat(J[None], 5, axis=0)
    stack[3, 1, 0] = np.nextafter(stack[3, 1, 0], 9.0)
    assert not same_throughout(stack)
    stack[3, 1, 0] = J[1, 0]
    stack[:, 0, 0] = np.nan  # nan ≠ nan: not one matrix (its inverse would be nan anyway)
    assert not same_throughout(stack) and not same_throughout(np.zeros((0, 2, 2)))
    assert is_identity(np.eye(3)) and not is_identity(np.eye(3) * (1 + 1e-16) + 1e-300) and not is_identity(J)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_sampled_nodes_read_their_rows_of_the_batch(planar, seed):
    """A sampled node's fields, taken from the batch's arrays when first read: the rows of the
    stacked arrays, the same object on every read, close to the node evaluated alone (a second
    computation: its own kinematics and products); pickled as a plain PathCoefficients with its own
    copies; an unknown attribute is still an AttributeError."""
    import dataclasses
    import pickle

    from pmsing.path import load_path
    from pmsing.path_dynamics import PathCoefficients, PathDynamics

    rng = np.random.default_rng(seed)
    path = load_path(f"thesis:{int(rng.choice([1, 2, 3, 5]))}")
    dynamics = PathDynamics(planar, path)
    s = np.sort(rng.uniform(path.s_start, path.s_end, 25))
    nodes = dynamics.sample(s)
    from pmsing.trajectory.check import CoefficientCache

    assert nodes.field("s").tolist() == [c.s for c in nodes] and nodes.field("side").tolist() == [0] * len(nodes)
    carried, plain = CoefficientCache(dynamics), CoefficientCache(dynamics)
    carried.add(nodes), plain.add(list(nodes))  # (the carried s and side, or each node's)
    assert carried._store == plain._store and carried._keys == plain._keys == sorted(s.tolist())
    for k in rng.permutation(len(nodes)).tolist():
        node = nodes[k]
        assert node.s == s[k] and node.side == 0
        for name in ("a", "c", "g", "J"):
            assert np.array_equal(getattr(node, name), nodes.stacked[name][k])
        assert node.a is node.a and node.J is node.J and node.q is node.q
        alone = dynamics.at(float(s[k]), 0, node.q)
        for f in dataclasses.fields(PathCoefficients)[2:]:
            mine, theirs = getattr(node, f.name), getattr(alone, f.name)
            if theirs is None:  # (Φ, q̈_d: kept by the batch; the single evaluation may leave them out)
                assert mine.shape == (planar.model.nv, planar.task.dim) or mine.shape == (planar.model.nv,)
                continue
            assert np.allclose(mine, theirs, rtol=1e-9, atol=1e-9 * (1 + np.abs(theirs).max())), f.name
        copy = pickle.loads(pickle.dumps(node))
        assert type(copy) is PathCoefficients and copy.s == node.s
        assert all(np.array_equal(getattr(copy, f.name), getattr(node, f.name)) for f in dataclasses.fields(copy)[2:])
        assert not np.shares_memory(copy.a, nodes.stacked["a"])
        assert not hasattr(node, "b_c_cache")
        with pytest.raises(dataclasses.FrozenInstanceError):
            node.a = None


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_batch_rows_and_replaced_rows_keep_their_arrays(seed):
    """batch_rows: each node's rows as fast_rows makes them; with_replaced: the items replaced and the
    carried arrays with those nodes' rows (equal to stacking the items again), the original intact;
    a replacement without arrays drops them."""
    import pickle

    from pmsing.feasibility.canonical import Rows, batch_rows, fast_rows
    from pmsing.stacked_list import StackedList, with_replaced

    rng = np.random.default_rng(seed)
    count, m = int(rng.integers(3, 40)), 2 * int(rng.integers(1, 7)) + 4
    P, q = rng.standard_normal((count, m, 2)), rng.standard_normal((count, m))
    ratios = rng.uniform(0, 1, count).tolist()
    rows = batch_rows(P, q, ratios)
    for k in range(count):
        plain = fast_rows(P[k], q[k], False, ratios[k])
        assert np.array_equal(rows[k].P, plain.P) and np.array_equal(rows[k].q, plain.q)
        assert rows[k].sigma_ratio == plain.sigma_ratio and rows[k].singular is False and rows[k].exact is None
    assert type(pickle.loads(pickle.dumps(rows[0]))) is Rows
    changed = sorted(rng.choice(count, int(rng.integers(1, count)), replace=False).tolist())
    fresh = batch_rows(rng.standard_normal((len(changed), m, 2)), rng.standard_normal((len(changed), m)),
                       rng.uniform(0, 1, len(changed)).tolist())
    before = P.copy()
    merged = with_replaced(rows, changed, fresh)
    assert [merged[k] is (fresh[changed.index(k)] if k in changed else rows[k]) for k in range(count)] == [True] * count
    for name in ("P", "q", "sigma_ratio"):
        assert np.array_equal(merged.field(name), np.array([getattr(r, name) for r in merged]))
    assert np.array_equal(rows.field("P"), before) and len(rows) == count
    assert with_replaced(rows, changed, list(fresh)).stacked is None
    same = with_replaced(rows, [], [])
    assert isinstance(same, StackedList) and same is not rows and np.array_equal(same.field("q"), q)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_rows_at_with_the_last_inverse_kept(seed):
    """rows_at keeps the last J's inverse: the rows are those of a fresh inversion whether J repeats,
    alternates with another, or is the same array changed in place (bytes, not identity, decide)."""
    import pmsing.feasibility.canonical as canonical

    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 7))
    tau_min, tau_max = -rng.uniform(0.5, 5.0, n), rng.uniform(0.5, 5.0, n)
    J = rng.standard_normal((n, n)) + n * np.eye(n)
    other = rng.standard_normal((n, n)) + n * np.eye(n)

    def fresh(a, c, g, J):
        canonical._last_inverse = None
        return canonical.rows_at(a, c, g, J, tau_min, tau_max, 5.0)

    for step in range(12):
        a, c, g = (rng.standard_normal(n) for _ in range(3))
        if step % 4 == 3:
            J[rng.integers(n), rng.integers(n)] += 0.25  # the same array, other values
        matrix = other if step % 3 == 1 else J
        kept = canonical.rows_at(a, c, g, matrix, tau_min, tau_max, 5.0)
        again = fresh(a, c, g, matrix.copy())
        assert np.array_equal(kept.P, again.P) and np.array_equal(kept.q, again.q)
        assert kept.sigma_ratio == again.sigma_ratio


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_forces_with_the_last_shared_J_kept(seed):
    """forces_for keeps the inverse of the last J shared by every sample: the forces and excess equal a
    fresh inversion's whether that J repeats, alternates with another, is changed in place, or is
    singular (the SVD path then, both times)."""
    import pmsing.feasibility.canonical as canonical
    import pmsing.trajectory.check as check

    rng = np.random.default_rng(seed)
    n, count = int(rng.integers(1, 7)), 30
    tau_min, tau_max = -rng.uniform(0.5, 3.0, n), rng.uniform(0.5, 3.0, n)
    J = rng.standard_normal((n, n)) + n * np.eye(n)
    other, singular = rng.standard_normal((n, n)) + n * np.eye(n), np.zeros((n, n))
    for step in range(12):
        f = rng.standard_normal((count, n)) * 3.0
        if step % 4 == 3:
            J[rng.integers(n), rng.integers(n)] += 0.25  # the same array, other values
        matrix = (other, J, singular)[step % 3]
        kept = check.forces_for(f, np.broadcast_to(matrix, (count, n, n)), tau_min, tau_max)
        canonical._last_inverse = None
        fresh = check.forces_for(f, np.repeat(matrix[None].copy(), count, axis=0), tau_min, tau_max)
        for a, b in zip(kept, fresh):
            assert np.array_equal(a, b)
