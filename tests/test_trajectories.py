"""Trajectories: timing, files, the thesis's η-segments, time-optimal planning, margins, the check."""

from __future__ import annotations

import itertools
import json
import pathlib
import subprocess
import sys

import numpy as np
import pytest

from pmsing.path import load_path
from pmsing.path_dynamics import PathDynamics
from pmsing.trajectory import (
    PhaseTrajectory, TrajectoryError, TrajectoryFileError, check_trajectory, plan, plan_time_optimal, plan_trapezoid,
)
from pmsing.trajectory.time_optimal import reserved_dynamics

from conftest import PLANAR, ROBOTS

RANGE = 3900.0  # N, actuator range of the leg pair
ONE_PERCENT = 0.01 * RANGE
CHECK_SAMPLES = 10  # per interval in the suite (the CLI default is 50; see the README for those numbers)


def test_timing_is_exact_for_constant_acceleration():
    accel = 3.0
    s = np.linspace(0.0, 2.0, 7)
    trajectory = PhaseTrajectory(s, np.sqrt(2 * accel * s), np.full(s.size, accel))
    assert np.allclose(trajectory.t, np.sqrt(2 * s / accel), rtol=1e-12, atol=1e-12)
    s_at, sdot_at, sddot_at = trajectory.state_at_time(0.7)
    assert s_at == pytest.approx(0.5 * accel * 0.49) and sdot_at == pytest.approx(accel * 0.7)
    assert sddot_at == pytest.approx(accel)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_states_at_many_times_equal_the_one_time_form_and_invert_the_timing(planar, seed):
    """The batched sampling of a motion (states_at_times) against state_at_time at each time, and
    against the exact timing it inverts (time_at); on a time-optimal plan through a singular position,
    a trapezoid (repeated nodes: jumps of s̈) and a constant-acceleration profile with its closed form."""
    rng = np.random.default_rng(seed)
    path = load_path("thesis:2")
    accel = 3.0
    s = np.linspace(0.0, 2.0, 7)
    trajectories = [plan_time_optimal(planar, path, 200, 0.1), plan_trapezoid(path),
                    PhaseTrajectory(s, np.sqrt(2 * accel * s), np.full(s.size, accel))]
    for trajectory in trajectories:
        times = np.concatenate([[-1.0, 0.0, trajectory.duration, trajectory.duration + 1.0], trajectory.t[1:-1],
                                rng.uniform(0.0, trajectory.duration, 300)])
        s_many, sdot_many, sddot_many = trajectory.states_at_times(times)
        one = np.array([trajectory.state_at_time(float(t)) for t in times])
        scale = float(np.max(trajectory.sdot)) + 1.0
        assert np.allclose(s_many, one[:, 0], rtol=0, atol=1e-12 * scale)
        assert np.allclose(sdot_many, one[:, 1], rtol=0, atol=1e-9 * scale)
        assert np.allclose(sddot_many, one[:, 2], rtol=0, atol=1e-9 * scale**2)
        clamped = np.clip(times, 0.0, trajectory.duration)
        assert np.allclose([trajectory.time_at(float(x)) for x in s_many], clamped, rtol=0, atol=1e-10)
    t = np.clip(times, 0.0, trajectories[-1].duration)
    assert np.allclose(s_many, 0.5 * accel * t**2, rtol=0, atol=1e-11)  # (the residual 1e-12 s times ṡ ≤ 3.5)
    assert np.allclose(sdot_many, accel * t, rtol=0, atol=1e-9) and np.allclose(sddot_many, accel)


def test_timing_with_stop_at_both_ends():
    # ṡ² = 4 s (1 − s) on [0, 1]: t = ∫ ds / (2 √(s(1−s))) = π/2 exactly.
    s = np.linspace(0.0, 1.0, 201)
    trajectory = PhaseTrajectory(s, 2 * np.sqrt(s * (1 - s)), 2 - 4 * s)
    assert trajectory.duration == pytest.approx(np.pi / 2, rel=1e-6)


def test_file_round_trip_and_errors(tmp_path):
    s = np.linspace(0.0, 1.0, 5)
    trajectory = PhaseTrajectory(s, np.sqrt(2 * s), np.ones(5), "test", "p")
    target = tmp_path / "t.json"
    trajectory.save(target)
    loaded = PhaseTrajectory.load(target)
    assert np.allclose(loaded.t, trajectory.t) and loaded.method == "test"
    doc = json.loads(target.read_text())
    assert {"s", "sdot", "sddot", "t", "duration"} <= doc.keys()
    with pytest.raises(TrajectoryFileError, match="no such"):
        PhaseTrajectory.load(tmp_path / "missing.json")
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(TrajectoryFileError, match="not a trajectory file"):
        PhaseTrajectory.load(tmp_path / "bad.json")
    doc["s"] = doc["s"][::-1]
    (tmp_path / "reversed.json").write_text(json.dumps(doc))
    with pytest.raises(TrajectoryFileError, match="decreases"):
        PhaseTrajectory.load(tmp_path / "reversed.json")
    with pytest.raises(TrajectoryError, match="stops inside"):
        PhaseTrajectory(np.array([0.0, 1.0]), np.zeros(2), np.zeros(2))


@pytest.fixture(scope="module")
def planned(planar):
    out = {}
    for n in (2, 3, 5):
        path = load_path(f"thesis:{n}")
        out[n] = (path, plan_time_optimal(planar, path, grid_points=600))
    return out


@pytest.mark.parametrize("number", [2, 3, 5])
def test_time_optimal_is_feasible_between_grid_points(planar, planned, number):
    """The planner's guarantee, checked by the independent dense check at a density the planner's
    own check did not use: excess ≤ 1e-6 of the actuator range."""
    path, trajectory = planned[number]
    report = check_trajectory(PathDynamics(planar, path), trajectory, 3 * CHECK_SAMPLES + 1)
    assert report.feasible and report.max_force_excess <= 1e-6 * RANGE, report
    assert report.max_unproducible < 1e-6 * RANGE
    assert report.singular_s  # the check found the singular positions and sampled them
    assert trajectory.meta["check"]["max_force_excess"] <= 1e-7 * RANGE


