"""Studies on Dask: a study file expands into cases, runs on a local cluster or a given scheduler,
survives a killed worker, resumes from its results, and gives the same rows on 1 and 2 workers."""

from __future__ import annotations

import os
import signal
import threading
import time

import numpy as np
import pytest

pytest.importorskip("dask.distributed")

from pmsing.studies.engine import done_ids, read_results, run_study  # noqa: E402
from pmsing.studies.study_file import StudyError, load_study  # noqa: E402

from conftest import PLANAR, ROOT as ROOT_DIR  # noqa: E402

STUDY = """name: small
robot: {robot}
compute: plan
grid_points: 200
paths:
  family: line
  point_x: {{linspace: [0.46, 0.54, 3]}}
  point_y: 0.0
  angle_deg: {{linspace: [50, 130, 5]}}
  length: 0.12
"""


@pytest.fixture
def study_file(tmp_path):
    path = tmp_path / "small.yaml"
    path.write_text(STUDY.format(robot=PLANAR))
    return path


def test_study_expands_into_the_product_of_its_parameters(study_file):
    study = load_study(study_file)
    assert len(study.cases) == 15 and study.compute == "plan"
    assert sorted({c["angle_deg"] for c in study.cases}) == [50.0, 70.0, 90.0, 110.0, 130.0]
    ids = {study.case_id(c) for c in study.cases}
    assert len(ids) == 15  # distinct content addresses


def test_study_file_errors(tmp_path):
    cases = {
        "unknown key": ("colour: red\n", "unknown key 'colour'"),
        "too many cases": ("", "exceed the limit"),
        "bad compute": ("", "compute"),
    }
    base = STUDY.format(robot=PLANAR)
    texts = {
        "unknown key": base + "colour: red\n",
        "too many cases": base.replace("{linspace: [0.46, 0.54, 3]}", "{linspace: [0.46, 0.54, 2000]}")
                              .replace("{linspace: [50, 130, 5]}", "{linspace: [50, 130, 1000]}"),
        "bad compute": base.replace("compute: plan", "compute: dance"),
    }
    for name, text in texts.items():
        path = tmp_path / f"{name.replace(' ', '_')}.yaml"
        path.write_text(text)
        with pytest.raises(StudyError, match=cases[name][1]):
            load_study(path)


def _rows(frame):
    return [(r.case_id, r.trackable, r.reason, r.duration, r.error) for r in frame.itertuples()]


def test_same_rows_on_one_and_two_workers_and_a_rerun_computes_nothing(study_file, tmp_path):
    study = load_study(study_file)
    one, two = tmp_path / "one.parquet", tmp_path / "two.parquet"
    first = run_study(study, str(one), workers=1)
    assert first["computed"] == 15 and first["errors"] == 0
    run_study(study, str(two), workers=2)
    a, b = read_results(str(one)), read_results(str(two))
    assert _rows(a) == _rows(b)  # bit for bit, in the study's case order
    assert (a["trackable"] == True).sum() >= 10  # noqa: E712 - most short crossings near the middle are trackable
    again = run_study(study, str(one), workers=1)
    assert again["computed"] == 0 and again["cached"] == 15


def test_a_killed_worker_loses_no_case(study_file, tmp_path):
    """A real LocalCluster of two worker processes; one is killed with SIGKILL once rows arrive. Dask
    reschedules its batches: every case ends up exactly once, no error rows."""
    from dask.distributed import Client, LocalCluster

    study = load_study(study_file)
    out = tmp_path / "killed.parquet"
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address=None, silence_logs=50)
    client = Client(cluster)
    try:
        pids = list(client.run(os.getpid).values())
        result = {}
        thread = threading.Thread(target=lambda: result.update(run_study(study, str(out), scheduler=cluster.scheduler_address)))
        thread.start()
        deadline = time.monotonic() + 120
        while not done_ids(str(out)) and time.monotonic() < deadline:
            time.sleep(0.05)
        os.kill(pids[0], signal.SIGKILL)
        thread.join(timeout=300)
        assert not thread.is_alive()
    finally:
        client.close()
        cluster.close()
    frame = read_results(str(out))
    assert result["computed"] == 15 and len(frame) == 15 and frame["case_id"].is_unique
    assert (frame["error"] == "").all()
    assert run_study(study, str(out), workers=1)["computed"] == 0


