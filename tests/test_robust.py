"""Robust trackability (docs/robustness.md): the parametrisation against pmsing's model, the damping
force against dissipated power, zero-width sets against the nominal code path bit for bit, the set
intersection's monotonicity over random sets, the deviation predictor against the full-tree plant,
and Example 17's set end to end (robust plan, then the full plant at every vertex)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest

from pmsing.analysis.phase_plane import build_phase_plane
from pmsing.analysis.verdict import verify_dynamics
from pmsing.path import load_path
from pmsing.path_dynamics import PathDynamics
from pmsing.simulation.closed_loop import simulate
from pmsing.simulation.plant import PlantParameters
from pmsing.trajectory.planner import plan
from pmsing.trajectory.time_optimal import plan_time_optimal
from pmsing.uncertainty import Member, UncertaintyError, load_uncertainty, parse_uncertainty
from pmsing.uncertainty.deviation import predict_member
from pmsing.uncertainty.member_runs import choose_members, simulate_members
from pmsing.uncertainty.parameter_model import parametric_nodes
from pmsing.uncertainty.robust_analysis import robust_plan
from pmsing.uncertainty.robust_sets import RobustPathDynamics

from conftest import ROBOTS, ROOT

EX17 = ROBOTS / "uncertainty" / "example17.yaml"


def _nodes(robot, spec, grid=120):
    return build_phase_plane(PathDynamics(robot, load_path(spec)), grid).coefficients


@pytest.mark.parametrize("spec", ["thesis:2", "thesis:5"])
def test_parametrisation_reproduces_the_model(planar, spec):
    nodes = _nodes(planar, spec)
    pn = parametric_nodes(planar, nodes)
    a, c, g, e = pn.coefficients(Member())
    for name, mine in (("a", a), ("c", c), ("g", g)):
        ref = np.array([getattr(n, name) for n in nodes])
        assert np.abs(mine - ref).max() <= 1e-10 * (1 + np.abs(ref).max()), name
    M = np.array([n.M for n in nodes])
    assert np.abs(pn.mass_matrix(Member()) - M).max() <= 1e-10 * np.abs(M).max()
    assert not np.any(e)
    a2, c2, g2, _ = pn.coefficients(Member(mass_scale=1.3))
    assert np.allclose(a2, 1.3 * a, rtol=1e-12, atol=1e-12) and np.allclose(g2, 1.3 * g, rtol=1e-12, atol=1e-12)


def test_parametrisation_on_the_stewart_platform_with_a_payload(stewart):
    """A payload is a second computation path too: the robot's own model with a heavier task body."""
    nodes = _nodes(stewart, "robots/paths/stewart_through_singularity.yaml", 20)
    pn = parametric_nodes(stewart, nodes)
    member = Member(payload_mass=2.5, payload_com=(0.01, -0.02, 0.03))
    a, c, g, _ = pn.coefficients(member)
    heavy = stewart.copy()
    j = heavy.model.frames[heavy.task.frame_id].parentJoint
    from pmsing.simulation.plant import payload_inertia

    heavy.model.inertias[j] = heavy.model.inertias[j] + payload_inertia(stewart, 2.5, (0.01, -0.02, 0.03))
    heavy.data = heavy.model.createData()
    reference = PathDynamics(heavy, load_path("robots/paths/stewart_through_singularity.yaml"))
    for k in (0, 7, 19):
        ref = reference.at(nodes[k].s, nodes[k].side, nodes[k].q)
        for name, mine in (("a", a[k]), ("c", c[k]), ("g", g[k])):
            r = getattr(ref, name)
            assert np.abs(mine - r).max() <= 1e-9 * (1 + np.abs(r).max()), (name, k)


def test_damping_force_dissipates_the_joints_power(planar):
    """ẋᵀ f_d = Σ d q̇_j² + Σ d_c ‖ω_a − ω_b‖² (frame velocities from Pinocchio, not the closure Jacobian)."""
    nodes = _nodes(planar, "thesis:2", 30)
    pn = parametric_nodes(planar, nodes)
    member = Member(damping_revolute=2.0, damping_prismatic=5.0)
    e = pn.damping_vector(member)
    model, data = planar.model, planar.model.createData()
    for k in (3, 11, 25):
        node = nodes[k]
        state = planar.dynamics(node.r, node.r1, node.q)
        v = state.phi @ node.r1
        power = 0.0
        for j in range(1, model.njoints):
            kind = model.joints[j].shortname()
            d = 2.0 if kind.startswith("JointModelR") else 5.0
            power += d * v[model.joints[j].idx_v] ** 2
        pin.forwardKinematics(model, data, state.q, v)
        pin.updateFramePlacements(model, data)
        for closure in planar.closures:
            wa = pin.getFrameVelocity(model, data, closure.frame_a, pin.LOCAL_WORLD_ALIGNED).angular
            wb = pin.getFrameVelocity(model, data, closure.frame_b, pin.LOCAL_WORLD_ALIGNED).angular
            power += 2.0 / closure.joints_in_series * float((wa - wb) @ (wa - wb))
        assert abs(float(node.r1 @ e[k]) - power) <= 1e-9 * (1 + power)


def test_zero_width_set_is_the_nominal_model_bit_for_bit(planar):
    path = load_path("thesis:2")
    nominal = verify_dynamics(PathDynamics(planar, path), 300)
    robust = verify_dynamics(RobustPathDynamics(planar, path, parse_uncertainty({})), 300)
    assert robust.trackable == nominal.trackable and robust.reason == nominal.reason
    assert np.array_equal(robust.plane.w_max, nominal.plane.w_max, equal_nan=True)
    assert np.array_equal(robust.plane.w_min, nominal.plane.w_min, equal_nan=True)
    result = robust_plan(planar, path, parse_uncertainty({"damping": {"revolute": 0.0}}), grid_points=300)
    assert result.robust_trackable, result.reason
    reference = plan_time_optimal(planar, path, 300, result.reserve)  # today's planner at that margin
    for name in ("s", "sdot", "sddot"):
        assert np.array_equal(getattr(result.trajectory, name), getattr(reference, name))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_enlarging_the_set_never_enlarges_the_feasible_sets(planar, seed):
    rng = np.random.default_rng(seed)
    path = load_path("thesis:2" if seed != 1 else "thesis:5")
    k_hi, d_rev, d_pri = 1.0 + 0.2 * rng.random(), 2.0 * rng.random(), 4.0 * rng.random()
    small = parse_uncertainty({"mass_scale": [1.0, k_hi], "damping": {"revolute": [0, d_rev], "prismatic": [0, d_pri]}})
    big = parse_uncertainty({"mass_scale": [0.95, k_hi + 0.1],
                             "damping": {"revolute": [0, 1.5 * d_rev], "prismatic": [0, 1.5 * d_pri]},
                             "derating": [0.9, 1.0]})
    widths = []
    verdicts = []
    for uset in (parse_uncertainty({}), small, big):
        d = RobustPathDynamics(planar, path, uset)
        result = verify_dynamics(d, 200, reachability=False)
        widths.append(d.robust_w_unrelaxed[:, 1])
        verdicts.append(result.trackable)
    for inner, outer in ((widths[0], widths[1]), (widths[1], widths[2])):
        both = ~np.isnan(outer)
        assert np.all(~np.isnan(inner[both])), "a node feasible for the larger set must be feasible for the smaller"
        assert np.all(outer[both] <= inner[both] * (1 + 1e-9) + 1e-9)
    # An untrackable path never becomes trackable by enlarging the set.
    assert verdicts[0] or not verdicts[1]
    assert verdicts[1] or not verdicts[2]