@pytest.mark.parametrize("number,expected", [(2, 0.408), (3, 0.339), (5, 0.326)])
def test_time_optimal_durations(planned, number, expected):
    assert planned[number][1].duration == pytest.approx(expected, rel=0.01)


@pytest.mark.parametrize("number", [2, 3, 5])
def test_thesis_segments_link_as_printed(planar, number):
    path = load_path(f"thesis:{number}")
    trajectory = plan(planar, path, "eta", grid_points=600)
    assert trajectory.s[0] == path.s_start and trajectory.s[-1] == path.s_end
    assert trajectory.sdot[0] == 0.0 and trajectory.sdot[-1] == 0.0
    report = check_trajectory(PathDynamics(planar, path), trajectory, 5)
    assert report.max_force_excess <= ONE_PERCENT, report
    # The heuristic trajectory is slower than the time-optimal one.
    assert trajectory.duration > 1.5 * plan_time_optimal(planar, path, grid_points=300).duration


def test_margin_keeps_forces_inside_the_reduced_box(planar):
    path = load_path("thesis:3")
    fast = plan_time_optimal(planar, path, grid_points=1000)
    safe = plan_time_optimal(planar, path, grid_points=1000, margin=0.2)
    assert safe.duration > fast.duration
    report = check_trajectory(reserved_dynamics(planar, path, 0.2), safe, 5)
    assert report.feasible, report  # feasible within the reduced box, not only the real one
    with pytest.raises(TrajectoryError, match="not trackable with margin 0.6"):
        plan_time_optimal(planar, load_path("thesis:2"), grid_points=300, margin=0.6)


def test_trapezoid_demands_unbounded_forces_at_singularities(planar):
    path = load_path("thesis:2")
    trajectory = plan_trapezoid(path, sdot_peak=10.0)
    report = check_trajectory(PathDynamics(planar, path), trajectory, 5)
    assert report.max_force_excess > 1e4
    assert min(abs(report.worst_s - s) for s in report.singular_s) < 0.05


def test_untrackable_path_is_refused(planar):
    with pytest.raises(TrajectoryError, match="not trackable"):
        plan_time_optimal(planar, load_path("thesis:1"), grid_points=300)


def test_cli_plan_and_check(tmp_path):
    out = tmp_path / "traj.json"
    subprocess.run([sys.executable, "-m", "pmsing", "plan", str(PLANAR), "--path", "thesis:5", "--method",
                    "time-optimal", "--grid", "300", "--out", str(out)], check=True, capture_output=True, timeout=300)
    doc = json.loads(out.read_text())
    assert {"s", "sdot", "sddot", "t", "duration"} <= doc.keys()
    result = subprocess.run([sys.executable, "-m", "pmsing", "check", str(PLANAR), "--path", "thesis:5",
                             "--trajectory", str(out), "--samples", "5", "--json"], check=True, capture_output=True,
                            text=True, timeout=300)
    report = json.loads(result.stdout)
    assert {"feasible", "max_force_excess", "unit", "actuators", "worst_s", "worst_t", "samples"} <= report.keys()
    assert report["feasible"] and report["max_force_excess"] <= 1e-6 * RANGE and report["unit"] == "N"
    assert [a["unit"] for a in report["actuators"]] == ["N", "N"]
    assert 0.0 <= report["worst_t"] <= doc["duration"]
    bad = subprocess.run([sys.executable, "-m", "pmsing", "check", str(PLANAR), "--path", "thesis:2",
                          "--trajectory", str(out)], capture_output=True, text=True, timeout=300)
    assert bad.returncode != 0 and "planned for thesis:5" in bad.stderr and len(bad.stderr.strip().splitlines()) == 1


toppra_reference = None


def _toppra():
    global toppra_reference
    pytest.importorskip("toppra")
    if toppra_reference is None:
        import importlib.util

        spec = importlib.util.spec_from_file_location("toppra_reference",
                                                      pathlib.Path(__file__).parent.parent / "benchmarks" / "toppra_reference.py")
        toppra_reference = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(toppra_reference)
    return toppra_reference


def _collocation(robot, path, grid_points):
    from pmsing.analysis.phase_plane import build_phase_plane
    from pmsing.trajectory.time_optimal import SINGULAR_REFINEMENT

    plane = build_phase_plane(PathDynamics(robot, path), grid_points, singular_refinement=SINGULAR_REFINEMENT)
    return _toppra().toppra_on_rows(plane)


@pytest.mark.parametrize("number", [2, 3, 5])
def test_close_to_collocation_optimum_which_is_infeasible_between_nodes(planar, planned, number):
    path, trajectory = planned[number]
    grid, sdot, duration = _collocation(planar, path, 600)
    assert trajectory.duration <= 1.003 * duration  # within 0.3 % of the collocation optimum
    collocation = _toppra().zoh_trajectory(grid, sdot, path.name)
    assert check_trajectory(PathDynamics(planar, path), collocation, 5).max_force_excess > 1000.0


@pytest.mark.parametrize("case", ["planar", "ur5"])
def test_equals_toppra_without_singularities(planar, case):
    from pmsing.model import load_robot
    from pmsing.model.example_robots import example_robot_path

    if case == "planar":
        robot, path = planar, load_path(str(ROBOTS / "paths" / "planar_away_from_singularity.yaml"))
    else:
        robot, path = load_robot(example_robot_path("ur5"), open_chain=True), load_path(str(ROBOTS / "paths" / "ur5_joint_spline.yaml"))
    ours = plan_time_optimal(robot, path, grid_points=1000)
    _, _, duration = _collocation(robot, path, 1000)
    assert duration <= ours.duration <= 1.003 * duration
    limit = 1e-6 * float(np.min(robot.force_max - robot.force_min))
    assert check_trajectory(PathDynamics(robot, path), ours, 13).max_force_excess <= limit


