"""Running a study on Dask: a local cluster by default, any scheduler on request.

* **Engine.** Without ``scheduler``, a ``LocalCluster`` of ``workers`` processes (default: one per core),
  one thread each, bound to 127.0.0.1, no dashboard, started and stopped here. With ``scheduler``
  (``tcp://HOST:PORT``) the cluster is the user's (``dask scheduler`` and ``dask worker``, or
  dask-jobqueue on a batch system) and is left running.
* **Batches.** Cases go out in batches (so the per-task overhead stays small); a worker builds the robot
  once (a per-process cache keyed by the robot file's content), not once per case, and robots are
  never pickled.
* **Nothing lost.** Each finished batch is written at once as its own Parquet part file (atomically) in
  the output directory, one row per case: the inputs, the verdict, the reason, timings, the error if
  the case raised (an error row — a case never aborts the study). A rerun reads the case ids already
  there and computes only the missing ones (content addresses: see ``Study.case_id``). A worker that
  dies has its batches rescheduled by Dask. Ctrl-C cancels the rest and leaves every part written; the
  local cluster's workers ignore it (no traceback from each), the study process stops them.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import time
import uuid
import warnings
from typing import Callable, Optional

from .study_file import Study, StudyError, case_path, case_set

#: Cases per batch at most, and batches per worker aimed at (small batches balance, large ones amortise).
MAX_BATCH = 25
BATCHES_PER_WORKER = 8
#: Retries of a batch whose worker died.
BATCH_RETRIES = 3
#: Dask settings of pmsing's local cluster: its workers' statistical profiler (a stack sample of the
#: running task every 10 ms) and its 20–100 ms housekeeping ticks slowed compute-bound cases by
#: 40–70 % on 2 cores (measured); sampled once a second they cost a few per cent.
QUIET_CLUSTER = {
    "distributed.worker.profile.enabled": False,
    "distributed.worker.profile.interval": "1s",
    "distributed.worker.profile.cycle": "10s",
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.nanny.memory.monitor-interval": "1s",
}

_SETS: dict = {}  # a robust study's uncertainty set, per worker process
_ROBOTS: dict = {}
_TRACKED: dict = {}  # a simulate study's trajectories and members, per worker process (see _simulate_case)


def _robot(study_robot: str, digest: str, task, actuators):
    """The robot of a study, built once per worker process."""
    key = (study_robot, digest, task, actuators)
    robot = _ROBOTS.get(key)
    if robot is None:
        from ..model import load_robot

        robot = _ROBOTS[key] = load_robot(study_robot, task=task, actuators=actuators)
    return robot


def _generated_robot(study: Study, case: dict):
    """A generator study's robot for this case's design, built once per worker and design."""
    import hashlib
    import tempfile

    from ..model import load_robot
    from ..model.generators.stewart import StewartDesign, generate_urdf

    design = tuple((k, case[k]) for k in study.design_parameters)
    robot = _ROBOTS.get(("design", design))
    if robot is None:  # the URDF is generated and written once per design and worker
        text = generate_urdf(StewartDesign.from_parameters(dict(design)))
        digest = hashlib.sha256(text.encode()).hexdigest()[:24]
        folder = os.path.join(tempfile.gettempdir(), f"pmsing-designs-{os.getuid()}")
        os.makedirs(folder, mode=0o700, exist_ok=True)
        target = os.path.join(folder, f"{digest}.urdf")
        temporary = f"{target}.{os.getpid()}.tmp"  # workers on one machine may write the same design
        with open(temporary, "w", encoding="utf-8") as stream:
            stream.write(text)
        os.replace(temporary, target)
        robot = _ROBOTS[("design", design)] = load_robot(target)
    return robot


def run_case(study: Study, index: int, case: dict) -> dict:
    """One case's row (no exception escapes: a failure is an error row)."""
    from ..exceptions import PmsingError

    start = time.perf_counter()
    row = {"index": index, "case_id": study.case_id(case), **case, "compute": study.compute,
           "trackable": None, "reason": "", "singular_count": None, "duration": None, "error": "",
           "elapsed_s": 0.0, "verdicts_agree": None, "grid_used": None}
    if study.compute in ("robust", "simulate"):
        row |= {"reserve": None, "predicted_deviation": None}
    if study.compute == "simulate":
        row |= {"tolerance": study.tolerance, "member_kind": "", "member_description": "", "mass_scale": None,
                "payload_mass": None, "damping_revolute": None, "damping_prismatic": None, "reached_end": None,
                "max_deviation": None, "saturated_fraction": None}
    try:
        from ..analysis import verify_path

        robot = (_generated_robot(study, case) if study.robot.startswith("generator:")
                 else _robot(study.robot, study.robot_digest, study.task, study.actuators))
        robot.reset_warm_start()
        path = case_path(study, case, f"{study.name}[{row['case_id'][:8]}]")
        if study.compute in ("robust", "simulate"):
            (_robust_case if study.compute == "robust" else _simulate_case)(study, robot, path, case, row)
            row["elapsed_s"] = time.perf_counter() - start
            return row
        result = verify_path(robot, path, grid_points=study.grid_points)
        row.update(trackable=bool(result.trackable), reason=result.reason, singular_count=len(result.singular_s),
                   verdicts_agree=result.verdicts_agree, grid_used=result.grid_points)
        if study.compute == "plan" and result.trackable:
            from ..trajectory import plan

            row["duration"] = float(plan(robot, path, "time-optimal", margin=study.margin,
                                         grid_points=study.grid_points).duration)
    except PmsingError as exc:
        row["error"] = " ".join(str(exc).split())[:500]
    except Exception as exc:  # noqa: BLE001 - a study records every failure as a row
        row["error"] = f"{type(exc).__name__}: {' '.join(str(exc).split())[:480]}"
    row["elapsed_s"] = time.perf_counter() - start
    return row


