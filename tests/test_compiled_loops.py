"""The compiled loops (``pmsing.analysis._curve_walk``: boundary-curve steps; ``_controllable``: the
controllable sets; ``_stencil``: the coefficient interpolant's sums; ``_velocity_limits``: the nodes'
ṡ² limits) against the pure-Python loops.

The extensions are optional at install time (no compiler: they are skipped); these tests require them
built — a silently failed build would otherwise only show as lost speed — unless the environment
asks for pure Python (``PMSING_PURE_PYTHON=1``). The reference for every comparison is the Python
loop itself, run with the extension switched off: the two must agree bit for bit.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from pmsing.analysis import compiled
from pmsing.analysis.verdict import verify_dynamics
from pmsing.feasibility.canonical import FEASIBILITY_SLACK, Rows, SddotTable
from pmsing.path import load_path
from pmsing.path_dynamics import PathDynamics
from pmsing.trajectory.time_optimal import plan_time_optimal
from pmsing.uncertainty import parse_uncertainty
from pmsing.uncertainty.robust_sets import RobustPathDynamics

from conftest import ROOT

pytestmark = pytest.mark.skipif(bool(os.environ.get("PMSING_PURE_PYTHON")), reason="pure Python asked for")


def test_the_extension_is_built():
    assert compiled.walk is not None and compiled.interval is not None and compiled.intervals is not None, (
        "pmsing.analysis._curve_walk was not built (pip install -e . needs a C compiler)")


def _same(a, b) -> bool:
    return a.shape == b.shape and np.array_equal(a, b, equal_nan=True)


def _curves(result):
    return [(c.type, c.end_reason, c.end_s, c.s, c.sdot, c.sddot, c.order) for c in result.boundary_curves]


def _assert_same_curves(mine, reference):
    assert len(mine) == len(reference)
    for a, b in zip(mine, reference):
        assert a[:3] == b[:3]
        for x, y in zip(a[3:], b[3:]):
            assert _same(x, y)


def _both(monkeypatch, compute):
    """compute() with the compiled steps, then with the Python loop alone."""
    native = compute()
    monkeypatch.setattr(compiled, "walk", None)
    python = compute()
    monkeypatch.undo()
    return native, python


@pytest.mark.parametrize("spec", ["thesis:1", "thesis:2", "thesis:4", "thesis:5"])
def test_verdict_curves_equal_the_python_loop(planar, monkeypatch, spec):
    path = load_path(spec)
    native, python = _both(monkeypatch, lambda: verify_dynamics(PathDynamics(planar, path), 400))
    assert native.trackable == python.trackable and native.reason == python.reason
    _assert_same_curves(_curves(native), _curves(python))
    assert len(native.boundary_curves) >= 2


@pytest.mark.parametrize("robot_name, spec, margin", [
    ("planar", "thesis:3", 0.0),
    ("planar", "thesis:2", 0.25),
    ("planar", str(ROOT / "robots/paths/planar_away_from_singularity.yaml"), 0.0),
    ("stewart", str(ROOT / "robots/paths/stewart_through_singularity.yaml"), 0.1),
])
def test_time_optimal_plans_equal_the_python_loop(request, monkeypatch, robot_name, spec, margin):
    """Whole plans, repair rounds (reused curves, sliding gap curves) included."""
    robot = request.getfixturevalue(robot_name)
    path = load_path(spec)
    native, python = _both(monkeypatch, lambda: plan_time_optimal(robot, path, 300, margin))
    for name in ("s", "sdot", "sddot"):
        assert _same(getattr(native, name), getattr(python, name))
    assert native.meta["check"] == python.meta["check"]


def test_robust_curves_with_sqrt_rows_equal_the_python_loop(planar, monkeypatch):
    """Damping intervals give rows with a √w term (SddotTable's exact query)."""
    uset = parse_uncertainty({"mass_scale": [1.0, 1.15], "damping": {"revolute": [0, 3], "prismatic": [0, 6]}})
    path = load_path("thesis:3")
    native, python = _both(monkeypatch, lambda: verify_dynamics(RobustPathDynamics(planar, path, uset), 300,
                                                                reachability=False))
    assert any(r.exact is not None for r in native.plane.rows)
    _assert_same_curves(_curves(native), _curves(python))


def _random_rows(rng, exact: bool) -> Rows:
    m = int(rng.integers(0, 9))
    P = rng.normal(size=(m, 2))
    P[rng.random(m) < 0.2, 0] = 0.0  # α = 0 rows
    P[rng.random(m) < 0.1, 0] = 1e-13  # below the coefficient tolerance
    q = rng.normal(size=m) * rng.choice([1e-3, 1.0, 1e3])
    if m and rng.random() < 0.1:
        q[0] = rng.choice([np.inf, -np.inf, np.nan])
    extra = None
    if exact:
        k = int(rng.integers(1, 7))
        Pe = rng.normal(size=(k, 2))
        Pe[rng.random(k) < 0.2, 0] = 0.0
        extra = (Pe, rng.normal(size=k), rng.normal(size=k))
    return Rows(P, q, False, 1.0, extra)


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_the_compiled_query_equals_the_table(seed):
    """Random rows of mixed counts (α > 0, < 0, = 0, empty classes, ±inf and nan right-hand sides,
    √w rows), queried at w < 0, 0, ordinary, huge and nan: the same floats as SddotTable's query."""
    rng = np.random.default_rng(seed)
    rows = [_random_rows(rng, exact=rng.random() < 0.3) for _ in range(60)]
    table = SddotTable(rows)
    layout = table.native_layout()
    queries = 0
    for k in range(len(rows)):
        for w in [-1e-3, 0.0, -0.0, 1e-12, float(rng.random()), float(10 * rng.random()), 1e300, math.nan,
                  math.inf]:
            expected = table(k, w)
            got = compiled.interval(*layout, k, w, FEASIBILITY_SLACK)
            assert _same(np.array(got), np.array(expected, dtype=float)), (k, w, got, expected)
            queries += 1
    assert queries == 60 * 9


def test_inconsistent_arguments_are_refused():
    table = SddotTable([Rows(np.array([[1.0, 0.0]]), np.array([1.0]), False, 1.0)])
    entries, offset, counts, exact = table.native_layout()
    with pytest.raises(ValueError):
        compiled.interval(entries, offset, counts, exact, 1, 0.0, FEASIBILITY_SLACK)
    with pytest.raises(ValueError):
        compiled.interval(entries, offset, np.array([[0, 0, 5]], dtype=np.intc), exact, 0, 0.0, FEASIBILITY_SLACK)
    with pytest.raises(TypeError):
        compiled.interval(entries.astype(np.float32), offset, counts, exact, 0, 0.0, FEASIBILITY_SLACK)
    s = np.array([0.0])
    with pytest.raises(ValueError):
        compiled.walk(entries, offset, counts, exact, s, s, s, 0, 0.0, 0, 0, 2, 1, FEASIBILITY_SLACK, 1e-9,
                        [], [], [], [])


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_the_compiled_queries_at_many_pairs_equal_the_numpy_loop(monkeypatch, seed):
    """SddotTable.many (the switching-point grid, the s-axis regions): the compiled queries at many
    (node, ṡ²) pairs against the numpy loop with the extension off, bit for bit — random non-empty
    rows as above (√w rows, ±inf and nan right-hand sides, empty classes), nodes repeated and in any order,
    w < 0, ±0, ordinary, huge, inf and nan."""
    rng = np.random.default_rng(seed)
    rows = [_random_rows(rng, exact=rng.random() < 0.3) for _ in range(90)]
    rows = [r for r in rows if r.P.shape[0]][:60]  # (a plane's rows always hold the bound rows)
    nodes = rng.integers(0, len(rows), 600)
    w = rng.choice([-1e-3, 0.0, -0.0, 1e-12, 0.5, 7.0, 1e300, math.nan, math.inf], 600)
    w[::3] = rng.random(200) * 10.0
    compiled_lo, compiled_hi = SddotTable(rows).many(nodes, w)
    monkeypatch.setattr(compiled, "intervals", None)
    numpy_lo, numpy_hi = SddotTable(rows).many(nodes, w)
    assert _same(compiled_lo, numpy_lo) and _same(compiled_hi, numpy_hi)
    assert (~np.isnan(numpy_lo)).sum() > 100 and np.isnan(numpy_lo).sum() > 10  # (both kinds of answers)


def test_the_queries_at_many_pairs_refuse_inconsistent_arguments():
    table = SddotTable([Rows(np.array([[1.0, 0.0]]), np.array([1.0]), False, 1.0)])
    layout = table.native_layout()
    out = np.empty(1), np.empty(1)
    with pytest.raises(ValueError):
        compiled.intervals(*layout, np.array([1]), np.zeros(1), FEASIBILITY_SLACK, *out)
    with pytest.raises(ValueError):
        compiled.intervals(*layout, np.array([0, 0]), np.zeros(1), FEASIBILITY_SLACK, *out)
    with pytest.raises(TypeError):
        compiled.intervals(*layout, np.array([0], dtype=np.int32), np.zeros(1), FEASIBILITY_SLACK, *out)
    with pytest.raises(ValueError):
        compiled.intervals(layout[0], layout[1], np.array([[0, 0, 5]], dtype=np.intc), layout[3], np.array([0]),
                           np.zeros(1), FEASIBILITY_SLACK, *out)


# --- the compiled controllable-set recursion (``_controllable``) ---------------------------------

def _sets(plane, monkeypatch):
    from pmsing.analysis.reachability import controllable_sets

    native = controllable_sets(plane)
    monkeypatch.setattr(compiled, "recurse", None)
    python = controllable_sets(plane)
    monkeypatch.undo()
    return native, python


def test_the_recursion_extension_is_built():
    assert compiled.recurse is not None, "pmsing.analysis._controllable was not built"


@pytest.mark.parametrize("spec", ["thesis:1", "thesis:2", "thesis:4", "thesis:6"])
@pytest.mark.parametrize("robust", [False, True])
def test_controllable_sets_equal_the_python_loop(planar, monkeypatch, spec, robust):
    from pmsing.analysis.phase_plane import build_phase_plane

    path = load_path(spec)
    uset = parse_uncertainty({"mass_scale": [1.0, 1.15], "damping": {"revolute": [0, 3], "prismatic": [0, 6]}})
    dynamics = RobustPathDynamics(planar, path, uset) if robust else PathDynamics(planar, path)
    plane = build_phase_plane(dynamics, 300, singular_refinement=50)
    native, python = _sets(plane, monkeypatch)
    for x, y in zip(native, python):
        assert _same(x, y)
    assert np.isfinite(native[0]).sum() > 50  # (the recursion ran over many nodes)


class _Plane:
    """What controllable_sets reads of a phase plane, from given rows."""

    def __init__(self, s, rows, admissible):
        self.s, self.rows, self.admissible = s, rows, admissible
        self.w_min = np.zeros(s.size)

    def __len__(self):
        return self.s.size


@pytest.mark.filterwarnings("ignore:invalid value:RuntimeWarning")  # (the ±inf rows, on purpose)
@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_controllable_sets_on_random_rows_equal_the_python_loop(monkeypatch, seed):
    """Random polygons of varying row counts around a feasible core (so the recursion runs far),
    some with ±inf right-hand sides (NaN combinations: the nodes the compiled loop hands back to
    Python, which hands them to numpy), and an inadmissible node in one case."""
    rng = np.random.default_rng(seed)
    n = 200
    s = np.cumsum(rng.uniform(0.001, 0.02, n))
    rows = []
    for k in range(n):
        m = int(rng.integers(2, 9))
        angles = rng.uniform(0, 2 * np.pi, m)
        P = np.column_stack([np.cos(angles), np.sin(angles)])
        P[rng.random(m) < 0.15, 0] = 0.0
        q = rng.uniform(0.5, 3.0, m) + np.abs(P[:, 1]) * 2.0  # w ≈ 1, u ≈ 0 inside
        if k < 40 and rng.random() < 0.1:  # near the start, after a long recursion: ±inf rows
            q[0], q[-1] = np.inf, -np.inf if rng.random() < 0.5 else np.inf
        rows.append(Rows(P, q, False, 1.0))
    admissible = np.ones(n, dtype=bool)
    if seed == 4:
        admissible[n // 3] = False
    native, python = _sets(_Plane(s, rows, admissible), monkeypatch)
    for x, y in zip(native, python):
        assert _same(x, y)
    assert np.isfinite(native[0]).sum() >= n // 2 - 40  # (the recursion ran far before any inf row)


def test_the_recursion_refuses_inconsistent_arguments():
    out = np.full(3, np.nan)
    P, q = np.zeros((3, 2)), np.zeros(3)
    offset = np.array([0, 1, 2, 3], dtype=np.intc)
    s, admissible = np.arange(3.0), np.ones(3, dtype=np.int8)
    with pytest.raises(ValueError):
        compiled.recurse(P, q, offset, s, admissible, 2, 0.0, 0.0, out, out, 1e-12, 1e-9)  # no node i + 1
    with pytest.raises(ValueError):
        compiled.recurse(P, q, np.array([0, 2, 1, 3], dtype=np.intc), s, admissible, 1, 0.0, 0.0, out, out,
                           1e-12, 1e-9)
    with pytest.raises((TypeError, ValueError, BufferError)):
        compiled.recurse(P, q, offset, s, admissible, 1, 0.0, 0.0, out.astype(np.float32), out, 1e-12, 1e-9)


def test_version_says_whether_the_compiled_loops_run():
    import subprocess
    import sys

    from pmsing import __version__

    def version(**env):
        result = subprocess.run([sys.executable, "-m", "pmsing", "--version"], capture_output=True, text=True,
                                timeout=60, env={**os.environ, **env})
        assert result.returncode == 0 and result.stderr == ""
        return result.stdout.strip()

    assert version() == (f"pmsing {__version__} (compiled loops: boundary curves, controllable sets, interpolation, "
                         "velocity limits, control law, trajectory timing, force checks)")
    assert "pure Python" in version(PMSING_PURE_PYTHON="1")


def test_the_stencil_extension_is_built():
    assert compiled.stencil_sum is not None, "pmsing.analysis._stencil was not built"


@pytest.mark.filterwarnings("ignore:invalid value:RuntimeWarning")  # (the ±inf entries, on purpose)
@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_stencil_sums_equal_numpy(monkeypatch, seed):
    """The compiled stencil sums against the numpy fallback, bit for bit: random tables over twelve
    decades with ±inf and nan entries, 1 … 40 columns, random (repeated) node indices and weights;
    and the interpolant's whole evaluate on a thesis plane either way."""
    from pmsing.analysis.phase_plane import build_phase_plane
    from pmsing.path_dynamics import interpolation
    from pmsing.path_dynamics.interpolation import from_plane

    rng = np.random.default_rng(seed)
    for columns in (1, 2, 7, 18, 40):
        table = rng.standard_normal((50, columns)) * 10.0 ** rng.uniform(-6, 6, (50, columns))
        table.flat[rng.integers(0, table.size, 5)] = [np.inf, -np.inf, np.nan, 0.0, -0.0]
        nodes = rng.integers(0, 50, (300, 4))
        weights = rng.standard_normal((300, 4))
        weights[:5] = [1.0, 0.0, 0.0, 0.0]
        native = interpolation._stencil_sums(weights, nodes, table)
        monkeypatch.setattr(compiled, "stencil_sum", None)
        python = interpolation._stencil_sums(weights, nodes, table)
        monkeypatch.undo()
        assert _same(native, python), columns
    planar_path = load_path("thesis:5")
    from pmsing.model import load_robot

    planar = load_robot(ROOT / "robots" / "planar_2rpr.urdf")
    interpolant = from_plane(build_phase_plane(PathDynamics(planar, planar_path), 300))
    points = np.sort(rng.uniform(planar_path.s_start, planar_path.s_end, 2000))
    native = interpolant.evaluate(points)
    monkeypatch.setattr(compiled, "stencil_sum", None)
    python = interpolant.evaluate(points)
    monkeypatch.undo()
    for x, y in zip(native, python):
        assert _same(np.asarray(x), np.asarray(y))


def test_stencil_sums_refuse_inconsistent_arguments():
    table, out = np.zeros((5, 3)), np.zeros((4, 3))
    weights, nodes = np.zeros((4, 4)), np.zeros((4, 4), dtype=np.dtype("l"))
    compiled.stencil_sum(weights, nodes, table, out, 3)
    with pytest.raises(IndexError):
        compiled.stencil_sum(weights, nodes + 5, table, out, 3)
    with pytest.raises(ValueError):
        compiled.stencil_sum(weights, nodes, table, np.zeros((3, 3)), 3)
    with pytest.raises(TypeError):
        compiled.stencil_sum(weights.astype(np.float32), nodes, table, out, 3)
    with pytest.raises((TypeError, ValueError, BufferError)):
        compiled.stencil_sum(weights, nodes, table, out[::2], 3)


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_stencil_weights_equal_numpy(monkeypatch, seed):
    """The compiled stencils (nodes and Lagrange weights) against the numpy loop, bit for bit: random
    nodes on pieces split by breakpoints (left and right limits at each), queries inside, at and
    beyond the nodes, at the breakpoints from either side, and nan."""
    from pmsing.path_dynamics.interpolation import CoefficientInterpolant

    class Node:
        pass

    assert compiled.stencil_weights is not None, "pmsing.analysis._stencil was not built"
    rng = np.random.default_rng(seed)
    count = int(rng.integers(8, 400))
    s = np.sort(rng.uniform(0.0, 3.0, count)) * 10.0 ** rng.uniform(-3, 3)
    breakpoints = sorted(rng.choice(s[4:-4], size=int(rng.integers(0, 3)), replace=False).tolist())
    side = np.concatenate([np.zeros(count, dtype=int), -np.ones(len(breakpoints), dtype=int)])
    s = np.concatenate([s, breakpoints])
    order = np.lexsort((side, s))  # (a breakpoint's left limit first)
    s, side = s[order], side[order]
    nodes = []
    for _ in s:
        node = Node()
        node.a, node.c, node.g, node.J = (rng.standard_normal(2), rng.standard_normal(2), rng.standard_normal(2),
                                          rng.standard_normal((2, 2)))
        nodes.append(node)
    interpolant = CoefficientInterpolant(s, side, nodes, breakpoints, np.ones(s.size))
    points = np.concatenate([rng.uniform(s[0] - 0.1, s[-1] + 0.1, 3000), s, breakpoints, [np.nan]])
    sides = np.where(rng.random(points.size) < 0.3, -1, 0)
    native = interpolant._stencils(points, sides)
    monkeypatch.setattr(compiled, "stencil_weights", None)
    python = interpolant._stencils(points, sides)
    monkeypatch.undo()
    assert np.array_equal(native[0], python[0]) and _same(native[1], python[1])


def test_stencil_weights_refuse_inconsistent_arguments():
    s, points = np.arange(6.0), np.array([0.5, 2.5])
    first, last = np.zeros(2, dtype=np.dtype("l")), np.full(2, 5, dtype=np.dtype("l"))
    nodes, weights = np.empty((2, 4), dtype=np.dtype("l")), np.empty((2, 4))
    compiled.stencil_weights(points, first, last, s, nodes, weights)
    assert np.allclose(weights.sum(axis=1), 1.0) and nodes.tolist() == [[0, 1, 2, 3], [1, 2, 3, 4]]
    with pytest.raises(ValueError):  # a piece of three nodes
        compiled.stencil_weights(points, first + 3, last, s, nodes, weights)
    with pytest.raises(ValueError):  # beyond the nodes
        compiled.stencil_weights(points, first, last + 1, s, nodes, weights)
    with pytest.raises(ValueError):
        compiled.stencil_weights(points, first, last, s, nodes[:1], weights)
    with pytest.raises(TypeError):
        compiled.stencil_weights(points.astype(np.float32), first, last, s, nodes, weights)


def test_the_velocity_limits_extension_is_built():
    assert compiled.w_limits is not None, "pmsing.analysis._velocity_limits was not built"


@pytest.mark.filterwarnings("ignore:invalid value:RuntimeWarning")  # (the inf and nan entries, on purpose)
@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_velocity_limits_equal_the_numpy_loop(monkeypatch, seed):
    """The compiled ṡ² limits against the numpy loop, bit for bit (zeros +0.0, nan numpy's): random rows
    over six decades with exact zeros, coefficients at the tolerance, nan and inf entries, the w ≥ 0 and
    ṡ-cap rows; nodes of one row count (stacked, with and without carried arrays) and of many (padded);
    and the velocity limits of a thesis plane and of a robust plane either way."""
    from pmsing.analysis.phase_plane import build_phase_plane
    from pmsing.feasibility.canonical import COEFFICIENT_TOLERANCE, batch_rows, fast_rows, w_intervals
    from pmsing.model import load_robot

    rng = np.random.default_rng(seed)

    def both(rows):
        native = w_intervals(rows)
        monkeypatch.setattr(compiled, "w_limits", None)
        python = w_intervals(rows)
        monkeypatch.undo()
        return native, python

    for _ in range(150):
        count, m, equal = int(rng.integers(1, 25)), int(rng.integers(1, 16)), bool(rng.random() < 0.5)
        rows = []
        for _ in range(count):
            size = m if equal else int(rng.integers(1, 16))
            P = rng.standard_normal((size, 2)) * 10.0 ** rng.uniform(-3, 3, (size, 2))
            q = rng.standard_normal(size) * 10.0 ** rng.uniform(-3, 3, size)
            pick = rng.random((size, 2))
            P[pick < 0.1], P[(pick > 0.1) & (pick < 0.13)] = 0.0, COEFFICIENT_TOLERANCE
            q[rng.random(size) < 0.1] = 0.0
            if rng.random() < 0.05:
                P[rng.integers(size), rng.integers(2)] = np.nan
            if rng.random() < 0.05:
                q[rng.integers(size)] = np.inf
            if equal:  # the bound rows of every node (w ≥ 0, the ṡ cap)
                P[-1], q[-1] = (0.0, -1.0), 0.0
            rows.append(fast_rows(P, q, False, 1.0))
        native, python = both(rows)
        assert native.tobytes() == python.tobytes()
        assert not np.signbit(native[native == 0]).any()
        if equal:
            carried = batch_rows(np.array([r.P for r in rows]), np.array([r.q for r in rows]), [1.0] * count)
            native, python = both(carried)
            assert native.tobytes() == python.tobytes()
    planar = load_robot(ROOT / "robots" / "planar_2rpr.urdf")
    path = load_path("thesis:2")
    uset = parse_uncertainty({"mass_scale": [1.0, 1.15], "damping": {"revolute": [0, 3], "prismatic": [0, 6]}})
    for dynamics in (PathDynamics(planar, path), RobustPathDynamics(planar, path, uset)):
        plane = build_phase_plane(dynamics, 300)
        native, python = both(plane.rows)
        assert native.tobytes() == python.tobytes()
        assert np.array_equal(native[:, 0], plane.w_min, equal_nan=True)


def test_velocity_limits_refuse_inconsistent_arguments():
    rows, sizes, out = np.zeros((3, 4)), np.full(3, 4, dtype=np.dtype("l")), np.zeros((3, 2))
    compiled.w_limits(rows, rows, rows, sizes, out, 1e-12, 1e-9)
    with pytest.raises(ValueError):
        compiled.w_limits(rows, rows, rows, sizes + 1, out, 1e-12, 1e-9)
    with pytest.raises(ValueError):
        compiled.w_limits(rows, rows, rows, sizes, np.zeros((2, 2)), 1e-12, 1e-9)
    with pytest.raises(TypeError):
        compiled.w_limits(rows.astype(np.float32), rows, rows, sizes, out, 1e-12, 1e-9)
    with pytest.raises((TypeError, ValueError, BufferError)):
        compiled.w_limits(rows[:, ::2], rows, rows, sizes, out, 1e-12, 1e-9)


# --- the modified controller's scalar steps (``_control_law``) ------------------------------------

def test_the_control_law_extension_is_built():
    assert compiled.reference_at is not None and compiled.sddot_bounds is not None, (
        "pmsing.analysis._control_law was not built (pip install -e . needs a C compiler)")


@pytest.mark.parametrize("seed", range(4))
def test_reference_at_many_points_equals_the_curve(seed):
    """reference_at: HermiteCurve.__call__(p, side) at every point, bit for bit — repeated samples
    (s̈ jumps) and repeated end samples, points at samples, between, beyond the ends, nan; both
    sides; a one-sample curve."""
    from pmsing.trajectory.profile import HermiteCurve

    rng = np.random.default_rng(seed)
    s = np.sort(rng.uniform(0.0, 3.0, 40))
    s[[5, 17]] = s[[6, 18]]
    s[-1] = s[-2]  # (a repeated last sample)
    curve = HermiteCurve(s, rng.uniform(0.0, 4.0, 40), rng.standard_normal(40), np.arange(40.0), "c")
    points = np.concatenate([s, rng.uniform(-0.2, 3.2, 300), [np.nan, -np.inf, np.inf]])
    for side in (-1, 1):
        w, u = np.empty(points.size), np.empty(points.size)
        compiled.reference_at(curve.s, curve.w, curve.u, points, side, w, u)
        expected = np.array([curve(float(p), side) for p in points])
        assert _same(w, expected[:, 0]) and _same(u, expected[:, 1]), side
    one = HermiteCurve(np.array([1.0]), np.array([2.0]), np.array([0.5]))
    w, u = np.empty(2), np.empty(2)
    compiled.reference_at(one.s, one.w, one.u, np.array([0.0, 5.0]), 1, w, u)
    assert w.tolist() == [2.0, 2.0] and u.tolist() == [0.5, 0.5]


@pytest.mark.parametrize("seed", range(4))
def test_sddot_bounds_equal_algorithm_two(seed):
    """sddot_bounds: controllers._algorithm_two row by row, bit for bit — zero, tiny, nan and infinite
    â, b̂ outside or inside the box where â = 0, empty intervals."""
    from pmsing.control.controllers import _algorithm_two

    rng = np.random.default_rng(seed)
    count, na = 400, int(rng.integers(1, 7))
    A, B = rng.standard_normal((count, na)), rng.standard_normal((count, na)) * 0.3
    A[rng.random((count, na)) < 0.15] = 0.0
    A[rng.random((count, na)) < 0.03] = rng.choice([np.nan, np.inf, -np.inf, 1e-300])
    B[rng.random((count, na)) < 0.03] = rng.choice([np.nan, np.inf, -np.inf])
    tau_min, tau_max = -rng.uniform(0.5, 2.0, na), rng.uniform(0.5, 2.0, na)
    lower, upper = np.empty(count), np.empty(count)
    compiled.sddot_bounds(A, B, tau_min, tau_max, lower, upper)
    expected = np.array([_algorithm_two(A[j].tolist(), B[j].tolist(), tau_min.tolist(), tau_max.tolist())
                         for j in range(count)], dtype=float)
    assert _same(lower, expected[:, 0]) and _same(upper, expected[:, 1])
    assert np.isnan(lower).sum() > 10 and np.isfinite(lower).sum() > 10  # (both kinds of answers)


def test_the_modified_law_for_many_states_equals_the_python_loops(planar, monkeypatch):
    """The deviation predictor's lockstep runs (modified_law_batch inside) with the compiled steps and
    with the Python loops: the same runs, bit for bit, on Example 17's vertices (path 3, a plan with
    crossings)."""
    from pmsing.analysis.phase_plane import build_phase_plane
    from pmsing.trajectory.planner import plan
    from pmsing.uncertainty import load_uncertainty
    from pmsing.uncertainty.deviation import predict_members
    from pmsing.uncertainty.parameter_model import parametric_nodes

    path = load_path("thesis:3")
    uset = load_uncertainty(ROOT / "robots" / "uncertainty" / "example17.yaml")
    trajectory = plan(planar, path, "time-optimal", margin=0.35)
    plane = build_phase_plane(PathDynamics(planar, path), 300, singular_refinement=50)
    pn = parametric_nodes(planar, plane.coefficients)
    native = predict_members(pn, plane.coefficients, path, trajectory, uset.vertices(), tolerance=2e-3)
    monkeypatch.setattr(compiled, "reference_at", None)
    monkeypatch.setattr(compiled, "sddot_bounds", None)
    python = predict_members(pn, plane.coefficients, path, trajectory, uset.vertices(), tolerance=2e-3)
    for one, other in zip(native, python):
        assert one.reason == other.reason and one.saturated_fraction == other.saturated_fraction
        for name in ("time", "s", "deviation"):
            assert np.array_equal(getattr(one, name), getattr(other, name)), name


def test_the_control_law_steps_refuse_inconsistent_arguments():
    s = np.array([0.0, 1.0])
    out = np.empty(3), np.empty(3)
    with pytest.raises(ValueError):
        compiled.reference_at(s, s, s[:1], np.zeros(3), 1, *out)
    with pytest.raises(ValueError):
        compiled.reference_at(np.zeros(0), np.zeros(0), np.zeros(0), np.zeros(3), 1, *out)
    with pytest.raises(TypeError):
        compiled.reference_at(s.astype(np.float32), s, s, np.zeros(3), 1, *out)
    A = np.zeros((3, 2))
    with pytest.raises(ValueError):
        compiled.sddot_bounds(A, A, np.zeros(3), np.zeros(3), *out)
    with pytest.raises(ValueError):
        compiled.sddot_bounds(A, A[:2], np.zeros(2), np.zeros(2), *out)


# --- trajectories' Hermite pieces and timing (``_hermite``) --------------------------------------

def test_the_hermite_extension_is_built():
    assert compiled.hermite is not None and compiled.interval_times is not None, (
        "pmsing.analysis._hermite was not built (pip install -e . needs a C compiler)")


def _random_trajectory(rng, count=60):
    from pmsing.trajectory.profile import PhaseTrajectory

    s = np.sort(rng.uniform(0.0, 2.0, count))
    s[[7, 30]] = s[[8, 31]]  # (s̈ jumps: intervals of zero length)
    s[0], s[-1] = 0.0, 2.0
    sdot = rng.uniform(0.5, 3.0, count)
    sddot = rng.standard_normal(count) * 0.5
    # ṡ = 0 at the start, and at a jump of s̈ (from braking to accelerating): ends of intervals.
    sdot[[0, 7, 8]] = 0.0
    sddot[[0, 7, 8]] = 1.0, -1.0, 1.0
    return PhaseTrajectory(s, sdot, sddot, t=np.arange(float(count)))


@pytest.mark.parametrize("seed", range(4))
def test_hermite_samples_equal_numpy_and_the_float_code(monkeypatch, seed):
    """PhaseTrajectory.samples_in with the compiled pieces, with numpy's arrays and with the plain-float
    path for few points: the same (ṡ², s̈), bit for bit — interval ends, points between, w clipped at
    0 (within the rounding tolerance) — and the same refusal where ṡ² turns clearly negative."""
    from pmsing.trajectory.exceptions import TrajectoryError

    rng = np.random.default_rng(seed)
    trajectory = _random_trajectory(rng)
    k = np.repeat(trajectory.interval_indices(), 7)
    fractions = np.tile(np.linspace(0.0, 1.0, 7), k.size // 7)
    points = trajectory.s[k] + fractions * (trajectory.s[k + 1] - trajectory.s[k])
    native = trajectory.samples_in(k, points)
    few = [trajectory.samples_in(k[i:i + 5], points[i:i + 5]) for i in range(0, 35, 5)]
    monkeypatch.setattr(compiled, "hermite", None)
    python = trajectory.samples_in(k, points)
    python_few = [trajectory.samples_in(k[i:i + 5], points[i:i + 5]) for i in range(0, 35, 5)]
    for mine, theirs in [(native, python)] + list(zip(few, python_few)):
        assert _same(mine[0], theirs[0]) and _same(mine[1], theirs[1])
    assert (native[0] == 0.0).sum() >= 1 and not np.signbit(native[0]).any()  # (clipped: +0.0)
    # A piece whose ṡ² dips far below zero: refused alike, naming the same interval.
    bad = trajectory.sddot.copy()
    j = int(trajectory.interval_indices()[20])
    bad[j], bad[j + 1] = -1e4, 1e4
    dipping = type(trajectory)(trajectory.s, trajectory.sdot, bad, t=trajectory.t)
    messages = []
    for hermite in (None, compiled.__dict__.get("hermite")):
        monkeypatch.undo()
        if hermite is None:
            monkeypatch.setattr(compiled, "hermite", None)
        with pytest.raises(TrajectoryError) as error:
            dipping.samples_in(np.array([j] * 9), trajectory.s[j] + np.linspace(0, 1, 9) * (trajectory.s[j + 1] - trajectory.s[j]))
        messages.append(str(error.value))
    assert messages[0] == messages[1] and "negative" in messages[0]


@pytest.mark.parametrize("seed", range(4))
def test_interval_times_equal_numpy(monkeypatch, seed):
    """The timing quadrature of every interval compiled and in numpy: the same t, bit for bit; the same
    refusals of a stop (ṡ = 0 through an interval) and of a ṡ² that turns negative."""
    from pmsing.trajectory.exceptions import TrajectoryError
    from pmsing.trajectory.profile import PhaseTrajectory

    rng = np.random.default_rng(seed)
    base = _random_trajectory(rng)
    stop = base.sdot.copy()
    stop[20:22] = 0.0
    stopping = (base.s, stop, np.where(np.isin(np.arange(stop.size), [20, 21]), 0.0, base.sddot))
    dip = base.sddot.copy()
    dip[40], dip[41] = -1e4, 1e4
    cases = [(base.s, base.sdot, base.sddot), stopping, (base.s, base.sdot, dip)]
    outcomes = []
    for hermite in ("compiled", "numpy"):
        if hermite == "numpy":
            monkeypatch.setattr(compiled, "interval_times", None)
        found = []
        for s, sdot, sddot in cases:
            try:
                found.append(PhaseTrajectory(s, sdot, sddot).t)
            except TrajectoryError as exc:
                found.append(str(exc))
        outcomes.append(found)
    native, python = outcomes
    assert _same(native[0], python[0]) and np.all(np.diff(native[0]) >= 0)
    assert native[1] == python[1] and "stops" in native[1]
    assert native[2] == python[2] and "negative" in native[2]


def test_the_hermite_loops_refuse_inconsistent_arguments():
    s, w, u = np.array([0.0, 1.0, 2.0]), np.ones(3), np.zeros(3)
    out = np.empty(2), np.empty(2)
    with pytest.raises(IndexError):
        compiled.hermite(s, w, u, np.array([0, 2]), np.array([0.5, 1.5]), *out, 1e-9)
    with pytest.raises(ValueError):
        compiled.hermite(s, w[:2], u, np.array([0, 1]), np.array([0.5, 1.5]), *out, 1e-9)
    with pytest.raises(TypeError):
        compiled.hermite(s, w, u, np.array([0, 1], dtype=np.int32), np.array([0.5, 1.5]), *out, 1e-9)
    grid = np.linspace(0, 1, 5)
    with pytest.raises(ValueError):
        compiled.interval_times(s, w, u, np.array([0, 1]), grid, grid, grid[:4], 1e-9, np.empty(2))
    with pytest.raises(IndexError):
        compiled.interval_times(s, w, u, np.array([0, 5]), grid, grid, grid, 1e-9, np.empty(2))


# --- the self-check's force arithmetic (``_forces``) ---------------------------------------------

def test_the_forces_extension_is_built():
    assert compiled.task_forces is not None and compiled.signed_violation is not None, (
        "pmsing.analysis._forces was not built (pip install -e . needs a C compiler)")


@pytest.mark.parametrize("seed", range(4))
def test_task_forces_and_violations_equal_numpy(monkeypatch, seed):
    """forces_from_arrays (f = (a s̈ + c ṡ²) + g, τ = J⁻¹ f) and signed_violation compiled and in numpy:
    the same τ, excess and signed violations bit for bit — one J throughout (J = I and another),
    a J per sample, few samples and many, nan and infinite entries, limits as arrays and as lists."""
    from pmsing.trajectory import check

    outcomes = []
    for native in (True, False):
        if not native:
            monkeypatch.setattr(compiled, "task_forces", None)
            monkeypatch.setattr(compiled, "signed_violation", None)
        found = []
        for n, m in [(5, 6), (700, 6), (300, 2), (40, 8)]:
            data = np.random.default_rng([seed, n, m])
            a, c, g = (data.standard_normal((n, m)) for _ in range(3))
            a[data.random((n, m)) < 0.01] = np.nan
            c[data.random((n, m)) < 0.01] = np.inf
            u, w = data.standard_normal(n), data.uniform(0.0, 3.0, n)
            lo, hi = -data.uniform(0.5, 2.0, m), data.uniform(0.5, 2.0, m)
            for J in (np.broadcast_to(np.eye(m), (n, m, m)), np.broadcast_to(np.eye(m) + 0.1 * data.standard_normal((m, m)), (n, m, m)),
                      np.eye(m) + 0.1 * data.standard_normal((n, m, m))):
                with np.errstate(invalid="ignore"):  # (the nan and infinite entries)
                    found.append(check.forces_from_arrays(a, c, g, J, u, w, lo, hi))
            tau = data.standard_normal((n, m)) * 2
            tau[data.random((n, m)) < 0.02] = np.nan
            found.append((check.signed_violation(tau, lo, hi), check.signed_violation(tau, lo.tolist(), hi.tolist())))
        outcomes.append(found)
    for mine, theirs in zip(*outcomes):
        for x, y in zip(mine, theirs):
            assert _same(np.asarray(x), np.asarray(y))


def test_the_force_loops_refuse_inconsistent_arguments():
    a = np.zeros((3, 2))
    with pytest.raises(ValueError):
        compiled.task_forces(a, a, a, np.zeros(3), np.zeros(2), np.empty((3, 2)))
    with pytest.raises(ValueError):
        compiled.task_forces(a, a, np.zeros((3, 3)), np.zeros(3), np.zeros(3), np.empty((3, 2)))
    with pytest.raises(ValueError):
        compiled.signed_violation(a, np.zeros(3), np.zeros(3), np.empty(3))
    with pytest.raises(TypeError):
        compiled.signed_violation(a.astype(np.float32), np.zeros(2), np.zeros(2), np.empty(3))
