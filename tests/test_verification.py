"""The verification against the thesis's findings (notes §9) and its own consistency."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys

import numpy as np
import pytest

from pmsing.analysis import verify_path
from pmsing.feasibility import rows_at, sddot_interval
from pmsing.model import load_robot
from pmsing.model.example_robots import example_robot_path
from pmsing.path import PiecewiseExpressionPath, load_path
from pmsing.path.thesis import THESIS_PATHS
from pmsing.path_dynamics import PathDynamics

from conftest import PLANAR, ROBOTS

EXPECTED = {1: (False, True), 2: (True, True), 3: (True, True), 4: (False, False), 5: (True, True), 6: (False, False)}


@pytest.fixture(scope="module")
def results(planar):
    return {n: verify_path(planar, load_path(f"thesis:{n}")) for n in range(1, 7)}


@pytest.mark.parametrize("number", range(1, 7))
def test_thesis_verdicts(results, number):
    result = results[number]
    assert (result.trackable, result.locally_trackable) == EXPECTED[number], result.reason
    assert result.reachability.trackable == result.trackable, result.reachability.reason


def test_untrackable_reasons(results):
    assert re.search(r"boundary curve hits the s-axis", results[1].reason)
    lo, hi = results[4].failure_s
    assert results[4].reason.startswith("locally untrackable") and -0.9 < lo < hi < -0.7
    lo, hi = results[6].failure_s
    assert 1.45 < lo < hi < 1.75


@pytest.mark.parametrize("number,expected", [(2, [-0.3213, 3.4629]), (3, [1.033, 2.108]), (5, [math.pi / 2])])
def test_singular_positions(results, number, expected):
    assert np.allclose(results[number].singular_s, expected, atol=1e-3)


def test_path3_has_an_lvc(results):
    plane = results[3].plane
    with_lvc = plane.s[plane.admissible & (plane.w_min > 0)]
    assert with_lvc.size > 0 and 1.5 < with_lvc.min() and with_lvc.max() < 1.65


def test_path5_discontinuity_switching_point(results):
    points = [p for p in results[5].switching_points if p.kind.startswith("discontinuity")]
    assert len(points) == 1
    point = points[0]
    assert point.kind == "discontinuity (b)" and point.curve == "uvc"
    assert point.s == pytest.approx(math.pi) and point.sdot == pytest.approx(23.61, rel=0.01)


def test_single_acceleration_at_singular_state_with_physical_J(planar):
    """With the model's own J, the state of Example 2 allows the single s̈ ≈ −525 (notes §3)."""
    dynamics = PathDynamics(planar, load_path("thesis:2"))
    c = dynamics.at(-0.3213)
    rows = rows_at(c.a, c.c, c.g, c.J, dynamics.tau_min, dynamics.tau_max)
    lo, hi = sddot_interval(rows.P, rows.q, 35.0**2)
    assert lo == pytest.approx(hi, abs=1.0) and lo == pytest.approx(-525.0, rel=0.02)


class TransposedJ(PathDynamics):
    """The thesis's printed (transposed) J, to show the verdicts depend on it."""

    def _make_coefficients(self, *args):  # every coefficient (at() and sample()) is made here
        c = super()._make_coefficients(*args)
        import dataclasses

        return dataclasses.replace(c, J=c.J.T.copy())


def test_transposed_J_changes_verdicts(planar, monkeypatch):
    import pmsing.analysis.verdict as verdict_module

    monkeypatch.setattr(verdict_module, "PathDynamics", TransposedJ)
    assert not verify_path(planar, load_path("thesis:2"), grid_points=400).trackable
    assert verify_path(planar, load_path("thesis:4"), grid_points=400).trackable


def reparameterised(number: int, scale: float, shift: float) -> PiecewiseExpressionPath:
    """Thesis path with s = scale·σ + shift, as expressions of σ (named s in the grammar)."""
    bounds, pieces = THESIS_PATHS[number]
    substituted = [[re.sub(r"\bs\b", f"({scale}*s + {shift})", e) for e in piece] for piece in pieces]
    return PiecewiseExpressionPath([(b - shift) / scale for b in bounds], substituted, name=f"affine{number}")


@pytest.mark.parametrize("number", [1, 2, 5])
def test_verdict_invariant_under_affine_reparameterisation(planar, results, number):
    path = reparameterised(number, 0.5, 1.0)
    path.check()
    result = verify_path(planar, path)
    assert result.trackable == results[number].trackable
    # ṡ scales with 1/scale: the UVC maximum of the new parameterisation is twice the old one.
    ratio = np.nanmax(result.plane.uvc) / np.nanmax(results[number].plane.uvc)
    assert ratio == pytest.approx(2.0, rel=0.01)