def _study_set(study: Study, case: dict):
    """The case's uncertainty set (the study's file read once per worker, like the robot). A file
    whose content no longer has the study's digest is refused: its results would be filed under
    the digest of another set."""
    from ..uncertainty.uncertainty_file import load_uncertainty_with_digest

    key = (study.uncertainty, study.uncertainty_digest)
    if key not in _SETS:
        uset, digest = load_uncertainty_with_digest(study.uncertainty)
        if digest != study.uncertainty_digest:
            raise StudyError(f"{study.uncertainty}: the uncertainty file changed since the study was read")
        _SETS[key] = uset
    return case_set(_SETS[key], case)


def _robust_case(study: Study, robot, path, case: dict, row: dict) -> None:
    """A robust case: the verdict within the study's tolerance, its plan's duration and reserve."""
    from ..uncertainty.robust_analysis import robust_verify

    result = robust_verify(robot, path, _study_set(study, case), study.tolerance, study.grid_points,
                           rate=study.control_rate)
    worst = result.worst
    row.update(trackable=bool(result.robust_trackable), reason=result.reason,
               singular_count=len(result.crossings),
               duration=None if result.trajectory is None else float(result.trajectory.duration),
               reserve=float(result.reserve), predicted_deviation=None if worst is None else float(worst.predicted_deviation))


def _simulate_case(study: Study, robot, path, case: dict, row: dict) -> None:
    """A simulate case: the path's trajectory (planned once per worker, path and payload, from the
    robot at rest, so every worker plans the same one) tracked on the case's member of the set.
    ``trackable`` is "tracked": the end reached with a maximum deviation within the tolerance."""
    from ..simulation.closed_loop import simulate
    from ..simulation.plant import PlantParameters
    from ..uncertainty.member_runs import choose_members
    from ..uncertainty.uncertainty_file import check_names

    uset = _study_set(study, case)
    check_names(uset, robot)
    path_key = json.dumps({k: v for k, v in case.items() if k != "member"}, sort_keys=True)
    key = (study.robot, study.robot_digest, study.uncertainty_digest, path_key, study.trajectory, study.margin,
           study.tolerance, study.grid_points, study.members, study.seed, study.control_rate)
    if key not in _TRACKED:
        _TRACKED.clear()  # one path at a time: the batches hold consecutive cases (run_case reset the robot)
        if study.trajectory == "robust":
            from ..uncertainty.robust_analysis import robust_plan

            planned = robust_plan(robot, path, uset, study.tolerance, study.grid_points, rate=study.control_rate)
            plan_row = {"reserve": float(planned.reserve), "predicted_deviation": float(planned.predicted_deviation)}
            trajectory = planned.trajectory if planned.robust_trackable else None
            why = None if trajectory is not None else f"no robust plan: {planned.reason}"
        else:
            from ..trajectory import plan

            trajectory = plan(robot, path, "time-optimal", margin=study.margin, grid_points=study.grid_points)
            plan_row, why = {"reserve": study.margin, "predicted_deviation": None}, None
        _TRACKED[key] = (trajectory, plan_row, why, choose_members(uset, study.members, study.seed))
    trajectory, plan_row, why, members = _TRACKED[key]
    member, kind = members[int(case["member"])]
    row.update(plan_row, member_kind=kind, member_description=member.describe(), mass_scale=member.mass_scale,
               payload_mass=member.payload_mass, damping_revolute=member.damping_revolute,
               damping_prismatic=member.damping_prismatic)
    if trajectory is None:
        row.update(trackable=False, reason=why)
        return
    result = simulate(robot, path, trajectory, study.controller, PlantParameters.from_member(member),
                      rate=study.control_rate)
    tracked = bool(result.reached_end and result.max_deviation <= study.tolerance)
    if not result.reached_end:
        reason = result.reason
    else:
        reason = (f"{'tracked within' if tracked else 'reached the end beyond'} {study.tolerance * 1e3:g} mm "
                  f"(max deviation {result.max_deviation * 1e3:.3g} mm)")
    row.update(trackable=tracked, reason=reason, duration=float(trajectory.duration),
               reached_end=bool(result.reached_end), max_deviation=float(result.max_deviation),
               saturated_fraction=float(result.saturated_fraction))