@pytest.mark.parametrize("member", [Member(), Member(mass_scale=1.15, damping_revolute=3.0, damping_prismatic=6.0)])
def test_predictor_agrees_with_the_full_plant(planar, member):
    """The reduced closed loop against the full tree under constraintDynamics (a different model)."""
    path = load_path("thesis:2")
    trajectory = plan(planar, path, "time-optimal", margin=0.25)
    plane = build_phase_plane(PathDynamics(planar, path), 1000, singular_refinement=50)
    pn = parametric_nodes(planar, plane.coefficients)
    predicted = predict_member(pn, plane.coefficients, path, trajectory, member, planar.force_min, planar.force_max)
    run = simulate(planar, path, trajectory, "modified", PlantParameters.from_member(member))
    assert predicted.reached_end and run.reached_end
    assert 0.85 <= predicted.max_deviation / run.max_deviation <= 1.15
    assert predicted.predicted_deviation >= run.max_deviation


def test_example_17_set_robust_plan_tracks_at_every_vertex(planar):
    """Issue 10's must-show on path 3 (the 50 random members run in scripts/run_experiments.py)."""
    path = load_path("thesis:3")
    uset = load_uncertainty(EX17)
    result = robust_plan(planar, path, uset, 2e-3)
    assert result.robust_trackable, result.reason
    assert len(result.crossings) == 2
    runs = simulate_members(planar, path, result.trajectory, "modified", choose_members(uset, "vertices+2", 3))
    worst = max(r.max_deviation for r in runs)
    assert all(r.reached_end for r in runs)
    assert worst <= 2e-3
    assert result.predicted_deviation >= worst
    assert result.predicted_deviation <= 3.0 * worst
    # A trusted plan's reduced loops against the full plant at the same vertices: the worst within
    # 0.4 %, as the README states from docs/predictor_calibration.md.
    reduced = max(p.max_deviation for p in result.predictions)
    full = max(r.max_deviation for r in runs if r.kind == "vertex")
    assert abs(reduced / full - 1.0) <= 0.004, (reduced, full)


def test_a_plan_for_a_slower_control_rate_tracks_at_that_rate(planar):
    """A rig's control rate is a design input: at 500 Hz the 1 kHz plan of Example 17's set on path 3
    loses the path at two vertices of the full plant (the held forces leave the crossing to the
    mass error for longer); the plan made for 500 Hz — predictions at 500 Hz — tracks there at every
    vertex, its prediction ≥ every simulated run and ≤ 3× the worst, and records its rate."""
    path = load_path("thesis:3")
    uset = load_uncertainty(EX17)
    members = choose_members(uset, "vertices+2", 3)
    usual = robust_plan(planar, path, uset, 2e-3)
    assert usual.control_rate == 1000.0 and usual.trajectory.meta["control_rate"] == 1000.0
    at_500 = simulate_members(planar, path, usual.trajectory, "modified", members, rate=500.0)
    assert not all(r.reached_end and r.max_deviation <= 2e-3 for r in at_500)
    assert sum(not r.reached_end for r in at_500 if r.kind == "vertex") == 2  # (the README's "2 of the 8 vertices")
    slower = robust_plan(planar, path, uset, 2e-3, rate=500.0)
    assert slower.robust_trackable, slower.reason
    assert slower.control_rate == 500.0 and slower.trajectory.meta["control_rate"] == 500.0
    assert slower.as_dict()["control_rate"] == 500.0 and "500 Hz" in slower.reason
    assert slower.reserve > usual.reserve  # (more of the range kept for the feedback)
    runs = simulate_members(planar, path, slower.trajectory, "modified", members, rate=500.0)
    worst = max(r.max_deviation for r in runs)
    assert all(r.reached_end for r in runs) and worst <= 2e-3
    assert slower.predicted_deviation >= worst
    assert slower.predicted_deviation <= 3.0 * worst
    with pytest.raises(UncertaintyError, match="control rate 50 must be"):
        robust_plan(planar, path, uset, 2e-3, rate=50.0)


def test_cli_control_rate_goes_from_the_plan_to_the_simulation(tmp_path):
    import json

    robot = ROBOTS / "planar_2rpr.urdf"
    set_file = ROBOTS / "uncertainty" / "example16.yaml"
    traj = tmp_path / "robust.json"
    planned = _cli("plan", robot, "--path", "thesis:2", "--method", "time-optimal", "--uncertainty", set_file,
                   "--grid", "400", "--control-rate", "800", "--out", traj, "--json")
    assert planned.returncode == 0, planned.stderr
    assert json.loads(traj.read_text())["meta"]["control_rate"] == 800.0
    runs = _cli("simulate", robot, "--path", "thesis:2", "--trajectory", traj, "--uncertainty", set_file,
                "--members", "2", "--json")
    assert runs.returncode == 0, runs.stderr
    assert json.loads(runs.stdout)["rate"] == 800.0 and runs.stderr == ""  # (the plan's rate, no note)
    other = _cli("simulate", robot, "--path", "thesis:2", "--trajectory", traj, "--rate", "1000", "--json")
    assert other.returncode == 0, other.stderr
    assert json.loads(other.stdout)["rate"] == 1000.0
    assert other.stderr.strip() == ("note: this robust plan's deviations were predicted for 800 Hz control; "
                                    "simulating at 1000 Hz")
    refused = _cli("verify", robot, "--path", "thesis:2", "--control-rate", "500")
    assert refused.returncode == 1 and refused.stderr.count("\n") == 1 and "needs --uncertainty" in refused.stderr
    low = _cli("plan", robot, "--path", "thesis:2", "--method", "time-optimal", "--uncertainty", set_file,
               "--control-rate", "50", "--out", tmp_path / "x.json")
    assert low.returncode == 2 and "control rate 50 must be" in low.stderr and not (tmp_path / "x.json").exists()
    doc = json.loads(traj.read_text())
    doc["meta"]["control_rate"] = 1e9
    (tmp_path / "bad.json").write_text(json.dumps(doc))
    bad = _cli("simulate", robot, "--path", "thesis:2", "--trajectory", tmp_path / "bad.json")
    assert bad.returncode == 1 and bad.stderr.count("\n") == 1 and "control_rate" in bad.stderr


@pytest.mark.parametrize("document, message", [
    ({"mass": 1}, "unknown key 'mass'"),
    ({"mass_scale": [1.2, 1.0]}, "low is above high"),
    ({"mass_scale": [1.0, float("nan")]}, "must be finite"),
    ({"damping": {"revolute": [-1, 2]}}, "must lie in"),
    ({"payload": {"mass": [0, 5], "com": [0, 0]}}, "three offsets"),
    ({"derating": [0.5, 1.5]}, "must lie in"),
    ({"bodies": {"leg1_lower": "big"}}, "must be a number or an interval"),
    ([1, 2], "is a mapping"),
])
def test_bad_uncertainty_sets_are_refused(document, message):
    with pytest.raises(UncertaintyError, match=message):
        parse_uncertainty(document)