@pytest.mark.parametrize("number", [2, 3, 5])
def test_larger_actuator_limits_keep_trackable(planar, number):
    stronger = planar.copy()
    stronger.force_min = planar.force_min * 1.5
    stronger.force_max = planar.force_max * 1.5
    assert verify_path(stronger, load_path(f"thesis:{number}"), grid_points=400).trackable


def test_stewart_path_through_singular_pose(stewart, tmp_path):
    from pmsing.views import plot_verification

    result = verify_path(stewart, load_path(str(ROBOTS / "paths" / "stewart_through_singularity.yaml")))
    assert result.singular_s and result.singular_s[0] == pytest.approx(2.0, abs=1e-6)
    assert result.trackable == result.reachability.trackable
    target = tmp_path / "stewart.png"
    plot_verification(result, target)
    assert target.stat().st_size > 10_000


def test_ur5_open_chain_joint_spline():
    robot = load_robot(example_robot_path("ur5"), open_chain=True)
    result = verify_path(robot, load_path(str(ROBOTS / "paths" / "ur5_joint_spline.yaml")), grid_points=400)
    assert result.trackable and result.reachability.trackable
    assert result.singular_s == []


def test_path_leaving_the_workspace(planar):
    from pmsing.path import PathWorkspaceError

    path = PiecewiseExpressionPath([0, 1], [["0.5 + 0.4*s", "0.2"]], name="outward")
    with pytest.raises(PathWorkspaceError, match=r"outward at s = "):
        verify_path(planar, path, grid_points=50)


def test_path_of_wrong_dimension(stewart):
    from pmsing.path import PathSpecError

    with pytest.raises(PathSpecError, match="needs 7"):
        verify_path(stewart, load_path("thesis:2"))


@pytest.mark.parametrize("number", [1, 4, 5])
def test_cli_verify_json(number, tmp_path):
    plot = tmp_path / "plane.png"
    out = subprocess.run([sys.executable, "-m", "pmsing", "verify", str(PLANAR), "--path", f"thesis:{number}",
                          "--json", "--plot", str(plot)], capture_output=True, text=True, timeout=300, check=True)
    report = json.loads(out.stdout)
    keys = {"trackable", "locally_trackable", "reason", "failure_s", "singular_s", "switching_points", "uvc", "lvc",
            "boundary_curves", "reachability_trackable", "elapsed_s"}
    assert keys <= report.keys()
    assert (report["trackable"], report["locally_trackable"]) == EXPECTED[number]
    assert report["reachability_trackable"] == report["trackable"]
    assert plot.stat().st_size > 10_000
    for point in report["switching_points"]:
        assert {"s", "sdot", "kind", "curve"} <= point.keys()


def test_cli_verify_errors():
    for args, fragment in [(["--path", "thesis:0"], "thesis path 0"), (["--path", "nowhere.yaml"], "unknown path")]:
        out = subprocess.run([sys.executable, "-m", "pmsing", "verify", str(PLANAR), *args],
                             capture_output=True, text=True, timeout=120)
        assert out.returncode != 0 and "Traceback" not in out.stderr
        assert len(out.stderr.strip().splitlines()) == 1 and fragment in out.stderr


def test_critical_points_located_on_the_binding_constraints_agree_with_bisection(planar):
    """Kinks of the UVC found as roots of w_a − w_b of the two binding constraints (a few model
    evaluations) equal the bisection of the discontinuous f(s) = 2ū − W′ (the slow second path)."""
    import pmsing.analysis.switching_points as sp
    from pmsing.analysis.phase_plane import build_phase_plane
    from pmsing.path_dynamics import PathDynamics

    plane = build_phase_plane(PathDynamics(planar, load_path(str(ROBOTS / "paths" / "planar_away_from_singularity.yaml"))),
                              1000)
    curve = sp._ExactCurve(plane, True)
    W = plane.w_max
    slope = sp._node_slopes(plane, W)
    kinks = 0
    for k in range(len(plane) - 1):
        f_k = 2 * sp._feasible_sddot(plane.rows[k], W[k]) - slope[k]
        f_j = 2 * sp._feasible_sddot(plane.rows[k + 1], W[k + 1]) - slope[k + 1]
        if not (f_k > 0 > f_j) or plane.capped()[k] or plane.capped()[k + 1]:
            continue
        curve.start(plane.coefficients[k].q)  # the search's first evaluation starts from node k
        root = sp._critical_point(curve, plane, k, k + 1, 1.0)
        if root is None:
            continue
        kinks += 1
        a, b = plane.s[k], plane.s[k + 1]
        while b - a > sp.BISECTION_TOLERANCE:  # plain bisection on f
            m = 0.5 * (a + b)
            if curve.f(m) > 0:
                a = m
            else:
                b = m
        bisected = 0.5 * (a + b)
        assert abs(root - bisected) <= 2 * sp.BISECTION_TOLERANCE
    assert kinks == 2