def test_automatic_eta_search_elsewhere(planar):
    path = load_path(str(ROBOTS / "paths" / "planar_away_from_singularity.yaml"))
    trajectory = plan(planar, path, "eta", grid_points=500)
    assert trajectory.meta["automatic"] and trajectory.meta["segments"][0][0] == "F"
    assert trajectory.sdot[0] == 0.0 and trajectory.sdot[-1] == 0.0
    assert check_trajectory(PathDynamics(planar, path), trajectory, 5).max_force_excess <= ONE_PERCENT
    fastest = plan_time_optimal(planar, path, grid_points=500).duration
    assert fastest < trajectory.duration < 1.5 * fastest


def test_check_exit_status_and_breakpoint_left_limits(tmp_path, planar):
    """An infeasible trajectory: `check` says so and exits 4. Every interval is sampled at both ends,
    so at path 5's breakpoints (s = 0, π) both the left and the right limit of r″ are checked."""
    out = tmp_path / "trapezoid.json"
    subprocess.run([sys.executable, "-m", "pmsing", "plan", str(PLANAR), "--path", "thesis:5", "--method", "trapezoid",
                    "--out", str(out)], check=True, capture_output=True, timeout=300)
    result = subprocess.run([sys.executable, "-m", "pmsing", "check", str(PLANAR), "--path", "thesis:5", "--trajectory",
                             str(out), "--samples", "2"], capture_output=True, text=True, timeout=300)
    assert result.returncode == 4 and result.stdout.startswith("NOT FEASIBLE"), result.stdout + result.stderr
    from pmsing.trajectory.check import _sample_arrays

    path, trajectory = load_path("thesis:5"), PhaseTrajectory.load(out)
    points = _sample_arrays(trajectory, path, 2).as_list()
    assert len(points) == 3 * len(trajectory.intervals) + 2 * len(path.breakpoints)
    for b in path.breakpoints:
        sides = {side for _, s, side in points if abs(s - b) < 1e-12}
        assert sides == {-1, 1}, (b, sides)


@pytest.mark.parametrize("number", [2, 5])
def test_coefficient_interpolation_matches_the_model(planar, number):
    """The planner's self-check interpolates a, c, g, J between plane nodes: against the exact model at
    random s (not nodes) of reliable stencils, relative error ≤ 1e-9; near singular positions the
    stencils are flagged unreliable (left to the exact model)."""
    from pmsing.analysis.phase_plane import build_phase_plane
    from pmsing.path_dynamics.interpolation import from_plane

    path = load_path(f"thesis:{number}")
    dynamics = PathDynamics(planar, path)
    plane = build_phase_plane(dynamics, 1000)
    interpolant = from_plane(plane)
    rng = np.random.default_rng(number)
    points = np.sort(rng.uniform(path.s_start, path.s_end, 300))
    a, c, g, J = interpolant.at(points)
    reliable = interpolant.reliable(points)
    assert reliable.sum() > 200
    for i in np.flatnonzero(reliable):
        exact = dynamics.at(float(points[i]))
        for mine, theirs in ((a[i], exact.a), (c[i], exact.c), (g[i], exact.g), (J[i], exact.J)):
            assert np.abs(mine - theirs).max() <= 1e-9 * (1.0 + np.abs(theirs).max())
    for s_singular in plane.singular_s:
        assert not interpolant.reliable(np.array([s_singular + 1e-4]))[0]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_batched_check_samples_equal_the_state_by_state_model(planar, seed):
    """CoefficientCache.get_many (runs of nearby samples, each one batched sampling seeded from the
    nearest cached sample) against PathDynamics.at one state at a time from the same seeds: the same
    a, c, g, J and q, on random sample sets with two far-apart clusters, repeated samples and both
    sides of path 5's breakpoints."""
    from pmsing.trajectory.check import CoefficientCache

    rng = np.random.default_rng(seed)
    path = load_path("thesis:5")
    dynamics = PathDynamics(planar, path)
    span = path.s_end - path.s_start
    cache = CoefficientCache(dynamics)
    cache.add(dynamics.sample(np.linspace(path.s_start, path.s_end, 60)))
    centres = rng.uniform(path.s_start + 0.1 * span, path.s_end - 0.1 * span, 2)
    s = np.concatenate([c + 0.01 * span * rng.random(25) for c in centres] + [np.asarray(path.breakpoints[:2])] * 2)
    side = np.zeros(s.size, dtype=int)
    side[-4:] = [-1, -1, 1, 1]
    s = np.concatenate([s, s[:3]])  # repeated samples
    side = np.concatenate([side, side[:3]])
    found = cache.get_many(s, side, max_step=0.02 * span)
    assert len(found) == s.size
    for value, d, c in zip(s.tolist(), side.tolist(), found):
        near = min(cache._keys, key=lambda k: abs(k - value) if k != value else np.inf)
        seed_q = next(cache._store[(near, e)] for e in (0, -1, 1) if (near, e) in cache._store).q
        reference = dynamics.at(value, d, seed_q)
        assert c.s == value and c.side == d
        assert np.allclose(c.q, reference.q, rtol=0, atol=1e-10)
        for name in ("a", "c", "g", "J"):
            expected = getattr(reference, name)
            assert np.allclose(getattr(c, name), expected, rtol=0, atol=1e-9 * (1 + np.abs(expected).max())), name


@pytest.mark.parametrize("spec, grid", [("thesis:2", 1000), ("thesis:5", 300),
                                        ("robots/paths/planar_away_from_singularity.yaml", 150)])
def test_repair_rounds_take_over_exactly_what_is_unchanged(planar, monkeypatch, spec, grid):
    """A repair round takes over the previous round's rows, s̈ table entries, boundary curves and
    switching-point brackets off the local reserves' supports (pmsing.analysis.plane_reuse). The plan
    must be the one computed afresh every round, bit for bit — and the reuse must really happen
    (most nodes unchanged, some curves taken over)."""
    import pmsing.analysis.phase_plane as phase_plane
    from pmsing.trajectory.time_optimal import plan_time_optimal

    path = load_path(str(pathlib.Path(__file__).resolve().parent.parent / spec) if spec.endswith(".yaml") else spec)
    records = []
    original = phase_plane.plane_reuse

    def recording(previous, dynamics, s):
        reuse = original(previous, dynamics, s)
        records.append(reuse)
        return reuse

    monkeypatch.setattr(phase_plane, "plane_reuse", recording)
    reused = plan_time_optimal(planar, path, grid)
    assert reused.meta["check"]["repair_rounds"] >= 1 and records and all(r is not None for r in records)
    assert all(r.changed.sum() < 0.25 * r.changed.size for r in records)
    taken = [c for r in records for c in r.previous.memo.get("curves", {}).values()]
    assert taken
    monkeypatch.setattr(phase_plane, "plane_reuse", lambda previous, dynamics, s: None)
    fresh = plan_time_optimal(planar, path, grid)
    for name in ("s", "sdot", "sddot", "t"):
        assert np.array_equal(getattr(reused, name), getattr(fresh, name)), name
    assert reused.meta["check"] == fresh.meta["check"]