def test_unknown_names_are_refused(planar):
    with pytest.raises(UncertaintyError, match="no link 'arm'"):
        RobustPathDynamics(planar, load_path("thesis:2"), parse_uncertainty({"bodies": {"arm": [1, 2]}}))
    with pytest.raises(UncertaintyError, match="fixed to the body"):
        RobustPathDynamics(planar, load_path("thesis:2"), parse_uncertainty({"bodies": {"end_effector": [1, 2]}}))
    with pytest.raises(UncertaintyError, match="no joint 'knee'"):
        RobustPathDynamics(planar, load_path("thesis:2"), parse_uncertainty({"damping": {"joints": {"knee": 1}}}))


@pytest.mark.parametrize("text", ["mass_scale: &a [1, 2]\nderating: *a\n", "!!python/object/apply:os.system ['true']\n",
                                  "mass_scale: [1, 2]\n" + "#" * 300_000])
def test_hostile_uncertainty_files_fail_in_one_line(tmp_path, text):
    file = tmp_path / "set.yaml"
    file.write_text(text)
    result = subprocess.run([sys.executable, "-m", "pmsing", "verify", str(ROBOTS / "planar_2rpr.urdf"), "--path",
                             "thesis:2", "--uncertainty", str(file)], capture_output=True, text=True, timeout=120)
    assert result.returncode != 0
    assert "Traceback" not in result.stderr and len(result.stderr.strip().splitlines()) == 1, result.stderr


def test_members_choice():
    uset = load_uncertainty(EX17)
    assert len(choose_members(uset, "vertices")) == 8
    assert len(choose_members(uset, "vertices+5")) == 13
    first, again = choose_members(uset, "4", 7), choose_members(uset, "4", 7)
    assert first == again
    with pytest.raises(UncertaintyError):
        choose_members(uset, "all")