def test_ctrl_c_keeps_the_rows_written_without_a_traceback(tmp_path):
    """Ctrl-C as a terminal sends it: SIGINT to the whole process group, the two local workers
    included. pmsing exits 130 with its one-line summary and no traceback (from the workers either),
    leaves no process behind, and a rerun computes exactly the cases that were missing."""
    import subprocess
    import sys

    study_path = tmp_path / "larger.yaml"
    study_path.write_text(STUDY.format(robot=PLANAR).replace("[50, 130, 5]", "[40, 140, 20]"))  # 60 cases
    out = tmp_path / "interrupted.parquet"
    process = subprocess.Popen([sys.executable, "-m", "pmsing", "sweep", str(study_path), "--out", str(out),
                                "--workers", "2"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               start_new_session=True, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        deadline = time.monotonic() + 120
        while not (out.is_dir() and done_ids(str(out))) and time.monotonic() < deadline and process.poll() is None:
            time.sleep(0.05)
        os.killpg(process.pid, signal.SIGINT)
        stdout, stderr = process.communicate(timeout=120)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    assert process.returncode == 130, (stdout, stderr)
    assert "Traceback" not in stderr and "KeyboardInterrupt" not in stderr, stderr
    assert "interrupted" in stdout
    with pytest.raises(ProcessLookupError):  # the process group (workers, resource tracker) is gone
        for _ in range(100):
            os.killpg(process.pid, 0)
            time.sleep(0.05)
    written = len(read_results(str(out)))
    assert 0 < written < 60
    summary = run_study(load_study(study_path), str(out), workers=1)
    assert summary["cached"] == written and summary["computed"] == 60 - written
    assert len(read_results(str(out))) == 60


def test_sweep_and_plot_study_command_line(study_file, tmp_path):
    import json
    import subprocess
    import sys

    out = tmp_path / "cli.parquet"
    ran = subprocess.run([sys.executable, "-m", "pmsing", "sweep", str(study_file), "--out", str(out), "--workers", "1",
                          "--json"], capture_output=True, text=True, timeout=300)
    assert ran.returncode == 0, ran.stderr
    assert json.loads(ran.stdout)["computed"] == 15
    figure = tmp_path / "map.png"
    drawn = subprocess.run([sys.executable, "-m", "pmsing", "plot-study", str(out), "--out", str(figure), "--json"],
                           capture_output=True, text=True, timeout=120)
    assert drawn.returncode == 0, drawn.stderr
    counts = json.loads(drawn.stdout)
    assert counts["cases"] == 15 and figure.stat().st_size > 10_000
    # Three rows recomputed by pmsing verify agree exactly.
    frame = read_results(str(out))
    from pmsing import load_robot
    from pmsing.analysis import verify_path
    from pmsing.studies.study_file import line_path

    robot = load_robot(PLANAR)
    for row in frame.iloc[[0, 7, 14]].itertuples():
        result = verify_path(robot, line_path(row._asdict(), "check"), grid_points=200)
        assert result.trackable == row.trackable and result.reason == row.reason
    assert np.isfinite(frame.loc[frame["trackable"] == True, "duration"]).all()  # noqa: E712


def test_spline_family_cases_rebuild_alone(tmp_path):
    """A spline case's path depends on (seed, k) only: rebuilt alone it is the same path; rows carry
    both verdicts' agreement."""
    import numpy as np

    from pmsing.studies.engine import run_case
    from pmsing.studies.study_file import StudyError, load_study, spline_path

    study_file = tmp_path / "s.yaml"
    study_file.write_text(f"robot: {PLANAR}\ncompute: verify\ngrid_points: 200\n"
                          "seed: 7\npaths: {family: spline, count: 6, waypoints: 4, low: [0.4, -0.15], high: [0.6, 0.2]}\n")
    study = load_study(study_file)
    assert len(study.cases) == 6 and len({study.case_id(c) for c in study.cases}) == 6
    a, b = spline_path(study.cases[4], "a"), spline_path(dict(study.cases[4]), "b")
    s = np.linspace(a.s_start, a.s_end, 7)
    assert np.array_equal(a.sample(s)[0], b.sample(s)[0])
    other = spline_path(study.cases[5], "c")
    assert not np.allclose(a.sample(s)[0], other.sample(s)[0])
    rows = [run_case(study, i, c) for i, c in enumerate(study.cases[:3])]
    for row in rows:
        assert row["error"] or row["verdicts_agree"] is True, row
    for bad, message in (("count: 0", "count"), ("count: 3, waypoints: 1", "waypoints"),
                         ("count: 3, low: [0.4], high: [0.6, 0.2]", "low and high"), ("count: 3, knots: 2", "not 'knots'")):
        (tmp_path / "bad.yaml").write_text(f"robot: {PLANAR}\n"
                                           f"paths: {{family: spline, low: [0.4, -0.15], high: [0.6, 0.2], {bad}}}\n")
        with pytest.raises(StudyError, match=message):
            load_study(tmp_path / "bad.yaml")


def test_generator_studies_build_each_design(tmp_path):
    """robot: {generator: stewart, ...}: one case per design; each design's robot is the generator's
    URDF for it (the default design is robots/stewart_platform.urdf), checked design by design."""
    from pmsing.model import load_robot
    from pmsing.model.generators.stewart import StewartDesign, generate_urdf
    from pmsing.studies.engine import _generated_robot, run_case

    library = tmp_path / "paths"
    library.mkdir()
    (library / "p.yaml").write_text((ROOT_DIR / "robots" / "paths" / "stewart_through_singularity.yaml").read_text())
    study_file = tmp_path / "s.yaml"
    study_file.write_text("robot: {generator: stewart, base_radius: [0.45, 0.55], platform_radius: 0.3}\n"
                          "compute: verify\ngrid_points: 150\npaths: {family: file, files: [paths/p.yaml]}\n")
    study = load_study(study_file)
    assert [c["base_radius"] for c in study.cases] == [0.45, 0.55]
    robots = [_generated_robot(study, c) for c in study.cases]
    assert robots[0] is not robots[1]
    # The design changes the geometry: the base joints sit on the requested circle.
    for case, robot in zip(study.cases, robots):
        reference = load_robot(_write(tmp_path / f"{case['base_radius']}.urdf",
                                      generate_urdf(StewartDesign.from_parameters({"base_radius": case["base_radius"],
                                                                                    "platform_radius": 0.3}))))
        assert np.allclose(robot.home_q, reference.home_q)
        frame = robot.model.getFrameId("leg1_cross")
        import pinocchio as pin

        data = robot.model.createData()
        pin.framesForwardKinematics(robot.model, data, robot.home_q)
        assert np.hypot(*data.oMf[frame].translation[:2]) == pytest.approx(case["base_radius"], abs=1e-9)
    rows = [run_case(study, i, c) for i, c in enumerate(study.cases)]
    assert all(not r["error"] and r["trackable"] is not None for r in rows), rows
    for bad, message in (("{generator: stewart, arm_length: 1}", "unknown stewart design parameter"),
                         ("{generator: stewart, base_radius: 9}", "must be a number in"),
                         ("{generator: python, base_radius: 0.5}", "robot.generator must be one of")):
        (tmp_path / "bad.yaml").write_text(f"robot: {bad}\npaths: {{family: file, files: [thesis:2]}}\n")
        with pytest.raises(StudyError, match=message):
            load_study(tmp_path / "bad.yaml")


def _write(path, text):
    path.write_text(text)
    return path


def test_file_family_cases_do_not_depend_on_the_folder_and_follow_the_files(tmp_path):
    """Path files are named relative to the study's folder in rows and content addresses: the same
    study in two folders has the same case ids and rows; editing a path file changes its case id
    (a rerun recomputes it), and the rows hold no absolute path."""
    import shutil

    from pmsing.studies.engine import run_case

    source = ROOT_DIR / "robots" / "paths" / "planar_away_from_singularity.yaml"
    for name in ("a", "b"):
        folder = tmp_path / name
        (folder / "lib").mkdir(parents=True)
        shutil.copy(source, folder / "lib" / "p.yaml")
        shutil.copy(ROOT_DIR / "robots" / "planar_2rpr.urdf", folder / "robot.urdf")
        (folder / "s.yaml").write_text("robot: robot.urdf\ncompute: verify\ngrid_points: 120\n"
                                       "paths: {family: file, files: [lib/p.yaml, thesis:2]}\n")
    first, second = load_study(tmp_path / "a" / "s.yaml"), load_study(tmp_path / "b" / "s.yaml")
    assert [first.case_id(c) for c in first.cases] == [second.case_id(c) for c in second.cases]
    assert first.cases[0]["path"] == "lib/p.yaml"
    row = run_case(second, 0, second.cases[0])
    assert not row["error"] and row["trackable"] is True
    assert str(tmp_path) not in repr(row)
    text = (tmp_path / "b" / "lib" / "p.yaml").read_text()
    (tmp_path / "b" / "lib" / "p.yaml").write_text(text + "\n# edited\n")
    edited = load_study(tmp_path / "b" / "s.yaml")
    assert edited.case_id(edited.cases[0]) != first.case_id(first.cases[0])
    assert edited.case_id(edited.cases[1]) == first.case_id(first.cases[1])  # thesis:2 is unchanged


SIMULATE_STUDY = """name: tracking
robot: {robot}
compute: simulate
uncertainty: set.yaml
members: vertices+2
seed: 4
grid_points: 400
paths:
  family: file
  files: [thesis:5]
"""


def test_simulate_study_rows_equal_the_command_lines_member_runs(tmp_path):
    """compute: simulate on two workers: every row equals, bit for bit, what `pmsing plan --uncertainty`
    followed by `pmsing simulate --uncertainty --members vertices+2 --seed 4` reports for that member
    (a second computation path: the member runs of the command line); a case computed alone in a fresh
    process state gives the same row; plot-study draws the members' runs."""
    import json
    import subprocess
    import sys

    import pmsing.studies.engine as engine

    (tmp_path / "set.yaml").write_text((ROOT_DIR / "robots" / "uncertainty" / "example16.yaml").read_text())
    study_path = tmp_path / "tracking.yaml"
    study_path.write_text(SIMULATE_STUDY.format(robot=PLANAR))
    study = load_study(study_path)
    assert len(study.cases) == 10 and [c["member"] for c in study.cases] == list(range(10))
    out = tmp_path / "tracking.parquet"
    summary = run_study(study, str(out), workers=2)
    assert summary["computed"] == 10 and summary["errors"] == 0
    frame = read_results(str(out))

    trajectory = tmp_path / "t5.json"
    cli = [sys.executable, "-m", "pmsing"]
    subprocess.run(cli + ["plan", str(PLANAR), "--path", "thesis:5", "--method", "time-optimal", "--uncertainty",
                          str(tmp_path / "set.yaml"), "--grid", "400", "--out", str(trajectory)],
                   check=True, capture_output=True, timeout=300)
    ran = subprocess.run(cli + ["simulate", str(PLANAR), "--path", "thesis:5", "--trajectory", str(trajectory),
                                "--uncertainty", str(tmp_path / "set.yaml"), "--members", "vertices+2", "--seed", "4",
                                "--workers", "1", "--json"], check=True, capture_output=True, text=True, timeout=300)
    runs = json.loads(ran.stdout)["runs"]
    assert frame["max_deviation"].tolist() == [r["max_deviation"] for r in runs]
    assert frame["reached_end"].tolist() == [r["reached_end"] for r in runs]
    assert frame["member_kind"].tolist() == [r["kind"] for r in runs] == ["vertex"] * 8 + ["random"] * 2
    assert frame["mass_scale"].tolist() == [r["member"]["mass_scale"] for r in runs]
    assert frame["duration"].iloc[0] == json.loads(trajectory.read_text())["duration"]
    tracked = [r["reached_end"] and r["max_deviation"] <= 2e-3 for r in runs]
    assert frame["trackable"].tolist() == tracked and all(tracked)
    assert (frame["predicted_deviation"] >= frame["max_deviation"]).all()

    engine._TRACKED.clear(), engine._ROBOTS.clear(), engine._SETS.clear()
    alone = engine.run_case(study, 7, study.cases[7])
    assert alone["max_deviation"] == frame["max_deviation"].iloc[7] and alone["case_id"] == frame["case_id"].iloc[7]

    figure = tmp_path / "tracking.png"
    drawn = subprocess.run(cli + ["plot-study", str(out), "--out", str(figure), "--json"], capture_output=True,
                           text=True, timeout=120)
    assert drawn.returncode == 0, drawn.stderr
    assert json.loads(drawn.stdout)["trackable"] == 10 and figure.stat().st_size > 10_000


def test_simulate_study_file_errors(tmp_path):
    (tmp_path / "set.yaml").write_text((ROOT_DIR / "robots" / "uncertainty" / "example16.yaml").read_text())
    base = SIMULATE_STUDY.format(robot=PLANAR)
    texts = {
        "needs the set": (base.replace("uncertainty: set.yaml\n", ""), "compute simulate needs uncertainty"),
        "bad trajectory": (base + "trajectory: fast\n", "simulate takes trajectory"),
        "bad controller": (base + "controller: pid\n", "simulate takes trajectory"),
        "no members": (base.replace("members: vertices+2", "members: 0"), "--members '0'"),
        "members elsewhere": (STUDY.format(robot=PLANAR) + "members: vertices\n", "need compute: simulate"),
        "set outside": (base.replace("uncertainty: set.yaml", "uncertainty: ../set.yaml"), "outside the study's folder"),
    }
    for name, (text, message) in texts.items():
        path = tmp_path / f"{name.replace(' ', '_')}.yaml"
        path.write_text(text)
        with pytest.raises(StudyError, match=message):
            load_study(path)
    (tmp_path / "broken.yaml").write_text("mass_scale: [1.0, 0.5]\n")  # malformed: refused when the study is read
    (tmp_path / "broken_set.yaml").write_text(base.replace("uncertainty: set.yaml", "uncertainty: broken.yaml"))
    with pytest.raises(StudyError, match="uncertainty 'broken.yaml'"):
        load_study(tmp_path / "broken_set.yaml")


def test_study_refuses_an_uncertainty_file_changed_after_reading(tmp_path):
    """The digest a robust or simulate study files its results under is that of the set it read. A
    file edited after the study was read is refused case by case (an error row naming it), not
    computed under the old digest; the unchanged file computes."""
    from pmsing.studies import engine
    from pmsing.uncertainty.uncertainty_file import load_uncertainty_with_digest

    (tmp_path / "set.yaml").write_text((ROOT_DIR / "robots" / "uncertainty" / "example16.yaml").read_text())
    (tmp_path / "s.yaml").write_text(SIMULATE_STUDY.format(robot=PLANAR))
    study = load_study(tmp_path / "s.yaml")
    assert study.uncertainty_digest == load_uncertainty_with_digest(tmp_path / "set.yaml")[1]
    engine._SETS.clear()
    (tmp_path / "set.yaml").write_text((tmp_path / "set.yaml").read_text().replace("1.1", "1.3"))
    row = engine.run_case(study, 0, study.cases[0])
    assert "changed since the study was read" in row["error"]
    engine._SETS.clear()
    again = load_study(tmp_path / "s.yaml")
    assert again.uncertainty_digest != study.uncertainty_digest
    assert engine._study_set(again, again.cases[0]).mass_scale[1] == 1.3


@pytest.mark.parametrize("kappa", [-12.0, -0.5, 3.0, 40.0])
def test_arc_family_paths_are_the_arcs_they_name(kappa):
    """An arc case against the circle's analytic geometry: unit speed (s is arc length), signed
    curvature κ (r′ × r″ = κ), r(L/2) = the point with its tangent at angle_deg, and the points on the
    circle of radius 1/|κ| about p + n/κ (n the tangent's left normal)."""
    import math

    from pmsing.studies.study_file import arc_path

    case = {"point_x": 0.47, "point_y": -0.02, "angle_deg": 65.0, "length": 0.15, "curvature": kappa}
    path = arc_path(case, "arc")
    s = np.linspace(0.0, 0.15, 31)
    r, r1, r2 = (np.array(v, dtype=float) for v in path.sample(s))
    assert np.allclose(np.linalg.norm(r1, axis=1), 1.0, atol=1e-12)
    assert np.allclose(r1[:, 0] * r2[:, 1] - r1[:, 1] * r2[:, 0], kappa, rtol=1e-10)
    theta = math.radians(65.0)
    assert np.allclose(r[15], [0.47, -0.02], atol=1e-14)
    assert np.allclose(r1[15], [math.cos(theta), math.sin(theta)], atol=1e-12)
    centre = np.array([0.47, -0.02]) + np.array([-math.sin(theta), math.cos(theta)]) / kappa
    assert np.allclose(np.linalg.norm(r - centre, axis=1), 1.0 / abs(kappa), rtol=1e-10)


def test_arc_studies_expand_refuse_and_map(tmp_path):
    import json
    import subprocess
    import sys

    from pmsing.studies.study_file import arc_path, line_path

    # Curvature 0 is the line through the point, exactly.
    flat = {"point_x": 0.5, "point_y": 0.0, "angle_deg": 70.0, "length": 0.12, "curvature": 0.0}
    s = np.linspace(0.0, 0.12, 7)
    assert all(np.array_equal(a, b) for a, b in zip(arc_path(flat, "a").sample(s), line_path(flat, "b").sample(s)))
    body = (f"name: arcs\nrobot: {PLANAR}\ncompute: verify\ngrid_points: 150\npaths:\n  family: arc\n"
            "  point_x: 0.5\n  point_y: 0.0\n  angle_deg: {linspace: [60, 120, 3]}\n  length: 0.12\n")
    good = tmp_path / "arcs.yaml"
    good.write_text(body + "  curvature: [-8, 0, 8]\n")
    study = load_study(good)
    assert len(study.cases) == 9 and {c["curvature"] for c in study.cases} == {-8.0, 0.0, 8.0}
    for text, message in [(body, "arc paths need curvature"),
                          (body + "  curvature: 100\n", "at most 2π"),
                          (body + "  curvature: .inf\n", "non-finite"),
                          (body + "  curvature: {random: [0, .inf]}\n", "finite numbers with low"),
                          (body + "  curvature: {random: [5, -5]}\n", "finite numbers with low"),
                          (body + "  radius: 2\n  curvature: 1\n", "arc paths take")]:
        bad = tmp_path / "bad.yaml"
        bad.write_text(text)
        with pytest.raises(StudyError, match=message):
            load_study(bad)
    out = tmp_path / "arcs.parquet"
    assert run_study(study, str(out), workers=1)["computed"] == 9
    figure = tmp_path / "arcs.png"
    drawn = subprocess.run([sys.executable, "-m", "pmsing", "plot-study", str(out), "--out", str(figure), "--json"],
                           capture_output=True, text=True, timeout=120)
    assert drawn.returncode == 0, drawn.stderr
    assert json.loads(drawn.stdout)["cases"] == 9 and figure.stat().st_size > 10_000


def test_design_payload_limit_is_the_largest_payload_every_path_passes(tmp_path):
    """design_payload_limits on a constructed frame. A case's set holds every payload up to the case's,
    so a pass at 60 kg after a refusal at 40 kg gives the limit 60 (marked as a gap); every payload
    passing gives the axis's largest; none passing gives nan; a design of error rows is failed; a
    payload where one path of two fails does not count. The figure is drawn."""
    import pandas as pd

    from pmsing.views.study_plots import design_payload_limits, plot_design_payload_limits

    payloads = [5.0, 20.0, 40.0, 60.0]
    passes = {(0.4, 0.22): [True, True, False, True], (0.5, 0.22): [True, True, True, True],
              (0.4, 0.28): [False, False, False, False], (0.5, 0.28): None, (0.6, 0.22): [True, True, True, False]}
    rows = []
    for (base, platform), ok in passes.items():
        for k, p in enumerate(payloads):
            for path in ("a", "b"):
                good = ok is not None and (ok[k] or path == "a")
                rows.append({"base_radius": base, "platform_radius": platform, "payload": p, "path": path,
                             "trackable": good if ok is not None else None,
                             "error": "" if ok is not None else "outside the workspace"})
    frame = pd.DataFrame(rows)
    xs, ys, limit, failed, gap = design_payload_limits(frame, "base_radius", "platform_radius")
    assert list(xs) == [0.4, 0.5, 0.6] and list(ys) == [0.22, 0.28]
    assert limit[0, 0] == 60.0 and gap[0, 0] and limit[0, 1] == 60.0 and not gap[0, 1]
    assert limit[0, 2] == 40.0 and not gap[0, 2] and np.isnan(limit[1, 0]) and failed[1, 1]
    figure = tmp_path / "limits.png"
    plot_design_payload_limits(frame, "base_radius", "platform_radius", figure)
    assert figure.stat().st_size > 10_000


def test_results_have_the_same_column_types_whatever_the_batches(tmp_path):
    """A part whose rows all lack a duration (a batch of untrackable cases) stores a null column; the
    results frame still has a float duration column, as when the same rows come in one part."""
    from pmsing.studies.engine import _write_part

    rows = [{"index": k, "case_id": f"c{k}", "trackable": k % 2 == 0, "duration": 0.2 + k if k % 2 == 0 else None,
             "error": ""} for k in range(4)]
    split, whole = tmp_path / "split", tmp_path / "whole"
    split.mkdir(), whole.mkdir()
    _write_part([rows[1], rows[3]], str(split))  # durations all None: a null column in this part
    _write_part([rows[0], rows[2]], str(split))
    _write_part(rows, str(whole))
    a, b = read_results(str(split)), read_results(str(whole))
    assert a["duration"].dtype == b["duration"].dtype == np.float64
    assert a.dtypes.to_dict() == b.dtypes.to_dict() and a.equals(b)