def test_repair_round_reuse_needs_the_same_model(planar):
    """limits_change: the supports of the local reserves (exact zeros at a hat's feet), and None
    for other global limits, another path, or another kind of path dynamics."""
    from pmsing.path_dynamics import PathDynamics
    from pmsing.trajectory.time_optimal import _hat_profile

    path = load_path("thesis:2")
    base, bumped = PathDynamics(planar, path), PathDynamics(planar, path)
    bumped.local_reserve = _hat_profile([[-0.3, 0.05], [1.7, 0.02], [1.75, 0.04]], 0.1)
    stretches = bumped.limits_change(base)
    assert stretches == [(-0.4, -0.2), (1.6, 1.85)] or np.allclose(stretches, [(-0.4, -0.2), (1.6, 1.85)], atol=1e-15)
    s = np.linspace(-1.0, 3.0, 4001)
    lo, _ = bumped.limits_at(s)
    outside = np.ones(s.size, bool)
    for a, b in stretches:
        outside &= (s < a) | (s > b)
    assert np.array_equal(lo[outside], np.broadcast_to(base.tau_min, lo[outside].shape))  # bit for bit
    assert base.limits_change(base) == []
    other = PathDynamics(planar, path)
    other.tau_min = other.tau_min * 0.9
    assert other.limits_change(base) is None
    assert PathDynamics(planar, load_path("thesis:3")).limits_change(base) is None

    class Other(PathDynamics):
        pass

    assert Other(planar, path).limits_change(base) is None


def test_coefficient_interpolation_on_pieces_with_few_nodes():
    """Stencils on pieces of one, two or three nodes repeat a node: the interpolant must still
    reproduce a polynomial of the degree the piece can carry, exactly at the nodes (a cubic on a
    four-node piece, a line on two nodes, a constant on one), and never divide by zero."""
    from pmsing.path_dynamics.interpolation import CoefficientInterpolant

    class Node:
        def __init__(self, s, value):
            self.a = self.c = self.g = np.array([value])
            self.J = np.array([[1.0 + 0.1 * value]])

    s = np.array([0.0, 0.3, 0.7, 1.0, 1.0, 1.4, 2.0, 2.0, 3.0])
    side = np.array([0, 0, 0, -1, 1, 0, -1, 1, 0])
    # Pieces: [0, 1] (four nodes), [1, 2] (three), [2, 3] (two) — breakpoints at 1 and 2.
    f = {0: lambda v: v**3 - v, 1: lambda v: 2.0 * v - 1.0, 2: lambda v: 4.0 - v}
    values = [f[0](0.0), f[0](0.3), f[0](0.7), f[0](1.0), f[1](1.0), f[1](1.4), f[1](2.0), f[2](2.0), f[2](3.0)]
    interp = CoefficientInterpolant(s, side, [Node(v, y) for v, y in zip(s, values)], [1.0, 2.0], np.ones(s.size))
    with np.errstate(all="raise"):
        for points, sides, piece in ((np.array([0.1, 0.5, 0.95]), np.zeros(3, int), 0),
                                     (np.array([1.0, 1.2, 2.0]), np.array([1, 0, -1]), 1),
                                     (np.array([2.0, 2.5, 2.9]), np.array([1, 0, 0]), 2)):
            a, c, g, J = interp.at(points, sides)
            assert np.allclose(a[:, 0], f[piece](points), rtol=0, atol=1e-12)
    one = CoefficientInterpolant(np.array([0.0, 1.0, 1.0]), np.array([0, -1, 1]),
                                 [Node(0, 1.0), Node(1, 3.0), Node(1, 5.0)], [1.0], np.ones(3))
    a, *_ = one.at(np.array([1.0]), np.array([1]))  # a one-node piece: its value
    assert a[0, 0] == 5.0


@pytest.mark.parametrize("seed", range(3))
def test_signed_violation_equals_the_row_reduction(seed):
    """signed_violation (column by column up to eight actuators) against max over each row of
    (τ − τ_max, τ_min − τ), bit for bit with nan entries, for 1 … 10 actuators, on few samples and
    on many (each column alone); negative inside."""
    from pmsing.trajectory.check import COLUMNWISE_SAMPLES, signed_violation

    rng = np.random.default_rng(seed)
    for actuators, n in itertools.product(range(1, 11), (1, COLUMNWISE_SAMPLES - 1, COLUMNWISE_SAMPLES, None)):
        n = int(rng.integers(1, 3000)) if n is None else n
        tau = 100.0 * rng.standard_normal((n, actuators))
        lo, hi = -rng.uniform(1, 200, actuators), rng.uniform(1, 200, actuators)
        tau[rng.random((n, actuators)) < 0.01] = np.nan
        reference = np.maximum((tau - hi).max(axis=1), (lo - tau).max(axis=1))
        assert np.array_equal(signed_violation(tau, lo, hi), reference, equal_nan=True)
    assert signed_violation(np.zeros((1, 3)), -np.ones(3), np.ones(3))[0] == -1.0


