#!/usr/bin/env python3
"""Reproduce the thesis's tracking experiments (ch. 3, Examples 15–18) and the Stewart singular path.

Writes docs/experiments.md: one row per run — path, trajectory, controller, plant error, whether the
end was reached, max and RMS path deviation, fraction of time saturated — and, per thesis outcome,
whether pmsing reproduces it (with the reason where it does not).

    python scripts/run_experiments.py [--out docs/experiments.md]
"""

from __future__ import annotations

import argparse
import functools
import pathlib
import sys
import time

import numpy as np

from pmsing.analysis import verify_path
from pmsing.model import load_robot
from pmsing.path import load_path
from pmsing.simulation import PlantParameters
from pmsing.simulation.closed_loop import simulate
from pmsing.trajectory import plan

ROOT = pathlib.Path(__file__).resolve().parent.parent
EXACT = PlantParameters(1.0, 0.0, 0.0)
EX16 = PlantParameters(1.10, 1.0, 3.0)
EX17 = PlantParameters(1.15, 3.0, 6.0)
EX18 = PlantParameters(1.20, 3.0, 6.0)
TRACKED_MM = 2.0  # "tracks the path": reaches the end with max deviation below this
STALL_STEPS, STALL_DS = 100, 1e-3  # a run that loses the path after s stood still this long stalled


@functools.lru_cache(maxsize=None)
def nominal_verification(robot, path_spec):
    """The nominal model's verification of a path (boundary curves, LVC), computed once per path."""
    return verify_path(robot, load_path(path_spec))


def lower_boundary_gap(robot, path_spec, trajectory, kind="lower (b)"):
    """Smallest ṡ of the trajectory above the nominal model's ``kind`` lower boundary curves (1/s)."""
    curves = [c for c in nominal_verification(robot, path_spec).boundary_curves if c.type == kind]
    return min(float(np.min(np.interp(c.s, trajectory.s, trajectory.sdot) - c.sdot)) for c in curves)


def closest_to_lvc(robot, path_spec, s_log, time_log):
    """(s, actual ṡ, LVC) where the run's ṡ came closest to the nominal LVC (where the LVC is > 0)."""
    plane = nominal_verification(robot, path_spec).plane
    lvc = np.interp(s_log, plane.s, np.nan_to_num(plane.lvc))
    sdot = np.gradient(s_log, time_log)
    where = np.flatnonzero(lvc > 0)
    k = where[np.argmin(sdot[where] - lvc[where])]
    return float(s_log[k]), float(sdot[k]), float(lvc[k])


def run(label, robot, path_spec, method, controller, plant, margin=0.0, **kwargs):
    path = load_path(path_spec)
    trajectory = plan(robot, path, method, margin=margin, **kwargs)
    result = simulate(robot, path, trajectory, controller, plant)
    tracked = result.reached_end and result.max_deviation * 1e3 < TRACKED_MM
    # Stalled: s advanced less than STALL_DS during the last STALL_STEPS control steps before the end.
    s_log = result.s
    stalled = (not result.reached_end and s_log.size > STALL_STEPS
               and s_log[-1] - s_log[-STALL_STEPS] < STALL_DS)
    name = method if not margin else f"{method}, margin {margin:g}"
    print(f"{label:8s} {path_spec:12s} {name:26s} {controller:12s} {result!r}", file=sys.stderr)
    return {"label": label, "path": path.name, "trajectory": f"{name} ({trajectory.duration:.3f} s)",
            "controller": controller, "plant": plant.describe(), "reached": result.reached_end,
            "max_mm": result.max_deviation * 1e3, "rms_mm": result.rms_deviation * 1e3,
            "saturated": result.saturated_fraction, "tracked": tracked, "reason": result.reason,
            "stalled": bool(stalled), "stall_s": float(s_log[-1]), "trajectory_object": trajectory,
            "s_log": s_log, "time_log": result.time}