@pytest.mark.parametrize("spec", ["thesis:2", "thesis:3"])
def test_uvc_switching_points_match_a_dense_exact_scan(planar, spec):
    """Every tangency/critical point on the UVC is where a dense scan of the exact model (step 1e-5,
    one grid step either side, W′ by finite differences, no root finding) sees f = 2 ū − W′ turn from
    sink (> 0) to source (< 0) — including kinks whose binding constraints change right next to a
    node, where the grid's central difference straddles the kink."""
    from conftest import assert_switching_points_on_dense_scan
    from pmsing.path_dynamics import PathDynamics

    result = verify_path(planar, load_path(spec), grid_points=1000)
    assert_switching_points_on_dense_scan(PathDynamics(planar, load_path(spec)), result, spacing=1e-5, tolerance=2e-5,
                                          at_least=3)


@pytest.mark.parametrize("grid", [200, 300, 400, 500])
def test_lvc_switching_point_is_found_where_the_nodes_see_it_one_interval_early(planar, grid):
    """Thesis path 3's LVC switching point at s ≈ 1.5996, at coarse grids. The LVC there is an island
    (w_min > 0 on about [1.54, 1.605]), and on these grids the nodes' central difference turns its f
    from sink to source one interval before the exact f does. The exact f keeps the sink's sign
    over the whole bracket. Through 0.3.0.dev5 the search then bisected onto the bracket's end and
    reported 1.5879 (N = 200), 1.5819 (300), 1.5965 (400) and 1.5912 (500). Now every grid finds
    the point a dense exact scan sees (and N = 1000 and 2000 report, 1.599575)."""
    from conftest import assert_switching_points_on_dense_scan
    from pmsing.path_dynamics import PathDynamics

    result = verify_path(planar, load_path("thesis:3"), grid_points=grid)
    lvc = [p for p in result.switching_points if p.curve == "lvc"]
    assert len(lvc) == 1 and abs(lvc[0].s - 1.599575) <= 2e-6, lvc
    assert_switching_points_on_dense_scan(PathDynamics(planar, load_path("thesis:3")), result, spacing=2e-5,
                                          tolerance=4e-5, at_least=1, curve="lvc")


@pytest.mark.parametrize("spec", ["thesis:1", "thesis:2"])
def test_switching_points_repeat_with_the_paths_period(planar, spec):
    """Paths 1 and 2 are periodic in s with period 2π (the same state at s and s + 2π) and run over
    [−2, 5]: every tangency/critical point on the UVC in [−2, 5 − 2π] must reappear 2π later at the
    same speed — an independent check on locating them (the grid's nodes do not repeat with the
    period). Before kinks next to a node were located, pairs differed by up to 2e-2 in ṡ."""
    result = verify_path(planar, load_path(spec), grid_points=1000)
    points = [p for p in result.switching_points if p.curve == "uvc" and p.kind == "tangency/critical"]
    early = [p for p in points if p.s + 2 * np.pi <= 5.0]
    assert early
    for p in early:
        twin = min(points, key=lambda other: abs(other.s - (p.s + 2 * np.pi)))
        assert abs(twin.s - (p.s + 2 * np.pi)) <= 1e-6 and abs(twin.sdot - p.sdot) <= 1e-6 * p.sdot, (p, twin)