@pytest.mark.parametrize("seed", range(4))
def test_interpolated_sums_in_stencil_order(seed):
    """CoefficientInterpolant.evaluate sums weights · node values with one gather per stencil node for
    a, c, g and J together, in the order ((w₀v₀ + w₁v₁) + w₂v₂) + w₃v₃. Against that sum in plain
    Python floats, bit for bit, and against np.einsum's contraction to rounding (einsum's own order
    depends on the shapes), on random nodes and values over 6 decades, with a varying and a
    constant J."""
    from pmsing.path_dynamics.interpolation import CoefficientInterpolant

    rng = np.random.default_rng(seed)
    n, d = int(rng.integers(8, 400)), int(rng.integers(1, 7))

    class Node:
        def __init__(self, J):
            self.a, self.c, self.g = (rng.standard_normal(d) * 10.0 ** rng.uniform(-3, 3) for _ in range(3))
            self.J = J

    s = np.sort(rng.uniform(0.0, 5.0, n))
    for constant in (False, True):
        fixed = rng.standard_normal((d, d))
        nodes = [Node(fixed if constant else rng.standard_normal((d, d))) for _ in range(n)]
        interp = CoefficientInterpolant(s, np.zeros(n, int), nodes, [], np.ones(n))
        points = rng.uniform(s[0], s[-1], 300)
        a, c, g, J, _ = interp.evaluate(points)
        stencil, weights = interp._stencils(points, np.zeros(points.size, int))
        fields = [("a", a), ("c", c), ("g", g)] + ([] if constant else [("J", J.reshape(points.size, -1))])
        for name, mine in fields:
            values = np.array([np.ravel(getattr(x, name)) for x in nodes])
            for k in range(points.size):
                w, v = weights[k].tolist(), values[stencil[k]].tolist()
                expected = [((w[0] * v[0][i] + w[1] * v[1][i]) + w[2] * v[2][i]) + w[3] * v[3][i]
                            for i in range(values.shape[1])]
                assert mine[k].tolist() == expected, name
            contraction = np.einsum("kj,kjd->kd", weights, values[stencil])
            assert np.allclose(mine, contraction, rtol=1e-14, atol=1e-14 * np.abs(values).max()), name
        if constant:
            assert np.array_equal(J, np.broadcast_to(fixed, J.shape))


def test_model_memoryless_only_in_joint_space(planar):
    """Only an open chain in joint coordinates evaluates its model independently of a warm start (the
    planner's peak searches may then advance together): there, at(s) from any seed and in any order
    is bit for bit the same (on the UR5's spline, sample() of all points at once too); a closed chain
    is not memoryless."""
    from pmsing.model import load_robot
    from pmsing.model.example_robots import example_robot_path

    ur5 = load_robot(example_robot_path("ur5"), open_chain=True)
    path = load_path(str(ROBOTS / "paths" / "ur5_joint_spline.yaml"))
    dynamics = PathDynamics(ur5, path)
    assert dynamics.memoryless and not PathDynamics(planar, load_path("thesis:2")).memoryless
    rng = np.random.default_rng(3)
    points = rng.uniform(path.s_start, path.s_end, 20).tolist()
    first = [dynamics.at(s) for s in points]
    again = [dynamics.at(s, 0, rng.standard_normal(ur5.model.nq)) for s in reversed(points)][::-1]
    batched = dynamics.sample(np.sort(points))
    for x, y, z in zip(sorted(first, key=lambda c: c.s), sorted(again, key=lambda c: c.s), batched):
        assert all(np.array_equal(getattr(x, n), getattr(y, n)) for n in ("a", "c", "g", "J"))
        assert all(np.array_equal(getattr(x, n), getattr(z, n)) for n in ("a", "c", "g", "J"))


def _robot_and_path(planar, spec: str):
    """The UR5 (open chain in joint coordinates) and its spline for "ur5", else the leg pair and ``spec``."""
    from pmsing.model import load_robot
    from pmsing.model.example_robots import example_robot_path

    if spec == "ur5":
        return load_robot(example_robot_path("ur5"), open_chain=True), load_path(str(ROBOTS / "paths" / "ur5_joint_spline.yaml"))
    return planar, load_path(spec)


@pytest.mark.parametrize("spec", ["ur5", "thesis:2", "thesis:3", "thesis:5"])
def test_peaks_located_on_the_interpolant_are_the_exact_peaks(planar, monkeypatch, spec):
    """The planner's peak searches locate each maximum on the interpolated coefficients (where they
    are reliable; the exact model near force singularities) and take its excess from the exact model:
    against the searches on the exact model throughout (and, for the memoryless UR5, those searches
    one by one instead of together), the same intervals and, at every maximum in a reliable stretch,
    the excess within 1e-9 of the smallest range (the repair's tolerance is 1e-7; measured ≤ 5.0e-12)
    and, where it is an excess, its s within 1e-6 (a maximum is flat: its place is loosely
    determined, its value is not). Each reported excess is the exact model's at its s: a fresh
    evaluation gives it bit for bit on the UR5, within 1e-9 of the range on the leg pair (whose
    kinematics start from another warm start). A first-round trajectory (not repaired), searched with
    a band 40× the planner's: many maxima, some with an excess."""
    import pmsing.trajectory.check as check
    from pmsing.analysis.phase_plane import build_phase_plane
    from pmsing.path_dynamics import PathDynamics, coefficients
    from pmsing.path_dynamics.interpolation import from_plane
    from pmsing.trajectory.time_optimal import PEAK_BAND, REPAIR_SAMPLES, plan_time_optimal

    robot, path = _robot_and_path(planar, spec)
    trajectory = plan_time_optimal(robot, path, 1000, repair=False)  # (one round: peaks to find)
    dynamics = PathDynamics(robot, path)
    span = float(np.min(dynamics.tau_max - dynamics.tau_min))
    plane = build_phase_plane(dynamics, 1000)
    interpolant = from_plane(plane)

    def peaks(located: bool):
        cache = check.CoefficientCache(dynamics)
        cache.add(plane.coefficients)
        checked = check.interpolated_excess(dynamics, trajectory, REPAIR_SAMPLES, interpolant, cache)
        return check.interval_peaks(dynamics, trajectory, checked.samples, REPAIR_SAMPLES, checked.tau,
                                    checked.unproducible, 40 * PEAK_BAND * span, cache,
                                    interpolant if located else None)

    located, exact = peaks(True), peaks(False)
    assert len(located) == len(exact) >= 3
    reliable = interpolant.evaluate(np.array([p for p, _ in located]))[4]
    violated = 0
    for (s_a, e_a), (s_b, e_b), ok in zip(located, exact, reliable.tolist()):
        if not ok:
            continue
        assert abs(e_a - e_b) <= 1e-9 * span, (s_a, s_b, e_a, e_b)
        if e_a > 0 or e_b > 0:
            violated += 1
            assert abs(s_a - s_b) <= 1e-6, (s_a, s_b)
    assert violated >= 1 and reliable.sum() >= 3
    if spec == "ur5":
        monkeypatch.setattr(coefficients.PathDynamics, "memoryless", property(lambda self: False))
        assert peaks(False) == exact  # (one by one: the same points, the same values)
        monkeypatch.undo()
    fresh = check.CoefficientCache(dynamics)
    for s_peak, excess in located:
        c = fresh.get(s_peak, 0)
        k = min(int(np.searchsorted(trajectory.s, s_peak, side="right") - 1), trajectory.s.size - 2)
        while trajectory.s[k + 1] == trajectory.s[k]:
            k -= 1
        w, u = trajectory.samples_in(np.array([k]), np.array([s_peak]))
        value = max(0.0, float(check.forces_at_samples([c], w, u, dynamics.tau_min, dynamics.tau_max)[0][0]))
        if spec == "ur5":
            assert value == excess
        elif interpolant.evaluate(np.array([s_peak]))[4][0]:
            assert abs(value - excess) <= 1e-9 * span