ROBUST_CASES = (  # (label, robot, path spec, uncertainty file)
    ("Ex. 17 set", "planar_2rpr.urdf", "thesis:3", "example17.yaml"),
    ("Ex. 16 set", "planar_2rpr.urdf", "thesis:2", "example16.yaml"),
    ("Ex. 16 set", "planar_2rpr.urdf", "thesis:3", "example16.yaml"),
    ("Ex. 16 set", "planar_2rpr.urdf", "thesis:5", "example16.yaml"),
    ("Stewart 0-5 kg, ±10 %", "stewart_platform.urdf", "paths/stewart_through_singularity.yaml",
     "stewart_payload.yaml"),
)
LIMIT_CASES = (  # (robot, path spec, uncertainty file, upper end of the payload search in kg)
    ("planar_2rpr.urdf", "thesis:2", "example16.yaml", 20.0),
    ("planar_2rpr.urdf", "thesis:2", "leg_pair_payload.yaml", 20.0),
    ("stewart_platform.urdf", "paths/stewart_through_singularity.yaml", "stewart_payload.yaml", 200.0),
)
ROBUST_TOLERANCE = 2e-3
RANDOM_MEMBERS = 50


def robust_case(robot_file: str, spec: str, set_file: str):
    """(robot, path, uncertainty set, grid) of a robust case (thesis paths on 1000 nodes, files on 600)."""
    from pmsing.uncertainty import load_uncertainty

    robot = load_robot(ROOT / "robots" / robot_file)
    path = load_path(spec if spec.startswith("thesis:") else str(ROOT / "robots" / spec))
    uset = load_uncertainty(ROOT / "robots" / "uncertainty" / set_file)
    return robot, path, uset, (1000 if spec.startswith("thesis:") else 600)