@pytest.mark.parametrize("spec", ["thesis:1", "thesis:2", "thesis:3", "thesis:5"])
def test_switching_points_take_at_most_nine_exact_evaluations_each(planar, spec, monkeypatch):
    """The README's cost of locating switching points on the thesis paths: at most 9 exact-model
    evaluations per point found (kinks by their binding constraints, tangencies by Brent on f)."""
    import pmsing.analysis.switching_points as sp
    from pmsing.analysis.phase_plane import build_phase_plane
    from pmsing.path_dynamics import PathDynamics

    plane = build_phase_plane(PathDynamics(planar, load_path(spec)), 1000)
    calls = []
    original = type(plane.dynamics).rows_at_s
    monkeypatch.setattr(type(plane.dynamics), "rows_at_s", lambda self, *a: calls.append(a) or original(self, *a))
    for upper in (True, False):
        calls.clear()
        points = sp.find_switching_points(plane, upper=upper)
        located = [p for p in points if p.kind == "tangency/critical"]
        assert len(calls) <= 9 * len(located), (upper, len(calls), len(located))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_memoryless_node_rows_are_the_exact_rows(seed, monkeypatch):
    """On a memoryless model (the UR5 in joint coordinates) the phase plane's rows at its nodes are
    the exact model's at s_k bit for bit — with and without a local reserve — so the switching-point
    search takes them instead of evaluating the model there again: the same points, fewer
    evaluations, as when it evaluates every s itself (node_rows disabled)."""
    import pmsing.analysis.switching_points as sp
    from pmsing.analysis.phase_plane import build_phase_plane
    from pmsing.model import load_robot
    from pmsing.model.example_robots import example_robot_path
    from pmsing.path_dynamics import PathDynamics

    rng = np.random.default_rng(seed)
    ur5 = load_robot(example_robot_path("ur5"), open_chain=True)
    dynamics = PathDynamics(ur5, load_path(str(ROBOTS / "paths" / "ur5_joint_spline.yaml")))
    assert dynamics.memoryless
    if seed:  # a hat-shaped local reserve somewhere along the path
        centre = rng.uniform(dynamics.path.s_start + 0.2, dynamics.path.s_end - 0.2)
        dynamics.local_reserve = (np.array([centre - 0.1, centre, centre + 0.1]), np.array([0.0, 0.05 * seed, 0.0]))
    plane = build_phase_plane(dynamics, 1000)
    for k in rng.choice(len(plane), 40, replace=False).tolist():
        exact = dynamics.rows_at_s(float(plane.s[k]), None, plane.sdot_upper_bound)
        assert np.array_equal(exact.P, plane.rows[k].P) and np.array_equal(exact.q, plane.rows[k].q)
    calls = []
    original = PathDynamics.rows_at_s
    monkeypatch.setattr(PathDynamics, "rows_at_s", lambda self, *a: calls.append(a) or original(self, *a))
    found = [sp.find_switching_points(plane, upper=upper) for upper in (True, False)]
    seeded = len(calls)
    monkeypatch.setattr(sp._ExactCurve, "node_rows", lambda self, k: None)
    calls.clear()
    again = [sp.find_switching_points(plane, upper=upper) for upper in (True, False)]
    assert any(found) and [[(p.s, p.sdot, p.kind) for p in f] for f in found] == \
        [[(p.s, p.sdot, p.kind) for p in f] for f in again]
    assert seeded < len(calls)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_sddot_table_batch_equals_scalar_queries(planar, seed):
    """SddotTable.many (the switching-point grid and the s-axis regions) against sddot_interval on
    each node's rows, bit for bit (nan where empty): the nodes of thesis path 5 (singular positions,
    whose equality rows meet within the slack, and breakpoints) and random rows with α ≈ 0, mixed
    row counts and √w terms, at ṡ² = 0, on the VLCs and at random values beyond them; and a table
    updated at some nodes (a repair round's) against one prepared afresh."""
    from pmsing.analysis.phase_plane import build_phase_plane
    from pmsing.feasibility.canonical import COEFFICIENT_TOLERANCE, Rows, SddotTable

    rng = np.random.default_rng(seed)
    plane = build_phase_plane(PathDynamics(planar, load_path("thesis:5")), 300)
    rows = list(plane.rows)
    for j in range(60):  # synthetic rows: some α within the tolerance of 0, row counts 3 and 4,
        m = int(rng.integers(3, 5))  # every third with √w rows (a damped set's exact rows)
        P = rng.standard_normal((m, 2))
        P[rng.random(m) < 0.3, 0] = 0.5 * COEFFICIENT_TOLERANCE * rng.standard_normal()
        exact = None
        if j % 3 == 0:
            P_e = P + 0.1 * rng.standard_normal((m, 2))
            P_e[:, 0] = P[:, 0]
            exact = (P_e, rng.uniform(-1.0, 3.0, m), rng.uniform(-0.5, 0.5, m))
        rows.append(Rows(P, rng.uniform(-1.0, 3.0, m), False, 1.0, exact))
    table = SddotTable(rows)
    # A table updated at some nodes equals one prepared afresh.
    changed = np.sort(rng.choice(len(rows), 25, replace=False))
    moved = list(rows)
    for k in changed.tolist():
        r = rows[k]
        moved[k] = Rows(r.P, r.q - 0.01, r.singular, r.sigma_ratio,
                        None if r.exact is None else (r.exact[0], r.exact[1] - 0.01, r.exact[2]))
    fresh, updated = SddotTable(moved), table.updated(moved, changed)
    assert fresh._nodes == updated._nodes and fresh._exact == updated._exact
    for k in range(len(moved)):
        for w in (0.0, 0.7):
            assert np.array_equal(fresh(k, w), updated(k, w), equal_nan=True)
    ks = np.arange(len(moved))
    assert all(np.array_equal(x, y, equal_nan=True) for x, y in zip(fresh.many(ks, ks * 0.01), updated.many(ks, ks * 0.01)))
    # Updated after its flat layout was built (the layout's changed nodes rewritten, not rebuilt),
    # with some changed rows' α flipped or set to 0 (other classes, other counts per class): the
    # layout and the queries of a table prepared afresh.
    table.native_layout()
    for k in changed[::2].tolist():
        P = moved[k].P.copy()
        P[0, 0] = -P[0, 0]
        P[-1, 0] = 0.0
        moved[k] = Rows(P, moved[k].q, moved[k].singular, moved[k].sigma_ratio, moved[k].exact)
    fresh, updated = SddotTable(moved), table.updated(moved, changed)
    assert updated._layout is not None
    for mine, theirs in zip(updated.native_layout(), fresh.native_layout()):
        assert mine.dtype == theirs.dtype and np.array_equal(mine, theirs)
    for k in range(len(moved)):
        for w in (0.0, 0.7):
            assert np.array_equal(fresh(k, w), updated(k, w), equal_nan=True)
    assert all(np.array_equal(x, y, equal_nan=True) for x, y in zip(fresh.many(ks, ks * 0.01), updated.many(ks, ks * 0.01)))
    moved = [Rows(r.P, r.q - 0.01, r.singular, r.sigma_ratio,
                  None if r.exact is None else (r.exact[0], r.exact[1] - 0.01, r.exact[2])) if k in changed else r
             for k, r in enumerate(rows)]
    # A changed node with another row structure (one row fewer): the table is prepared afresh.
    k = int(changed[0])
    moved[k] = Rows(moved[k].P[:-1], moved[k].q[:-1], False, 1.0)
    fresh, updated = SddotTable(moved), table.updated(moved, changed)
    assert fresh._nodes == updated._nodes and fresh._exact == updated._exact
    assert all(np.array_equal(x, y, equal_nan=True) for x, y in zip(fresh.many(ks, ks * 0.01), updated.many(ks, ks * 0.01)))
    w_max = np.concatenate([np.nan_to_num(plane.w_max, nan=1.0), rng.uniform(0, 5, 60)])
    for w in (np.zeros(len(rows)), w_max, w_max * (1 + 1e-9), rng.uniform(0.0, 2.0, len(rows)) * w_max):
        nodes = rng.permutation(len(rows))
        lo, hi = table.many(nodes, w[nodes])
        for j, k in enumerate(nodes.tolist()):
            if rows[k].exact is None:
                ref = sddot_interval(rows[k].P, rows[k].q, float(w[k]))
            else:  # rows with γ √w: sddot_interval on q − γ √w
                P_e, q_e, gamma = rows[k].exact
                ref = sddot_interval(P_e, q_e - gamma * np.sqrt(max(float(w[k]), 0.0)), float(w[k]))
            assert np.array_equal([lo[j], hi[j]], ref, equal_nan=True), (k, float(w[k]), (lo[j], hi[j]), ref)
            assert np.array_equal([lo[j], hi[j]], table(k, float(w[k])), equal_nan=True)
    assert np.isnan(table.many(np.arange(len(rows)), 1e9 * np.ones(len(rows)))[0]).any()