@pytest.mark.parametrize("seed", range(4))
def test_hermite_piece_equals_the_curve(seed):
    """HermiteCurve.piece_w (the envelope's switch bisection) against the curve itself, bit for bit:
    between consecutive samples (the piece alone, ends included) and over spans that hold samples
    (the curve's own lookup), on random curves with repeated samples (s̈ jumps)."""
    from pmsing.trajectory.profile import HermiteCurve

    rng = np.random.default_rng(seed)
    s = np.sort(rng.uniform(0.0, 3.0, 40))
    s[10] = s[11]  # a jump of s̈
    curve = HermiteCurve(s, 1.0 + rng.random(40), rng.standard_normal(40), np.arange(40.0), "c")
    for i in range(s.size - 1):
        lo, hi = float(s[i]), float(s[i + 1])
        if hi <= lo:
            continue
        piece = curve.piece_w(lo, hi)
        for x in [lo, hi] + rng.uniform(lo, hi, 20).tolist():
            assert piece(x) == curve(x)[0], (i, x)
    for _ in range(20):
        lo, hi = np.sort(rng.uniform(0.0, 3.0, 2)).tolist()
        piece = curve.piece_w(lo, hi)
        for x in rng.uniform(lo, hi, 10).tolist():
            assert piece(x) == curve(x)[0]


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_one_spelling_of_the_cubic_in_floats_and_arrays(seed):
    """The cubic in plain floats (hermite_scalar: controllers, the envelope's bisection) and on arrays
    (hermite_w, and its w alone for the timing quadrature): the very same values, bit for bit, over
    scales from 1e-6 to 1e6, points inside, at and beyond the interval."""
    from pmsing.trajectory.profile import hermite_scalar, hermite_w, hermite_w_only

    rng = np.random.default_rng(seed)
    for _ in range(500):
        scale = 10.0 ** rng.uniform(-6, 6)
        s0 = float(rng.uniform(-3, 3))
        s1 = s0 + float(10.0 ** rng.uniform(-6, 1))
        w0, w1 = (float(x) for x in rng.uniform(0, scale, 2))
        u0, u1 = (float(x) for x in rng.normal(0, scale, 2))
        points = (s0, s1, float(rng.uniform(s0, s1)), s0 - 0.5 * (s1 - s0), float(np.nextafter(s1, s0)))
        many = np.array(points + tuple(rng.uniform(s0, s1, 20)))
        alone, (both, slopes) = hermite_w_only(s0, s1, w0, w1, u0, u1, many), hermite_w(s0, s1, w0, w1, u0, u1, many)
        assert alone.tobytes() == both.tobytes()
        floats = np.array([hermite_scalar(s0, s1, w0, w1, u0, u1, float(p)) for p in many])
        assert floats[:, 0].tobytes() == both.tobytes() and floats[:, 1].tobytes() == slopes.tobytes()


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_samples_in_their_intervals_and_negative_sdot_squared(seed):
    """PhaseTrajectory.samples_in (the check's and the peak searches' states): each sample on its own
    interval's cubic — the same values as interval_samples interval by interval, and close to the
    Hermite form in plain floats; a cubic that dips below ṡ² = 0 inside an interval is refused,
    naming the first such sample's interval, while a dip within rounding is clipped to 0."""
    from pmsing.trajectory.profile import NEGATIVE_W_TOLERANCE, hermite_scalar

    rng = np.random.default_rng(seed)
    s = np.cumsum(rng.uniform(0.1, 0.5, 8))
    trajectory = PhaseTrajectory(s, rng.uniform(0.5, 2.0, 8), rng.uniform(-0.5, 0.5, 8))
    k = rng.integers(0, 7, 200)
    points = s[k] + rng.uniform(0, 1, 200) * (s[k + 1] - s[k])
    w, u = trajectory.samples_in(k, points)
    for j in range(7):
        mine = k == j
        w_j, u_j = trajectory.interval_samples(j, points[mine])
        assert np.array_equal(w[mine], w_j) and np.array_equal(u[mine], u_j)
        for p, w_p, u_p in zip(points[mine].tolist(), w_j.tolist(), u_j.tolist()):
            w_ref, u_ref = hermite_scalar(s[j], s[j + 1], trajectory.sdot[j] ** 2, trajectory.sdot[j + 1] ** 2,
                                          trajectory.sddot[j], trajectory.sddot[j + 1], p)
            assert abs(w_p - w_ref) <= 1e-12 and abs(u_p - u_ref) <= 1e-10
    # Interval 3 made to dip: ṡ² = 0.0001 at both ends with steep opposite slopes.
    trajectory.sdot[3:5] = 0.01
    trajectory.sddot[3], trajectory.sddot[4] = -5.0, 5.0
    middle = 0.5 * (s[3] + s[4])
    with pytest.raises(TrajectoryError, match=rf"turns negative inside \[{s[3]:.6g}, {s[4]:.6g}\]"):
        trajectory.samples_in(np.array([0, 3, 3]), np.array([s[0], middle, s[4]]))
    with pytest.raises(TrajectoryError, match=rf"turns negative inside \[{s[3]:.6g}, {s[4]:.6g}\]"):
        trajectory.interval_samples(3, np.array([middle]))
    # A dip within rounding: ṡ = 0 at both ends, s̈ slightly negative at the start.
    trajectory.sdot[3:5] = 0.0
    trajectory.sddot[3], trajectory.sddot[4] = -0.1 * NEGATIVE_W_TOLERANCE, 0.0
    w, _ = trajectory.samples_in(np.array([3]), np.array([s[3] + 0.01 * (s[4] - s[3])]))
    assert w.tolist() == [0.0]