def robust_experiments() -> list[str]:
    """Issue 10's must-show: robust plans validated on the full plant at every vertex and 50 random
    members; payload limits with the vertices at the limit and at 1.25 × it."""
    from pmsing.uncertainty.member_runs import choose_members, simulate_members
    from pmsing.uncertainty.robust_analysis import robust_limit, robust_plan

    lines = ["", "## Robust plans (docs/robustness.md)", "",
             f"Tolerance {ROBUST_TOLERANCE * 1e3:g} mm; modified controller; the full plant at every vertex and at "
             f"{RANDOM_MEMBERS} random members (seed 1). 'ratio' = predicted / worst simulated deviation.", "",
             "| set | path | plan (s) | feedback reserve | crossings (s: ṡ, predicted mm) | predicted (mm) | "
             "worst simulated (mm) | ratio | members reaching the end | time to plan (s) |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for label, robot_file, spec, set_file in ROBUST_CASES:
        robot, path, uset, grid = robust_case(robot_file, spec, set_file)
        result = robust_plan(robot, path, uset, ROBUST_TOLERANCE, grid)
        if not result.robust_trackable:
            lines.append(f"| {label} | {pathlib.Path(path.name).name} | — | — | — | — | — | — | refused: {result.reason} | "
                         f"{result.timings['total']:.0f} |")
            continue
        runs = simulate_members(robot, path, result.trajectory, "modified",
                                choose_members(uset, f"vertices+{RANDOM_MEMBERS}", 1))
        worst = max(r.max_deviation for r in runs)
        crossings = "; ".join(f"{c.s:.3f}: {c.sdot:.3g}, {c.predicted_deviation * 1e3:.2f}" for c in result.crossings)
        print(f"robust {label} {path.name}: {result!r}; worst simulated {worst * 1e3:.3f} mm", file=sys.stderr)
        lines.append(f"| {label} | {pathlib.Path(path.name).name} | {result.trajectory.duration:.4f} | {result.reserve:.3g} | {crossings} | "
                     f"{result.predicted_deviation * 1e3:.3f} | {worst * 1e3:.3f} | {result.predicted_deviation / worst:.2f} | "
                     f"{sum(r.reached_end for r in runs)}/{len(runs)} | {result.timings['total']:.0f} |")
    lines += ["", "## Payload limits (`pmsing limits --payload`)", "",
              "| robot | path | set | limit (kg) | refused from (kg) | vertices at the limit: worst (mm), reached | "
              "verifier at 1.25× | limit's plan at the 1.25× vertices: worst (mm), reached |",
              "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for robot_file, spec, set_file, upper in LIMIT_CASES:
        robot, path, uset, grid = robust_case(robot_file, spec, set_file)
        found = robust_limit(robot, path, uset, "payload", ROBUST_TOLERANCE, upper, grid_points=grid)
        limit, at_limit, beyond = found.limit, found.at_limit, found.beyond
        at = simulate_members(robot, path, at_limit.trajectory, "modified",
                              choose_members(uset.scaled("payload", limit), "vertices"))
        over = simulate_members(robot, path, at_limit.trajectory, "modified",
                                choose_members(uset.scaled("payload", 1.25 * limit), "vertices"))
        worst_at, worst_over = max(r.max_deviation for r in at), max(r.max_deviation for r in over)
        print(f"limit {robot_file} {path.name}: {limit:.3g} kg; at {worst_at * 1e3:.3f} mm, 1.25x {worst_over * 1e3:.3f} mm",
              file=sys.stderr)
        lines.append(f"| {robot.name} | {pathlib.Path(path.name).name} | {set_file} | {limit:.4g} | "
                     f"{'—' if found.refused_from is None else format(found.refused_from, '.4g')} | {worst_at * 1e3:.3f}, "
                     f"{sum(r.reached_end for r in at)}/{len(at)} | "
                     f"{'trackable' if beyond.robust_trackable else 'refused: ' + beyond.reason.replace(str(ROOT / 'robots' / 'paths') + '/', '')} | "
                     f"{worst_over * 1e3:.3f}, {sum(r.reached_end for r in over)}/{len(over)} |")
    lines += control_rate_experiments()
    return lines


def control_rate_experiments() -> list[str]:
    """The control rate as a design input (docs/robustness.md §5): Example 17's set on path 3, the
    plans for 1 kHz and for 500 Hz, each run on the full plant at the vertices and the random members."""
    from pmsing.uncertainty.member_runs import choose_members, simulate_members
    from pmsing.uncertainty.robust_analysis import robust_plan

    robot, path, uset, grid = robust_case("planar_2rpr.urdf", "thesis:3", "example17.yaml")
    members = choose_members(uset, f"vertices+{RANDOM_MEMBERS}", 1)
    lines = ["", "## Control rate (`--control-rate`)", "",
             f"Example 17's set on path 3, tolerance {ROBUST_TOLERANCE * 1e3:g} mm; the full plant at every vertex and at "
             f"{RANDOM_MEMBERS} random members (seed 1), its forces held over each control period.", "",
             "| plan for | plan (s) | feedback reserve | predicted (mm) | run at | worst simulated (mm) | "
             "members reaching the end | vertices losing the path |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for planned_rate, run_rates in ((1000.0, (1000.0, 500.0)), (500.0, (500.0,))):
        result = robust_plan(robot, path, uset, ROBUST_TOLERANCE, grid, rate=planned_rate)
        for run_rate in run_rates:
            runs = simulate_members(robot, path, result.trajectory, "modified", members, rate=run_rate)
            worst = max(r.max_deviation for r in runs)
            lost = [r.member.describe() for r in runs if r.kind == "vertex" and not r.reached_end]
            print(f"control rate: plan for {planned_rate:g} Hz run at {run_rate:g} Hz: worst {worst * 1e3:.3f} mm",
                  file=sys.stderr)
            lines.append(f"| {planned_rate:g} Hz | {result.trajectory.duration:.4f} | {result.reserve:.3g} | "
                         f"{result.predicted_deviation * 1e3:.3f} | {run_rate:g} Hz | {worst * 1e3:.3f} | "
                         f"{sum(r.reached_end for r in runs)}/{len(runs)} | {'; '.join(lost) or '—'} |")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "docs" / "experiments.md"))
    args = parser.parse_args()
    start = time.perf_counter()
    planar = load_robot(ROOT / "robots" / "planar_2rpr.urdf")
    stewart = load_robot(ROOT / "robots" / "stewart_platform.urdf")
    rows, outcomes = [], []

    def outcome(text, expected, got, reason=""):
        outcomes.append((text, "reproduced" if expected == got else f"not reproduced — {reason}"))

    # Example 15: exact model, conventional control; planned (η) trajectories vs trapezoids.
    for n in (2, 3, 5):
        r = run("Ex. 15", planar, f"thesis:{n}", "eta", "conventional", EXACT)
        rows.append(r)
        outcome(f"Ex. 15, path {n}: the planned trajectory stays on the path (conventional, exact model)", True,
                r["tracked"], f"max deviation {r['max_mm']:.3g} mm")
        t = run("Ex. 15", planar, f"thesis:{n}", "trapezoid", "conventional", EXACT, sdot_peak=10.0)
        rows.append(t)
        outcome(f"Ex. 15, path {n}: a trapezoidal profile deviates (conventional, exact model)", False, t["tracked"],
                f"it tracked with {t['max_mm']:.3g} mm")
    # Example 16: +10 %, damping 1 and 3; both controllers on the planned trajectories.
    for n in (2, 3, 5):
        for controller in ("modified", "conventional"):
            r = run("Ex. 16", planar, f"thesis:{n}", "eta", controller, EX16)
            rows.append(r)
            expected = controller == "modified" or n == 3
            outcome(f"Ex. 16, path {n}: {controller} {'tracks' if expected else 'fails'}", expected, r["tracked"],
                    f"{'tracked' if r['tracked'] else 'failed'}: {r['reason']}, max {r['max_mm']:.3g} mm; pmsing's "
                    "plant (constrained tree dynamics, joint damping) is not the thesis's simulator")
    # Example 17: +15 %, damping 3 and 6, path 3, modified: the thesis's trajectory fails; a margin one.
    r = run("Ex. 17", planar, "thesis:3", "eta", "modified", EX17)
    rows.append(r)
    s_c, sdot_c, lvc_c = closest_to_lvc(planar, "thesis:3", r["s_log"], r["time_log"])
    outcome("Ex. 17, path 3: modified control fails on the thesis's trajectory (too slow, crosses the LVC)", False,
            r["tracked"], f"it tracked ({r['max_mm']:.3g} mm); the actual ṡ came closest to the LVC at s = {s_c:.3g} "
            f"with {sdot_c:.3g} 1/s against the LVC's {lvc_c:.3g} 1/s")
    r = run("beyond", planar, "thesis:3", "time-optimal", "modified", EX17, margin=0.4)
    rows.append(r)
    outcome("Beyond the thesis, Ex. 17 plant, path 3: a margin-planned (40 %) time-optimal trajectory is tracked "
            "by the modified controller within 2 mm", True, r["tracked"], f"max {r['max_mm']:.3g} mm")
    # Example 18: +20 %, damping 3 and 6, path 2. Fig. 3.6's two trajectories are pictures only; the
    # stand-ins are time-optimal trajectories with margins 0.25 (well above the type (b) lower
    # boundary curve near the singular position s = -0.3213) and 0.36 (in the narrow corridor just
    # above it; with 0.38 the path is no longer trackable).
    for label, margin, expected in (("trajectory 1 (kept away from the boundary curves) succeeds", 0.25, True),
                                    ("trajectory 2 (close to a lower boundary curve) stalls near s = -0.32", 0.36,
                                     False)):
        r = run("Ex. 18", planar, "thesis:2", "time-optimal", "modified", EX18, margin=margin)
        gap = lower_boundary_gap(planar, "thesis:2", r["trajectory_object"])
        r["trajectory"] += f"; ≥ {gap:.2f} 1/s above the lower (b) curve"
        rows.append(r)
        stall = f" (pmsing: ṡ → 0 at s = {r['stall_s']:.3g}, then it leaves the path)" if r["stalled"] else ""
        # The same run at 4 kHz: the 1 kHz answer is the controller's, not its control period's.
        fine = simulate(planar, load_path("thesis:2"), r["trajectory_object"], "modified", EX18, rate=4000.0)
        converged = f"; at 4 kHz {'reached the end' if fine.reached_end else fine.reason}, max {fine.max_deviation * 1e3:.3g} mm"
        outcome(f"Ex. 18, path 2: {label}{stall}", expected, r["tracked"] if expected else not r["stalled"],
                f"max {r['max_mm']:.3g} mm{converged}" if expected
                else f"it did not stall: {r['reason']}, max {r['max_mm']:.3g} mm{converged}")
    # The Stewart platform through its singular pose.
    spec = str(ROOT / "robots" / "paths" / "stewart_through_singularity.yaml")
    r = run("Stewart", stewart, spec, "time-optimal", "modified", EX16, margin=0.5, grid_points=600)
    r["path"] = "stewart_through_singularity"
    rows.append(r)
    outcome("Stewart platform: a planned trajectory through the singular pose is tracked by the modified "
            "controller (end reached, < 2 mm)", True, r["tracked"], f"max {r['max_mm']:.3g} mm")
    t = run("Stewart", stewart, spec, "trapezoid", "conventional", EX16, sdot_peak=4.0)
    t["path"] = "stewart_through_singularity"
    rows.append(t)
    outcome("Stewart platform: a trapezoid with the conventional controller saturates and loses the path", False,
            t["tracked"], f"it tracked ({t['max_mm']:.3g} mm)")

    lines = [
        "# Tracking experiments",
        "",
        "Written by `python scripts/run_experiments.py` — do not edit by hand. Plant: the full URDF tree with",
        "its loop closures under Pinocchio's constrained forward dynamics, masses and inertias scaled, viscous",
        "damping at every revolute and prismatic joint — the rotational joints that point closures stand for",
        "included (the leg pair's two end-effector joints, the Stewart legs' spherical joints) — actuator",
        "saturation; controllers at 1 kHz on the",
        "nominal model with K_p = 10000, K_v = 200, K_i = 40, α = 40. 'Tracked' = end reached with max",
        f"deviation < {TRACKED_MM:g} mm. Trajectories: `eta` = Table 2.2's segments as printed; `time-optimal`",
        "with a margin = fraction of each actuator's range reserved for feedback; `trapezoid` = ṡ_peak 10 (planar)",
        "or 4 (Stewart), ramps over 20 % of the path.",
        "",
        "| run | path | trajectory | controller | plant | end reached | max dev. (mm) | RMS dev. (mm) | saturated | tracked |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        lines.append(f"| {r['label']} | {r['path']} | {r['trajectory']} | {r['controller']} | {r['plant']} | "
                     f"{'yes' if r['reached'] else 'no: ' + r['reason']} | {r['max_mm']:.3g} | {r['rms_mm']:.3g} | "
                     f"{r['saturated']:.1%} | {'yes' if r['tracked'] else 'no'} |")
    lines += ["", "## Thesis outcomes", "", "| outcome | pmsing |", "| --- | --- |"]
    lines += [f"| {text} | {verdict} |" for text, verdict in outcomes]
    lines += robust_experiments()
    lines += ["", f"Total wall time {time.perf_counter() - start:.0f} s.", ""]
    pathlib.Path(args.out).write_text("\n".join(lines), encoding="utf-8")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