def test_sampled_coefficients_carry_their_stacked_arrays(planar):
    """PathDynamics.sample's list carries a, c, g, J stacked, and the rows made from it their P, q;
    rows, velocity limits, the s̈ table and the planner's interpolant made from them equal those made
    from plain lists of the same objects, bit for bit, and any change of a list drops its arrays."""
    from pmsing.feasibility.canonical import rows_at_nodes
    from pmsing.path_dynamics.coefficients import node_grid
    from pmsing.path_dynamics.interpolation import CoefficientInterpolant

    dynamics = PathDynamics(planar, load_path("thesis:5"))
    s, side = node_grid(dynamics.path, 200)
    sampled = dynamics.sample(s, side)
    plain = list(sampled)
    assert sampled.stacked is not None and not hasattr(plain, "stacked")
    for name in ("a", "c", "g", "J"):
        assert np.array_equal(sampled.stacked[name], np.array([getattr(c, name) for c in plain]))
    rows, plain_rows = (rows_at_nodes(x, dynamics.tau_min, dynamics.tau_max) for x in (sampled, plain))
    for mine, theirs in zip(rows, plain_rows):
        assert np.array_equal(mine.P, theirs.P) and np.array_equal(mine.q, theirs.q)
        assert mine.sigma_ratio == theirs.sigma_ratio and mine.singular == theirs.singular
    # Rows on the fast path everywhere carry their P, q; velocity limits and the s̈ table agree.
    from pmsing.feasibility.canonical import SddotTable, w_intervals

    assert rows.stacked is not None and np.array_equal(rows.stacked["P"], np.array([r.P for r in plain_rows]))
    assert np.array_equal(w_intervals(rows), w_intervals(list(plain_rows)), equal_nan=True)
    one_table, two_table = SddotTable(rows), SddotTable(list(plain_rows))
    assert one_table._nodes == two_table._nodes
    ks = np.arange(len(rows))
    assert all(np.array_equal(x, y, equal_nan=True) for x, y in zip(one_table.many(ks, ks * 1.0), two_table.many(ks, ks * 1.0)))
    points = np.linspace(dynamics.path.s_start, dynamics.path.s_end, 777)
    ratios = np.array([c.sigma_ratio for c in plain])
    one = CoefficientInterpolant(s, side, sampled, dynamics.path.breakpoints, ratios).at(points)
    two = CoefficientInterpolant(s, side, plain, dynamics.path.breakpoints, ratios).at(points)
    assert all(np.array_equal(x, y) for x, y in zip(one, two))
    sampled[0] = sampled[1]
    rows.append(rows[0])
    assert sampled.stacked is None and rows.stacked is None