def _cli(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", "pmsing", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout)


def test_cli_robust_verify_json_and_member_simulations(tmp_path):
    import json

    robot = ROBOTS / "planar_2rpr.urdf"
    result = _cli("verify", robot, "--path", "thesis:2", "--uncertainty", ROBOTS / "uncertainty" / "example16.yaml",
                  "--tolerance", "2mm", "--grid", "400", "--json")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["robust_trackable"] is True and report["tolerance"] == pytest.approx(2e-3)
    assert len(report["crossings"]) == 2
    for crossing in report["crossings"]:
        assert set(crossing) >= {"s", "sdot", "predicted_deviation", "band"}
        assert crossing["band"][0] < crossing["s"] < crossing["band"][1]
        assert 0 < crossing["predicted_deviation"] <= 2e-3
    assert report["worst_member"]["mass_scale"] == pytest.approx(1.1)
    traj = tmp_path / "robust.json"
    planned = _cli("plan", robot, "--path", "thesis:2", "--method", "time-optimal", "--uncertainty",
                   ROBOTS / "uncertainty" / "example16.yaml", "--grid", "400", "--out", traj, "--json")
    assert planned.returncode == 0, planned.stderr
    assert json.loads(planned.stdout)["robust"]["reserve"] == pytest.approx(report["reserve"])
    runs = _cli("simulate", robot, "--path", "thesis:2", "--trajectory", traj, "--controller", "modified",
                "--uncertainty", ROBOTS / "uncertainty" / "example16.yaml", "--members", "3", "--seed", "5", "--json")
    assert runs.returncode == 0, runs.stderr
    summary = json.loads(runs.stdout)
    assert summary["distribution"]["members"] == 3 and len(summary["runs"]) == 3
    assert summary["distribution"]["reached_end"] == 3
    assert summary["distribution"]["worst_max_deviation"] <= report["predicted_deviation"]


def test_cli_limits_refuses_beyond_the_limit(tmp_path, planar):
    """A mass-scale limit (the payload limits of path 2 and the Stewart path: scripts/run_experiments.py):
    the limit is trackable and the bisection's other end refused, 2 % apart, each checked by a verdict
    of its own; a search whose upper end is trackable says so (no refused end)."""
    import json

    from pmsing.uncertainty import UncertaintySet
    from pmsing.uncertainty.robust_analysis import LIMIT_RATIO, robust_limit, robust_verify

    uset = tmp_path / "scale.yaml"
    uset.write_text("mass_scale: [1.0, 1.0]\n")
    result = _cli("limits", ROBOTS / "planar_2rpr.urdf", "--path", "thesis:2", "--uncertainty", uset,
                  "--mass-scale", "--upper", "2", "--grid", "200", "--json")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["at_limit"]["robust_trackable"] is True
    assert report["beyond"]["robust_trackable"] is False
    limit, refused = report["limit"], report["refused_from"]
    assert 1 < limit < refused <= LIMIT_RATIO * limit and LIMIT_RATIO == 1.02
    path, nominal = load_path("thesis:2"), UncertaintySet(mass_scale=(1.0, 1.0))
    assert robust_verify(planar, path, nominal.scaled("mass-scale", limit), 2e-3, 200).robust_trackable
    assert not robust_verify(planar, path, nominal.scaled("mass-scale", refused), 2e-3, 200).robust_trackable
    easy = robust_limit(planar, path, nominal, "mass-scale", 2e-3, 1.01, grid_points=200)
    assert easy.limit == 1.01 and easy.refused_from is None and "refused from none found" in repr(easy)


@pytest.mark.parametrize("args, message", [
    (["--tolerance", "2 parsecs"], "must be a length"),
    (["--tolerance=-1mm"], "must be a length"),
    (["--tolerance", "5m"], "must be in"),
])
def test_cli_tolerance_is_checked(args, message):
    result = _cli("verify", ROBOTS / "planar_2rpr.urdf", "--path", "thesis:2", "--uncertainty", EX17, *args)
    assert result.returncode != 0 and message in result.stderr and "Traceback" not in result.stderr


@pytest.mark.parametrize("members", ["0", "all", "vertices+x", "100000"])
def test_cli_members_are_checked(tmp_path, members):
    traj = tmp_path / "t.json"
    assert _cli("plan", ROBOTS / "planar_2rpr.urdf", "--path", "thesis:2", "--method", "trapezoid",
                "--out", traj).returncode == 0
    result = _cli("simulate", ROBOTS / "planar_2rpr.urdf", "--path", "thesis:2", "--trajectory", traj,
                  "--controller", "modified", "--uncertainty", EX17, "--members", members)
    assert result.returncode != 0 and "--members" in result.stderr and "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_robust_study_cases(tmp_path):
    """compute: robust with a payload axis: rows carry the robust verdict, the reserve and the prediction;
    a heavier payload never turns a refused path trackable (monotone in the set)."""
    from pmsing.studies.engine import run_case
    from pmsing.studies.study_file import StudyError, load_study

    (tmp_path / "set.yaml").write_text("mass_scale: [1.0, 1.1]\n")
    study_file = tmp_path / "study.yaml"
    study_file.write_text(f"robot: {ROBOTS / 'planar_2rpr.urdf'}\ncompute: robust\nuncertainty: set.yaml\n"
                          "grid_points: 200\npayloads: [0.0, 40.0]\npaths: {family: file, files: [thesis:2]}\n")
    study = load_study(study_file)
    assert len(study.cases) == 2 and study.cases[1]["payload"] == 40.0
    rows = [run_case(study, i, case) for i, case in enumerate(study.cases)]
    assert not any(r["error"] for r in rows), rows
    assert rows[0]["trackable"] is True and 0 < rows[0]["predicted_deviation"] <= 2e-3
    assert rows[0]["duration"] > 0 and rows[0]["reserve"] >= 0
    assert rows[1]["trackable"] is False and rows[1]["duration"] is None
    (tmp_path / "bad.yaml").write_text(f"robot: {ROBOTS / 'planar_2rpr.urdf'}\ncompute: robust\n"
                                       "uncertainty: ../outside.yaml\npaths: {family: file, files: [thesis:2]}\n")
    with pytest.raises(StudyError, match="outside the study's folder"):
        load_study(tmp_path / "bad.yaml")
    (tmp_path / "bad2.yaml").write_text(f"robot: {ROBOTS / 'planar_2rpr.urdf'}\ncompute: verify\n"
                                        "payloads: [1]\npaths: {family: file, files: [thesis:2]}\n")
    with pytest.raises(StudyError, match="need compute: robust"):
        load_study(tmp_path / "bad2.yaml")
    # control_rate: the default keeps the case ids; another rate is another case, passed to the
    # verdict (at 500 Hz the set's plan needs more reserve: the row says so).
    from pmsing.simulation.closed_loop import CONTROL_RATE
    from pmsing.studies.study_file import DEFAULT_CONTROL_RATE

    assert DEFAULT_CONTROL_RATE == CONTROL_RATE and study.control_rate == CONTROL_RATE
    text = study_file.read_text()
    study_file.write_text(text + "control_rate: 1000\n")
    assert [study.case_id(c) for c in study.cases] == [load_study(study_file).case_id(c) for c in study.cases]
    study_file.write_text(text + "control_rate: 500\n")
    slower = load_study(study_file)
    assert slower.control_rate == 500.0 and slower.case_id(slower.cases[0]) != study.case_id(study.cases[0])
    row = run_case(slower, 0, slower.cases[0])
    assert row["trackable"] is True and row["reserve"] > rows[0]["reserve"], row
    for bad in ("50", "true", "fast"):
        study_file.write_text(text + f"control_rate: {bad}\n")
        with pytest.raises(StudyError, match="control_rate must be a rate in"):
            load_study(study_file)


def _stack_per_node(rows_list, count):
    """The intersection node by node: the first set's rows whole, the others' without their four
    bound rows; exact rows (γ = 0 for sets without them) where any set has them."""
    from pmsing.feasibility.canonical import Rows

    out = []
    for k in range(count):
        parts = [rows[k] for rows in rows_list]
        P = [parts[0].P] + [r.P[:-4] for r in parts[1:]]
        q = [parts[0].q] + [r.q[:-4] for r in parts[1:]]
        exact = None
        if any(r.exact is not None for r in parts):
            pieces = []
            for i, r in enumerate(parts):
                Pi, qi, gi = (r.P, r.q, np.zeros(r.q.size)) if r.exact is None else r.exact
                pieces.append((Pi, qi, gi) if i == 0 else (Pi[:-4], qi[:-4], gi[:-4]))
            exact = tuple(np.concatenate([p[m] for p in pieces]) for m in range(3))
        out.append(Rows(P=np.concatenate(P), q=np.concatenate(q), singular=any(r.singular for r in parts),
                        sigma_ratio=parts[0].sigma_ratio, exact=exact))
    return out


def _assert_same_rows(mine, reference):
    """The same rows bit for bit, node by node (P, q, flags and exact rows)."""
    assert len(mine) == len(reference)
    for a, b in zip(mine, reference):
        assert np.array_equal(a.P, b.P) and np.array_equal(a.q, b.q)
        assert a.singular == b.singular and a.sigma_ratio == b.sigma_ratio
        assert (a.exact is None) == (b.exact is None)
        if a.exact is not None:
            assert all(np.array_equal(x, y) for x, y in zip(a.exact, b.exact))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_stacked_intersection_equals_the_per_node_one(seed):
    """robust_sets._stack (nodes grouped by row structure, one concatenation per set and group)
    against the per-node reference, on random row sets of mixed sizes with and without exact rows."""
    from pmsing.feasibility.canonical import Rows
    from pmsing.uncertainty.robust_sets import _stack

    rng = np.random.default_rng(seed)
    count, sets = 60, 3

    def rows(m, exact):
        P, q = rng.normal(size=(m, 2)), rng.normal(size=m)
        extra = (rng.normal(size=(m, 2)), rng.normal(size=m), rng.normal(size=m)) if exact else None
        return Rows(P=P, q=q, singular=bool(rng.random() < 0.2), sigma_ratio=float(rng.random()), exact=extra)

    rows_list = [[rows(int(rng.choice([8, 10])), bool(i and rng.random() < 0.5)) for _ in range(count)]
                 for i in range(sets)]
    _assert_same_rows(_stack(rows_list, count), _stack_per_node(rows_list, count))


@pytest.mark.parametrize("set_name, spec, at_least", [
    ("example17", "thesis:2", 4), ("example17", "thesis:5", 2), ("example16", "thesis:1", 4),
    ("example16", "thesis:2", 6), ("example16", "thesis:5", 2)])
def test_robust_switching_points_match_a_dense_exact_scan(planar, set_name, spec, at_least):
    """Every UVC tangency/critical point of a robust plane is where a dense scan of the exact robust
    rows (step 5e-5, one grid step either side) sees f = 2 ū − W′ turn from sink to source, and none
    lies at a crossing band's end (within 1e-5), which is a "band end" point. A band's end makes the
    nodes' central differences change sign one interval before or after it. No tangency may be
    reported there. Until 0.3.0.dev5 one was: either one node short of the band, where the exact f
    does not change sign (Example 17, path 5: 1.2302, the band starting at 1.2372), or 1e-6 past the
    band's end, where the exact f's central difference stops straddling the jump (1.888890 for the
    band ending at 1.888889)."""
    from conftest import assert_switching_points_on_dense_scan

    dynamics = RobustPathDynamics(planar, load_path(spec), load_uncertainty(ROBOTS / "uncertainty" / f"{set_name}.yaml"))
    result = verify_dynamics(dynamics, 1000, reachability=False)
    assert_switching_points_on_dense_scan(dynamics, result, spacing=5e-5, tolerance=1e-4, at_least=at_least)
    ends = [end for band in dynamics.bands for end in band.s_range]
    for p in result.switching_points:
        if p.kind == "tangency/critical":
            assert min(abs(p.s - end) for end in ends) > 1e-5, p


def test_a_crossing_bands_end_is_a_discontinuity_point(planar):
    """With Example 17's set on path 2 the robust UVC drops where the second crossing band ends (its
    speed cap gives way to the robust rows): a type (b) point there, at the right limit — the exact
    rows just past the band's end — where the right side is a source."""
    from pmsing.feasibility.canonical import w_interval

    dynamics = RobustPathDynamics(planar, load_path("thesis:2"), load_uncertainty(EX17))
    result = verify_dynamics(dynamics, 1000, reachability=False)
    ends = {band.s_range[1] for band in dynamics.bands}
    points = [p for p in result.switching_points if p.kind.startswith("band end")]
    assert [p.kind for p in points] == ["band end (b)"]
    p = points[0]
    assert min(abs(p.s - e) for e in ends) <= 1e-12
    just_past = dynamics.rows_at_s(p.s + 1e-9, None, result.plane.sdot_upper_bound)
    inside = dynamics.rows_at_s(p.s, None, result.plane.sdot_upper_bound)
    w_right, w_left = w_interval(just_past.P, just_past.q)[1], w_interval(inside.P, inside.q)[1]
    assert w_left > w_right * (1 + 1e-3)  # a jump down
    assert p.sdot ** 2 == pytest.approx(w_right, rel=1e-6)


@pytest.mark.parametrize("reserve", [0.1, 0.15])
def test_trust_in_a_prediction_does_not_depend_on_rounding(planar, reserve):
    """The reduced loop's count of steps at a force limit (the trust test's input) is the same when
    the limits move by 1e-12 of their range: where the modified law clips s̈ it puts the force on the
    limit up to rounding, and those steps count whichever side of the limit rounding lands on. (An
    exact comparison of clipped and commanded forces counted a varying subset of them, and Example
    16's plan on path 2 changed its reserve with the model's last bits.)"""
    from pmsing.uncertainty import robust_analysis

    uset = load_uncertainty(ROBOTS / "uncertainty" / "example16.yaml")
    path = load_path("thesis:2")
    members = uset.vertices()
    trajectory, dynamics, pn = robust_analysis._plan(planar, path, uset, members, reserve, {}, 400, None, {})
    nominal, bands = dynamics.last_coefficients, [b.s_range for b in dynamics.bands]
    span = planar.force_max - planar.force_min
    counts = []
    for shift in (0.0, 1e-12, -1e-12):
        lo, hi = planar.force_min + shift * span, planar.force_max + shift * span
        counts.append([round(predict_member(pn, nominal, path, trajectory, m, lo, hi, bands=bands).saturated_fraction
                             * 1e9) for m in members[:4]])
    assert counts[0] == counts[1] == counts[2]
    assert any(counts[0]), "no step at a limit: the test would not see the difference"


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_array_native_intersection_equals_the_per_node_one(seed):
    """robust_sets._stack_sets (each set's rows stacked at the regular nodes, Rows objects elsewhere)
    against the per-node reference on the same rows: random sets with and without exact rows, some
    nodes off the fast path with other row counts."""
    from pmsing.feasibility.canonical import Rows
    from pmsing.uncertainty.robust_sets import _SetRows, _stack_sets

    rng = np.random.default_rng(seed)
    count, m = 40, 8
    slow = sorted(rng.choice(count, size=5, replace=False).tolist())
    fast = np.array([k for k in range(count) if k not in slow])
    sets, per_node = [], []
    for i in range(3):
        damped = bool(i and rng.random() < 0.7)
        P, q = rng.normal(size=(fast.size, m, 2)), rng.normal(size=(fast.size, m))
        exact = None
        if damped:
            exact = (rng.normal(size=(fast.size, m, 2)), rng.normal(size=(fast.size, m)), rng.normal(size=(fast.size, m)))
        ratios = rng.random(fast.size).tolist()
        others = {}
        for k in slow:
            size = int(rng.choice([6, 10]))
            extra = (rng.normal(size=(size, 2)), rng.normal(size=size), rng.normal(size=size)) if damped else None
            others[k] = Rows(P=rng.normal(size=(size, 2)), q=rng.normal(size=size), singular=bool(rng.random() < 0.5),
                             sigma_ratio=float(rng.random()), exact=extra)
        sets.append(_SetRows(fast, P, q, ratios, others, exact))
        rows = [None] * count
        for j, k in enumerate(fast.tolist()):
            rows[k] = Rows(P=P[j], q=q[j], singular=False, sigma_ratio=ratios[j],
                           exact=None if exact is None else (exact[0][j], exact[1][j], exact[2][j]))
        for k, r in others.items():
            rows[k] = r
        per_node.append(rows)
    _assert_same_rows(_stack_sets(sets, count), _stack_per_node(per_node, count))


def test_robust_rows_in_one_batch_equal_one_call_each(planar):
    """RobustPathDynamics.rows_at_many (one parametrisation and one row computation for several s, as
    a switching-point refinement step asks) against rows_at_s one s at a time from the same seeds,
    inside and outside the crossing bands of Example 17's set on path 2: the same rows, bit for bit."""
    dynamics = RobustPathDynamics(planar, load_path("thesis:2"), load_uncertainty(EX17))
    plane = build_phase_plane(dynamics, 400)
    band = dynamics.bands[0]
    inside = 0.5 * (band.s_range[0] + band.s_range[1])
    for centre in (inside, 1.7, 3.9):
        k = int(np.searchsorted(plane.s, centre))
        values = [centre, centre + 1e-6, centre - 1e-6, centre + 2e-3]
        seed = plane.coefficients[k].q
        batch = dynamics.rows_at_many(values, seed, plane.sdot_upper_bound)
        single = [dynamics.rows_at_s(values[0], seed, plane.sdot_upper_bound)]
        single += [dynamics.rows_at_s(v, None, plane.sdot_upper_bound) for v in values[1:]]
        _assert_same_rows(batch, single)


def test_widened_sets_contain_the_set_and_stay_in_range():
    """widened(f): every interval of non-zero width f times as wide about its centre, clipped to the
    accepted ranges (payload and damping ≥ 0, derating ≤ 1); zero-width intervals unchanged."""
    uset = parse_uncertainty({"mass_scale": [1.0, 1.2], "payload": {"mass": [0.0, 4.0], "com": [[-0.1, 0.1], 0, 0]},
                              "damping": {"revolute": [0.5, 1.5]}, "derating": [0.9, 1.0]})
    wide = uset.widened(1.5)
    assert wide.mass_scale == pytest.approx((0.95, 1.25)) and wide.payload_mass == pytest.approx((0.0, 5.0))
    assert wide.payload_com[0] == pytest.approx((-0.15, 0.15)) and wide.payload_com[1] == (0.0, 0.0)
    assert wide.damping_revolute == pytest.approx((0.25, 1.75)) and wide.damping_prismatic == (0.0, 0.0)
    assert wide.derating == pytest.approx((0.875, 1.0))
    for (_, (lo, hi)), (_, (wlo, whi)) in zip(uset._parameters(), wide._parameters()):
        assert wlo <= lo and hi <= whi


def _generated_stewart_case(force_max: float, payload: float):
    """(robot, path, set) of the non-monotone cases of docs/robustness.md §6: a generated Stewart
    design with a 35 kg platform, the library's rotation through the singular pose, payload [0, m]
    and masses ±10 %."""
    import os
    import tempfile

    from pmsing.model import load_robot
    from pmsing.model.generators.stewart import StewartDesign, generate_urdf

    text = generate_urdf(StewartDesign.from_parameters({"platform_mass": 35.0, "force_max": force_max}))
    with tempfile.TemporaryDirectory() as folder:
        urdf = os.path.join(folder, "design.urdf")
        with open(urdf, "w", encoding="utf-8") as stream:
            stream.write(text)
        robot = load_robot(urdf)
    path = load_path(str(ROOT / "studies" / "stewart_library" / "rotation_through_singularity.yaml"))
    return robot, path, load_uncertainty(ROBOTS / "uncertainty" / "stewart_payload.yaml").scaled("payload", payload)


@pytest.mark.parametrize("force_max, payload, widenings, factor", [
    (5000.0, 40.0, (1.5, 2.0), "1.5"), (4000.0, 50.0, (1.5, 2.0), "1.5")])
def test_a_refused_set_is_planned_for_a_widened_set_and_checked_on_its_own_members(force_max, payload, widenings,
                                                                                   factor, monkeypatch):
    """The non-monotone cases of docs/robustness.md §6: generated Stewart designs (35 kg platform) with
    a payload interval [0, m], masses ±10 %. Their own reserve search finds no trusted plan; the plan
    for the set widened ×1.5 is slower, feasible for every member, and its predictions for this set's
    own vertices are within 2 mm. The full plant at those vertices (an independent check) tracks it
    within the prediction. (Where the first widening fails, the next is tried: the test below.) (These sets need the widened search under the trust bound of 0.3.0.dev4
    and before, 1 % of the steps at a force limit, which the test keeps; under today's 5 % their own
    search accepts them, docs/robustness.md §5.)"""
    from pmsing.uncertainty import robust_analysis

    monkeypatch.setattr(robust_analysis, "PLANNING_WIDENINGS", widenings)
    monkeypatch.setattr(robust_analysis, "MAX_SATURATED_OUTSIDE", 0.01)
    robot, path, uset = _generated_stewart_case(force_max, payload)
    result = robust_plan(robot, path, uset, 2e-3, 400)
    assert result.robust_trackable and f"planned for the set widened ×{factor} " in result.reason, result.reason
    assert result.trajectory.meta["planned_for"] == uset.widened(float(factor)).describe()
    assert [p.member for p in result.predictions] == uset.vertices()
    assert result.predicted_deviation <= 2e-3
    runs = simulate_members(robot, path, result.trajectory, "modified", [(m, "vertex") for m in uset.vertices()])
    assert all(r.reached_end for r in runs)
    assert max(r.max_deviation for r in runs) <= result.predicted_deviation


def test_member_predictions_in_processes_equal_one_process(planar, monkeypatch):
    """predict_members runs its members in lockstep, forking workers for many (two chunks of 32 here):
    the same runs as one batch of all, in the members' order — and each member run alone
    (predict_member) gives the same bits as in a batch."""
    from pmsing.uncertainty import deviation
    from pmsing.uncertainty.deviation import predict_member, predict_members

    path = load_path("thesis:3")
    uset = load_uncertainty(EX17)
    trajectory = plan(planar, path, "time-optimal", margin=0.35)
    plane = build_phase_plane(PathDynamics(planar, path), 300, singular_refinement=50)
    pn = parametric_nodes(planar, plane.coefficients)
    members = uset.vertices() + uset.widened(3.0).random_members(2 * deviation.MIN_PARALLEL_MEMBERS - 8, seed=4)
    runs = {}
    import threading

    monkeypatch.setattr(threading, "active_count", lambda: 1)  # (threads an earlier test left do not matter here)
    for workers in (1, 2):
        monkeypatch.setattr(deviation, "PREDICTION_WORKERS", workers)
        assert deviation._prediction_workers(len(members)) == workers
        runs[workers] = predict_members(pn, plane.coefficients, path, trajectory, members, tolerance=2e-3)
    assert [r.member for r in runs[2]] == members
    lost = 4.0 * 2e-3
    alone = {i: predict_member(pn, plane.coefficients, path, trajectory, members[i], planar.force_min, planar.force_max,
                               lost_deviation=lost) for i in (0, 7, 20, 63)}
    for i, (one, two) in enumerate(zip(runs[1], runs[2])):
        compared = [two] + ([alone[i]] if i in alone else [])
        for other in compared:
            assert one.reason == other.reason and one.reached_end == other.reached_end
            assert one.saturated_fraction == other.saturated_fraction
            assert one.saturated_outside_bands == other.saturated_outside_bands
            for name in ("time", "s", "deviation"):
                assert np.array_equal(getattr(one, name), getattr(other, name))
    assert len({r.max_deviation for r in runs[1]}) > 1  # (different members, different runs)
    assert len({len(r.s) for r in runs[1]}) > 1  # (members stop at different steps: the batch shrinks)


@pytest.mark.parametrize("seed", range(3))
def test_crossing_speed_rows_in_bulk_equal_node_by_node(seed):
    """The band nodes' speed rows w ≤ w_hi, −w ≤ −w_lo, appended in one concatenation per row
    structure (for many nodes and for one), equal each node's rows with the two rows stacked on by
    hand, bit for bit (rows with and without exact rows, several counts, w_lo = 0 giving the row
    −w ≤ −0.0)."""
    from pmsing.feasibility.canonical import Rows
    from pmsing.uncertainty.robust_sets import _with_speed_rows_many

    rng = np.random.default_rng(seed)
    rows_list = []
    for _ in range(60):
        m = int(rng.choice([8, 12, 16]))
        exact = None
        if rng.random() < 0.5:
            exact = (rng.normal(size=(m, 2)), rng.normal(size=m), rng.normal(size=m))
        rows_list.append(Rows(P=rng.normal(size=(m, 2)), q=rng.normal(size=m), singular=bool(rng.random() < 0.2),
                              sigma_ratio=float(rng.random()), exact=exact))
    extra_P = np.array([[0.0, 1.0], [0.0, -1.0]])
    for w_lo in (0.0, float(rng.uniform(1, 5))):
        highs = rng.uniform(5, 50, len(rows_list)).tolist()
        highs[3] = np.inf
        bulk = _with_speed_rows_many(rows_list, w_lo, highs)
        alone = [_with_speed_rows_many([rows], w_lo, [w_hi])[0] for rows, w_hi in zip(rows_list, highs)]
        for rows, w_hi, mine, one in zip(rows_list, highs, bulk, alone):
            extra_q = np.array([w_hi, -w_lo])
            for got in (mine, one):
                assert got.P.tobytes() == np.vstack([rows.P, extra_P]).tobytes()
                assert got.q.tobytes() == np.concatenate([rows.q, extra_q]).tobytes()
                assert got.singular == rows.singular and got.sigma_ratio == rows.sigma_ratio
                assert (got.exact is None) == (rows.exact is None)
                if rows.exact is not None:
                    P_e, q_e, gamma = rows.exact
                    expected = (np.vstack([P_e, extra_P]), np.concatenate([q_e, extra_q]),
                                np.concatenate([gamma, [0.0, 0.0]]))
                    assert all(a.tobytes() == b.tobytes() for a, b in zip(got.exact, expected))
        assert bulk[0].q[-1] == -w_lo and np.signbit(bulk[0].q[-1])  # (−w_lo: −0.0 for w_lo = 0)


@pytest.mark.parametrize("spec", ["thesis:2", "thesis:5", "robots/paths/planar_away_from_singularity.yaml"])
def test_path_tangents_at_a_few_points_equal_derivatives(spec):
    """Path.tangents_at (the deviation predictor's r′, r″ per member and step): the values
    derivatives gives at each point, bit for bit, on expression and spline paths, breakpoints and
    ends included."""
    path = load_path(str(ROOT / spec) if spec.endswith(".yaml") else spec)
    rng = np.random.default_rng(3)
    points = rng.uniform(path.s_start, path.s_end, 40).tolist() + [path.s_start, path.s_end] + list(path.breakpoints)
    for start in range(0, len(points), 7):
        chunk = points[start:start + 7]
        first, second = path.tangents_at(chunk)
        for j, s in enumerate(chunk):
            _, r1, r2 = path.derivatives(s)
            assert first[j].tobytes() == np.asarray(r1, dtype=float).tobytes()
            assert second[j].tobytes() == np.asarray(r2, dtype=float).tobytes()


def test_widened_searches_in_processes_equal_one_after_the_other(monkeypatch):
    """Where the first widening fails (here one of ×1.05, too small to help), the next (×2) is
    tried, and its plan is checked as in the test above. The widened sets' searches start from
    copies of one state, so they run in forked processes together or here one after the other with
    the same results, bit for bit (the ×1.05 search finds no trusted plan, so both searches'
    outcomes are read)."""
    import os
    import threading

    from pmsing.uncertainty import forked, robust_analysis

    monkeypatch.setattr(robust_analysis, "PLANNING_WIDENINGS", (1.05, 2.0))
    monkeypatch.setattr(robust_analysis, "MAX_SATURATED_OUTSIDE", 0.01)  # (as in the test above)
    robot, path, uset = _generated_stewart_case(4000.0, 50.0)
    monkeypatch.setattr(threading, "active_count", lambda: 1)  # (threads an earlier test left do not matter here)
    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    assert forked.fork_allowed()
    in_processes = robust_plan(robot, path, uset, 2e-3, 400)
    monkeypatch.setattr(forked, "fork_allowed", lambda: False)
    here = robust_plan(robot, path, uset, 2e-3, 400)
    assert in_processes.robust_trackable and "widened ×2 " in in_processes.reason
    assert in_processes.reason == here.reason and in_processes.reserve == here.reserve
    for name in ("s", "sdot", "sddot", "t"):
        assert np.array_equal(getattr(in_processes.trajectory, name), getattr(here.trajectory, name)), name
    assert [p.member for p in in_processes.predictions] == [p.member for p in here.predictions]
    for one, other in zip(in_processes.predictions, here.predictions):
        assert np.array_equal(one.deviation, other.deviation) and one.predicted_deviation == other.predicted_deviation
    assert [(c.s, c.sdot, c.predicted_deviation) for c in in_processes.crossings] == \
        [(c.s, c.sdot, c.predicted_deviation) for c in here.crossings]
    assert in_processes.trajectory.meta["planned_for"] == uset.widened(2.0).describe()
    assert [p.member for p in in_processes.predictions] == uset.vertices()
    assert in_processes.predicted_deviation <= 2e-3
    runs = simulate_members(robot, path, in_processes.trajectory, "modified", [(m, "vertex") for m in uset.vertices()])
    assert all(r.reached_end for r in runs)
    assert max(r.max_deviation for r in runs) <= in_processes.predicted_deviation


_DYING = {}  # (the parent's pid and the real search, for the forked search that dies below)


def _dying_widened_search(state, job, progress=None, copy_state=True):
    import os

    if os.getpid() != _DYING["parent"]:
        os._exit(3)
    return _DYING["search"](state, job, progress, copy_state)


def test_widened_searches_fall_back_to_this_process_when_a_worker_dies(planar, monkeypatch):
    """A forked widened search that dies (here: exits at once) is run here instead, one after the
    other — the same verdict as without the failure, no traceback, no process left. (Under
    0.3.0.dev4's trust bound, kept here, Example 17's set on path 2 runs both widened searches and is
    refused; under today's it is accepted at the first, docs/robustness.md §5.)"""
    import os
    import threading

    from pmsing.uncertainty import forked, robust_analysis

    monkeypatch.setattr(robust_analysis, "MAX_SATURATED_OUTSIDE", 0.01)
    path, uset = load_path("thesis:2"), load_uncertainty(EX17)
    monkeypatch.setattr(threading, "active_count", lambda: 1)
    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    monkeypatch.setattr(forked, "fork_allowed", lambda: False)
    real, calls = robust_analysis._widened_search, []
    monkeypatch.setattr(robust_analysis, "_widened_search", lambda state, job, progress=None, copy_state=True:
                        calls.append(job) or real(state, job, progress, copy_state))
    expected = robust_plan(planar, path, uset, 2e-3, 300)
    assert not expected.robust_trackable and len(calls) == 2  # (both widened searches ran)
    monkeypatch.setattr(forked, "fork_allowed", lambda: True)
    _DYING.update(parent=os.getpid(), search=real)
    monkeypatch.setattr(robust_analysis, "_widened_search", _dying_widened_search)
    result = robust_plan(planar, path, uset, 2e-3, 300)
    assert result.reason == expected.reason and result.reserve == expected.reserve
    import multiprocessing

    assert multiprocessing.active_children() == []


def _same_plans(one, other):
    assert one.reason == other.reason and one.reserve == other.reserve
    for name in ("s", "sdot", "sddot", "t"):
        assert np.array_equal(getattr(one.trajectory, name), getattr(other.trajectory, name)), name
    for a, b in zip(one.predictions, other.predictions, strict=True):
        assert a.member == b.member and np.array_equal(a.deviation, b.deviation)


@pytest.mark.parametrize("spec, widened", [("thesis:2", True), ("thesis:5", False)])
def test_widened_search_starts_beside_the_own_search(planar, monkeypatch, spec, widened):
    """Example 17's set: on path 2 and on path 5 the own search's first design (ρ = 0.15) plans but
    misses. The ×1.5 search then starts in a process forked there, while the own search goes on (the
    fork comes between the own search's start and end). Path 2's own search finds nothing and the
    plan is the ×1.5 search's; path 5's finds ρ = 0.262, and the forked searches are stopped. Either
    way: no process left, and the same plan, bit for bit, as with the searches run here one after
    the other (each from a copy of the state taken at the same moment)."""
    import multiprocessing
    import os
    import threading

    from pmsing.uncertainty import forked, robust_analysis

    path, uset = load_path(spec), load_uncertainty(EX17)
    monkeypatch.setattr(threading, "active_count", lambda: 1)
    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    events = []
    real_search, real_call = robust_analysis._reserve_search, forked.ForkedCall

    def search(*args, **kwargs):
        own = kwargs.get("missed") is not None
        events.append("own start" if own else "widened start")
        try:
            return real_search(*args, **kwargs)
        finally:
            events.append("own end" if own else "widened end")

    class Call(real_call):
        def __init__(self, call, job, gated=False):
            events.append(f"fork ×{job[0]:g}" + (" gated" if gated else ""))
            super().__init__(call, job, gated)

    monkeypatch.setattr(robust_analysis, "_reserve_search", search)
    monkeypatch.setattr(forked, "ForkedCall", Call)
    result = robust_plan(planar, path, uset, 2e-3, 1000)
    assert multiprocessing.active_children() == []
    assert events[:4] == ["own start", "fork ×1.5", "fork ×2 gated", "own end"], events
    assert result.robust_trackable and ("widened ×1.5 " in result.reason) == widened, result.reason
    events.clear()
    monkeypatch.setattr(forked, "fork_allowed", lambda: False)
    here = robust_plan(planar, path, uset, 2e-3, 1000)
    assert "fork ×1.5" not in events and ("widened start" in events) == widened, events
    _same_plans(result, here)


def _write_pid(folder):
    import os
    import pathlib

    (pathlib.Path(folder) / str(os.getpid())).write_text("ran")
    return os.getpid()


def _raise(message):
    raise ValueError(message)


def test_forked_call_runs_at_once_or_when_opened_and_reports_its_end(tmp_path):
    """ForkedCall: the call sees this process's memory as it was at the fork; a gated call does
    nothing until opened; the call's exception is raised here; a process that dies is reported as
    ForkedCallLost; a cancelled one is gone; none is left behind."""
    import multiprocessing
    import os
    import time

    from pmsing.uncertainty.forked import ForkedCall, ForkedCallLost

    memory = {"value": 1}
    seen = ForkedCall(lambda job: memory["value"] + job, 10)
    memory["value"] = 100  # (after the fork: not seen)
    assert seen.result() == 11
    gated = ForkedCall(_write_pid, str(tmp_path), gated=True)
    time.sleep(0.3)
    assert list(tmp_path.iterdir()) == []
    assert "gated=True" in repr(gated)
    pid = gated.result()
    assert pid != os.getpid() and (tmp_path / str(pid)).read_text() == "ran"
    with pytest.raises(ValueError, match="from the child"):
        ForkedCall(_raise, "from the child").result()
    with pytest.raises(ForkedCallLost, match="status 7"):
        ForkedCall(os._exit, 7).result()
    never = ForkedCall(_write_pid, str(tmp_path / "never"), gated=True)
    never.cancel()
    assert not (tmp_path / "never").exists()
    running = ForkedCall(time.sleep, 60)
    start = time.perf_counter()
    running.cancel()
    assert time.perf_counter() - start < 5
    assert multiprocessing.active_children() == []


@pytest.mark.parametrize("robot_name, spec, set_file, limit, grid, vertices", [
    # 5 + (200 - 5) * 15 / 64 and 0.5 + (20 - 0.5) * 196 / 1024 after the bisection's halvings
    ("stewart", "paths/stewart_through_singularity.yaml", "stewart_payload.yaml", 50.703125, 600, 4),
    ("planar", "thesis:2", "leg_pair_payload.yaml", 4.232421875, 1000, 2),
], ids=["stewart", "leg pair, payload alone"])
def test_payload_limit_is_tight(request, robot_name, spec, set_file, limit, grid, vertices):
    """Issue 10's limit must-show (docs/experiments.md, *Payload limits*): at the limit `pmsing limits`
    reports (Stewart path: 50.70 kg, refused from 51.46 kg; thesis path 2 with a payload alone:
    4.232 kg, refused from 4.309 kg) the verifier accepts; at 1.25 × it the verifier refuses, and the
    limit's plan run by the full-tree plant at that set's vertices leaves the 2 mm tolerance (2.04 and
    2.02 mm): the verdict's limit is within 1.25× of where the real machine fails. (Example 16's set
    on path 2 does not show it: its mass and damping error alone deviates 0.62 mm, docs/robustness.md §7.)"""
    from pmsing.uncertainty.robust_analysis import robust_verify

    robot = request.getfixturevalue(robot_name)
    path = load_path(spec if spec.startswith("thesis:") else str(ROBOTS / spec))
    uset = load_uncertainty(ROBOTS / "uncertainty" / set_file)
    at = robust_verify(robot, path, uset.scaled("payload", limit), 2e-3, grid)
    assert at.robust_trackable and at.predicted_deviation <= 2e-3
    beyond = uset.scaled("payload", 1.25 * limit)
    assert not robust_verify(robot, path, beyond, 2e-3, grid).robust_trackable
    over = simulate_members(robot, path, at.trajectory, "modified", choose_members(beyond, "vertices"))
    assert len(over) == vertices and max(r.max_deviation for r in over) > 2e-3


def _synthetic_designs(monkeypatch, deviation, largest_reserve):
    """The reserve search on an analytic design space: the worst predicted deviation (m) a given
    function of the reserve, no plan above ``largest_reserve``. Returns the reserves tried."""
    import types

    import pmsing.uncertainty.robust_analysis as ra
    from pmsing.trajectory.exceptions import TrajectoryError

    tried = []

    def evaluate(robot, path, uset, members, reserve, limits, grid_points, tolerance, progress, shared, check=None,
                 rate=1000.0):
        tried.append(reserve)
        if reserve > largest_reserve:
            raise TrajectoryError(f"no plan with reserve {reserve}")
        d = float(deviation(reserve))
        run = types.SimpleNamespace(predicted_deviation=d, reached_end=True, saturated_outside_bands=0.0,
                                    s=np.zeros(1), deviation=np.full(1, d), member=None,
                                    window_max=lambda lo, hi: d)
        return d <= tolerance, None, types.SimpleNamespace(bands=[]), [run], 0.0

    monkeypatch.setattr(ra, "_evaluate", evaluate)
    return tried


def test_reserve_search_closes_its_bracket_before_refusing(monkeypatch):
    """Deviation 2 mm × (0.62 / ρ)², plans up to ρ = 0.64: the smallest reserve that works is 0.62.
    Six designs leave [0.611, 0.64] open; the closing designs find a reserve within the resolution
    of 0.62 instead of refusing. A search that finds one within its budget uses no more."""
    import pmsing.uncertainty.robust_analysis as ra

    def search():
        return ra._reserve_search(None, None, None, [], [], 2e-3, 100, None, {})

    tried = _synthetic_designs(monkeypatch, lambda r: 2e-3 * (0.62 / r) ** 2, 0.64)
    monkeypatch.setattr(ra, "MAX_CLOSING_DESIGNS", 0)
    assert search().best is None and len(tried) == ra.MAX_DESIGNS  # the budget alone refuses
    monkeypatch.setattr(ra, "MAX_CLOSING_DESIGNS", 3)
    tried.clear()
    found = search()
    assert found.best is not None and 0.62 <= found.best[3] <= 0.62 + ra.RESERVE_RESOLUTION
    assert ra.MAX_DESIGNS < len(tried) <= ra.MAX_DESIGNS + ra.MAX_CLOSING_DESIGNS
    tried = _synthetic_designs(monkeypatch, lambda r: 2e-3 * (0.62 / r) ** 0.5, 0.64)
    found = search()
    assert found.best is not None and 0.62 <= found.best[3] and len(tried) <= ra.MAX_DESIGNS


def test_one_design_equals_the_search_at_its_reserve(planar):
    """robust_design, one design of the reserve search on its own, at the reserve the search chose:
    the same plan and predictions as the search's (which shares its first plan's nodes, so to 1e-9,
    not bit for bit), and a larger reserve plans a slower trajectory; reserves outside [0, 0.9] refused."""
    from pmsing.uncertainty.robust_analysis import robust_design

    path, uset = load_path("thesis:3"), load_uncertainty(EX17)
    result = robust_plan(planar, path, uset, 2e-3, 1000)
    assert result.robust_trackable and result.trajectory.meta["crossing_limits"] == {}
    trajectory, predictions = robust_design(planar, path, uset, result.reserve, 1000)
    assert trajectory.duration == pytest.approx(result.trajectory.duration, rel=1e-9)
    assert [p.member for p in predictions] == [p.member for p in result.predictions]
    for one, other in zip(predictions, result.predictions):
        assert one.predicted_deviation == pytest.approx(other.predicted_deviation, rel=1e-6)
    slower, _ = robust_design(planar, path, uset, result.reserve + 0.1, 1000)
    assert slower.duration > trajectory.duration
    for bad in (-0.1, 0.95, float("nan")):
        with pytest.raises(UncertaintyError, match="reserve"):
            robust_design(planar, path, uset, bad, 1000)