@pytest.mark.parametrize("seed", range(3))
def test_gaps_are_the_runs_of_uncovered_nodes(seed):
    """The planner's gaps (runs of nodes no upper curve covers) against a walk over the nodes."""
    import types

    from pmsing.trajectory.time_optimal import _gaps

    rng = np.random.default_rng(seed)
    for _ in range(300):
        s = np.sort(rng.uniform(0, 1, int(rng.integers(1, 40))))
        curves = [types.SimpleNamespace(s=np.sort(rng.uniform(0, 1, 2))) for _ in range(int(rng.integers(0, 4)))]
        covered = [any(c.s[0] - 1e-12 <= x <= c.s[1] + 1e-12 for c in curves) for x in s.tolist()]
        runs, start = [], None
        for k, inside in enumerate(covered + [True]):
            if not inside and start is None:
                start = k
            elif inside and start is not None:
                runs.append((start, k - 1))
                start = None

        class Plane:
            def __len__(self):
                return s.size
        plane = Plane()
        plane.s = s
        assert _gaps(plane, curves) == runs


@pytest.mark.parametrize("seed", range(4))
def test_samples_in_few_points_equal_the_array_path(seed):
    """samples_in evaluates up to FEW_POINTS points one by one in floats (x³ still by numpy's power):
    the same bits as the array path on many points — at interval ends, inside, and where ṡ² is a
    signed zero (both give +0.0)."""
    from pmsing.trajectory.profile import FEW_POINTS

    rng = np.random.default_rng(seed)
    n = 40
    s = np.cumsum(rng.uniform(0.01, 0.2, n))
    sdot = rng.uniform(0.5, 3.0, n)
    sdot[[0, 7, 8, 20]] = 0.0  # (stops: ṡ² = 0 at both ends of interval 7, 0 · slopes there)
    sddot = rng.uniform(-0.3, 0.3, n)
    sddot[7] = sddot[8] = 0.0
    trajectory = PhaseTrajectory(s, sdot, sddot, t=np.arange(n, dtype=float))
    count = 400
    k = rng.integers(0, n - 1, count)
    k[:12] = 7
    points = s[k] + rng.uniform(0, 1, count) * (s[k + 1] - s[k])
    points[::5], points[1::5] = s[k[::5]], s[k[1::5] + 1]
    w_all, u_all = trajectory.samples_in(k, points)
    assert count > FEW_POINTS
    start = 0
    while start < count:
        size = int(rng.integers(1, FEW_POINTS + 1))
        w, u = trajectory.samples_in(k[start:start + size], points[start:start + size])
        assert w.tobytes() == w_all[start:start + size].tobytes()
        assert u.tobytes() == u_all[start:start + size].tobytes()
        start += size
    assert np.all(w_all[:12] == 0.0) and not np.signbit(w_all[:12]).any()


@pytest.mark.parametrize("seed", range(4))
def test_binding_constraint_equals_the_scan(monkeypatch, seed):
    """binding_constraint — its stacked (γ, δ) of every constraint, and on a node's few rows its scan
    in plain floats — picks the key the scan one constraint after the other picks: the first of the
    smallest (largest) w — ties, α = 0 rows, β = 0, nan and infinite right-hand sides included."""
    from pmsing.feasibility import canonical
    from pmsing.feasibility.canonical import binding_constraint, binding_constraint_scan

    rng = np.random.default_rng(seed)
    found = 0
    for trial in range(500):
        n = int(rng.integers(0, 14)) if trial % 5 else int(rng.integers(30, 60))
        P, q = rng.normal(size=(n, 2)), rng.normal(size=n)
        if n:
            P[rng.random(n) < 0.2, 0] = 0.0
            if rng.random() < 0.3:  # repeated rows: ties
                P[rng.integers(n)], q[rng.integers(n)] = P[0], q[0]
            if rng.random() < 0.2:
                P, q = np.round(P, 1), np.round(q, 1)
            if rng.random() < 0.1:
                q[rng.integers(n)] = np.nan
            if rng.random() < 0.1:
                q[rng.integers(n)] = rng.choice([-np.inf, np.inf])
            if rng.random() < 0.1:
                P[rng.integers(n), 1] = 0.0
        for upper in (True, False):
            key = binding_constraint(P, q, upper)
            assert key == binding_constraint_scan(P, q, upper)
            monkeypatch.setattr(canonical, "FLOAT_SCAN_ROWS", 0)  # (the stacked computation at any size)
            assert binding_constraint(P, q, upper) == key
            monkeypatch.undo()
            found += key is not None
    assert found > 300