def run_batch(study: Study, cases: list[tuple[int, dict]]) -> list[dict]:
    return [run_case(study, index, case) for index, case in cases]


def _parts(out: str) -> list[str]:
    """The finished part files of a results directory (temporary files are not parts yet), sorted."""
    if not os.path.isdir(out):
        return []
    return sorted(os.path.join(out, n) for n in os.listdir(out) if n.startswith("part-") and n.endswith(".parquet"))


def done_ids(out: str) -> set[str]:
    """Case ids already in the output directory's part files."""
    import pyarrow.parquet as pq

    ids: set[str] = set()
    for part in _parts(out):
        ids.update(pq.read_table(part, columns=["case_id"]).column("case_id").to_pylist())
    return ids


def _write_part(rows: list[dict], out: str) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pylist(rows)
    final = os.path.join(out, f"part-{time.time_ns():020d}-{uuid.uuid4().hex[:8]}.parquet")
    temporary = os.path.join(out, f".tmp-{uuid.uuid4().hex}")
    pq.write_table(table, temporary)
    os.replace(temporary, final)


def run_study(study: Study, out: str, workers: Optional[int] = None, scheduler: Optional[str] = None,
              progress: Optional[Callable[[int, int], None]] = None) -> dict:
    """Run the missing cases of ``study`` into the Parquet directory ``out``; returns a summary."""
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise StudyError("studies need Dask: pip install 'pmsing[studies]'") from None
    if os.path.exists(out) and not os.path.isdir(out):
        raise StudyError(f"{out}: exists and is not a results directory")
    # The robot once here first: a study whose robot does not load is one error, not an error row per case.
    if study.robot.startswith("generator:"):
        if study.cases:
            _generated_robot(study, study.cases[0])
    else:
        _robot(study.robot, study.robot_digest, study.task, study.actuators)
    os.makedirs(out, exist_ok=True)
    done = done_ids(out)
    todo = [(k, c) for k, c in enumerate(study.cases) if study.case_id(c) not in done]
    summary = {"study": study.name, "cases": len(study.cases), "cached": len(study.cases) - len(todo),
               "computed": 0, "errors": 0, "out": os.path.abspath(out), "interrupted": False}
    if not todo:
        return summary | {"elapsed_s": 0.0}
    import dask

    start = time.perf_counter()
    cluster = None
    if scheduler is None:
        count = workers or os.cpu_count() or 1
        with dask.config.set(QUIET_CLUSTER):  # the nannies pass it on to the worker processes
            with warnings.catch_warnings():
                # Without a dashboard the scheduler still serves /health on 127.0.0.1:8787; a second
                # concurrent study moves to a free port, which Dask announces as a warning.
                warnings.filterwarnings("ignore", message="Port 8787 is already in use")
                from .worker_setup import IgnoreInterrupt

                cluster = LocalCluster(n_workers=count, threads_per_worker=1, processes=True, host="127.0.0.1",
                                       dashboard_address=None, silence_logs=50, plugins={IgnoreInterrupt()})
        client = Client(cluster)
    else:  # the user's cluster, with the user's settings
        client = Client(scheduler)
        count = max(1, len(client.scheduler_info().get("workers", {})))
    size = max(1, min(MAX_BATCH, math.ceil(len(todo) / (BATCHES_PER_WORKER * count))))
    batches = [todo[k:k + size] for k in range(0, len(todo), size)]
    finished = 0
    try:
        context = dataclasses.replace(study, cases=())  # what a worker needs, without the case list
        futures = client.map(run_batch, [context] * len(batches), batches, retries=BATCH_RETRIES, pure=False)
        for future in as_completed(futures):
            rows = future.result()
            _write_part(rows, out)
            finished += len(rows)
            summary["computed"] += len(rows)
            summary["errors"] += sum(1 for r in rows if r["error"])
            if progress is not None:
                progress(finished, len(todo))
    except KeyboardInterrupt:
        summary["interrupted"] = True
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return summary | {"elapsed_s": time.perf_counter() - start, "workers": count, "batch": size}


def read_results(out: str):
    """The results as a pandas DataFrame, in the study's case order (stable across runs and workers)."""
    import pandas as pd

    if not os.path.isdir(out):
        raise StudyError(f"{out}: no results directory")
    parts = _parts(out)
    if not parts:
        raise StudyError(f"{out}: holds no results")
    frame = pd.concat([pd.read_parquet(p) for p in parts], ignore_index=True)
    # A part whose rows all lack a value (no plan in a batch of untrackable cases) has a null column,
    # and the concatenation makes it an object column; infer the common type again, so that the
    # frame does not depend on how the cases fell into batches.
    frame = frame.infer_objects()
    return frame.drop_duplicates("case_id", keep="last").sort_values("index").reset_index(drop=True)
