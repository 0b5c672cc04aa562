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

from conftest import PLANAR  # noqa: E402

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