@pytest.mark.parametrize("case", ["ur5", "thesis:2"])
def test_self_check_takes_over_unchanged_intervals(planar, monkeypatch, case):
    """A repair round's self-check takes over the last round's coefficients at every interval whose
    ends in s did not change (its samples lie at the same points): the plan is the one checked afresh
    every round, bit for bit, and rows were taken over. Trajectories changed in their states on a
    few intervals, or in the s of a few nodes, checked with the last check, give the fresh check's
    arrays exactly."""
    import pmsing.trajectory.check as check
    from pmsing.path_dynamics.interpolation import from_plane
    from pmsing.trajectory.time_optimal import REPAIR_SAMPLES, plan_time_optimal

    robot, path = _robot_and_path(planar, case)
    taken = []
    original = check._same_points

    def recording(*args):
        runs = original(*args)
        if args[0] is not None:  # (a round after the first: a previous check to take rows from)
            taken.append(sum(count for _, _, count in runs))
        return runs

    monkeypatch.setattr(check, "_same_points", recording)
    reused = plan_time_optimal(robot, path, 1000)
    assert reused.meta["check"]["repair_rounds"] >= 1 and taken and min(taken) > 0
    monkeypatch.setattr(check, "_same_points", lambda *args: [])
    fresh = plan_time_optimal(robot, path, 1000)
    for name in ("s", "sdot", "sddot", "t"):
        assert np.array_equal(getattr(reused, name), getattr(fresh, name)), name
    assert reused.meta["check"] == fresh.meta["check"]
    monkeypatch.setattr(check, "_same_points", original)

    # One check, then the trajectory slowed by 1 % on nodes 300–320, and the trajectory with the s of
    # nodes 300 and 640 moved by a tenth of their intervals: checked with and without the first.
    dynamics = PathDynamics(robot, path)
    from pmsing.analysis.phase_plane import build_phase_plane

    plane = build_phase_plane(dynamics, 1000)
    interpolant, cache = from_plane(plane), check.CoefficientCache(dynamics)
    cache.add(plane.coefficients)
    first = check.interpolated_excess(dynamics, reused, REPAIR_SAMPLES, interpolant, cache)
    sdot = reused.sdot.copy()
    sdot[300:321] *= 0.99
    s = reused.s.copy()
    for k in (300, 640):
        s[k] += 0.1 * (s[k + 1] - s[k])
    n = len(first.samples)
    for changed, lowest, highest in [(PhaseTrajectory(reused.s, sdot, reused.sddot, t=reused.t), n, n),
                                     (PhaseTrajectory(s, reused.sdot, reused.sddot), 0.99 * n, n - 4)]:
        again = check.interpolated_excess(dynamics, changed, REPAIR_SAMPLES, interpolant, cache, first)
        afresh = check.interpolated_excess(dynamics, changed, REPAIR_SAMPLES, interpolant, cache)
        for name in ("excess", "unproducible", "tau"):
            assert getattr(again, name).tobytes() == getattr(afresh, name).tobytes(), name
        for mine, theirs in zip(again.coefficients, afresh.coefficients):
            assert np.array_equal(mine, theirs)
        assert np.array_equal(again.samples.s, afresh.samples.s)
        runs = check._same_points(first, changed, REPAIR_SAMPLES, dynamics, interpolant, cache)
        rows = sum(count for _, _, count in runs)
        extra = len(afresh.samples) - len(changed.interval_indices()) * (REPAIR_SAMPLES + 1)  # (breakpoints)
        assert lowest - extra <= rows <= highest - extra
    # Another dynamics (the same model, another object): nothing is taken over.
    other = PathDynamics(robot, path)
    assert check._same_points(first, reused, REPAIR_SAMPLES, other, interpolant, cache) == []


def test_exact_rows_kept_by_s_only_where_memoryless(planar, monkeypatch):
    """The switching-point searches keep exact rows by s where the model is memoryless (the UR5 in
    joint coordinates; not the leg pair, whose kinematics warm-start): a located point's rows are
    taken again, not recomputed — the same plan as recomputing them, bit for bit."""
    import pmsing.analysis.switching_points as switching_points
    from pmsing.analysis.phase_plane import build_phase_plane
    from pmsing.trajectory.time_optimal import plan_time_optimal

    robot, path = _robot_and_path(planar, "ur5")
    assert switching_points._ExactCurve(build_phase_plane(PathDynamics(robot, path), 200), True)._known == {}
    assert switching_points._ExactCurve(build_phase_plane(PathDynamics(planar, load_path("thesis:2")), 200),
                                        True)._known is None
    evaluations, models = [], []
    original = PathDynamics.rows_at_many

    def counting(self, s_values, q_seed, bound):
        models.append(self)  # (each round has its own model; kept alive, so their ids stay distinct)
        evaluations.extend((id(self), s) for s in s_values)
        return original(self, s_values, q_seed, bound)

    monkeypatch.setattr(PathDynamics, "rows_at_many", counting)
    kept = plan_time_optimal(robot, path, 1000)
    assert len(set(evaluations)) == len(evaluations) > 10
    original_init = switching_points._ExactCurve.__init__

    def forgetting(self, plane, upper):
        original_init(self, plane, upper)
        self._known = None

    monkeypatch.setattr(switching_points._ExactCurve, "__init__", forgetting)
    evaluations[:] = []
    recomputed = plan_time_optimal(robot, path, 1000)
    assert len(set(evaluations)) < len(evaluations)  # (the located points, again)
    for name in ("s", "sdot", "sddot", "t"):
        assert np.array_equal(getattr(kept, name), getattr(recomputed, name)), name


@pytest.mark.parametrize("seed", range(3))
def test_envelope_crossing_equals_all_bisection_steps(seed):
    """The envelope's switch bisection stops once a step leaves its bracket unchanged: the same s as
    all 60 steps, on crossings of random cubics at several scales of s (and ties, where w_a = w_b)."""
    from pmsing.trajectory.time_optimal import crossing

    def all_steps(w_a, w_b, lo, hi):
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            if w_a(mid) <= w_b(mid):
                lo = mid
            else:
                hi = mid
        return 0.5 * (lo + hi)

    rng = np.random.default_rng(seed)
    for scale in (1e-3, 1.0, 7.0, 1e3):
        for _ in range(100):
            lo = scale * rng.uniform(0.0, 5.0)
            hi = lo + scale * rng.choice([1e-9, 1e-4, 0.1, 1.0])
            root = rng.uniform(lo, hi)
            slope, bend = rng.uniform(0.1, 10.0), rng.normal()
            w_a = lambda s, r=root, k=slope, b=bend: k * (s - r) + b * (s - r) ** 3  # noqa: E731
            w_b = (lambda s: 0.0) if rng.random() < 0.8 else (lambda s, r=root: max(0.0, s - r) * 0.5 * slope)
            assert crossing(w_a, w_b, lo, hi) == all_steps(w_a, w_b, lo, hi)