@pytest.mark.parametrize("spec, margin, robust", [("thesis:1", 0.0, False), ("thesis:2", 0.0, False),
                                                 ("thesis:2", 0.3, True), ("thesis:3", 0.0, False),
                                                 ("thesis:5", 0.0, False), ("thesis:2", 0.45, True)])
def test_verdict_stopping_at_the_first_failure_keeps_the_verdict(planar, spec, margin, robust):
    """The planner's verification stops at the first boundary curve that fails (later switching
    points unsearched, no lower curves): against the full verification, the same verdict, reason and
    place; a trackable result the same curves and points, bit for bit. The points come one by one in
    increasing s, as the full list has them — on nominal planes and on Example 17's robust plane, at
    reserves with and without a plan."""
    from pmsing.analysis.switching_points import find_switching_points, iter_switching_points
    from pmsing.analysis.verdict import verify_dynamics
    from pmsing.uncertainty import load_uncertainty
    from pmsing.uncertainty.robust_sets import reserved_robust_dynamics
    from pmsing.trajectory.time_optimal import reserved_dynamics

    path = load_path(spec)

    def dynamics():
        if robust:
            return reserved_robust_dynamics(planar, path, load_uncertainty(ROBOTS / "uncertainty" / "example17.yaml"),
                                            margin)
        return reserved_dynamics(planar, path, margin)

    full = verify_dynamics(dynamics(), 600, reachability=False)
    short = verify_dynamics(dynamics(), 600, reachability=False, stop_at_failure=True)
    assert (short.trackable, short.reason, short.failure_s) == (full.trackable, full.reason, full.failure_s)
    if full.trackable:
        assert len(short.boundary_curves) == len(full.boundary_curves)
        for a, b in zip(short.boundary_curves, full.boundary_curves):
            assert a.type == b.type and np.array_equal(a.s, b.s) and np.array_equal(a.sdot, b.sdot)
        assert [p.s for p in short.switching_points] == [p.s for p in full.switching_points]
    else:
        assert len(short.boundary_curves) <= len(full.boundary_curves)
        if "upper (c)" in full.reason:  # (the stop skipped the later switching points)
            assert len(short.switching_points) < len(full.switching_points)
    points = list(iter_switching_points(full.plane, upper=True))
    assert [p.s for p in points] == sorted(p.s for p in points)
    again = find_switching_points(full.plane, upper=True)
    assert [(p.s, p.kind) for p in again] == [(p.s, p.kind) for p in points]
