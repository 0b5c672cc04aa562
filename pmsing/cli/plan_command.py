"""``pmsing plan`` and ``pmsing check``: timed trajectories and their dense force check."""

from __future__ import annotations

import argparse

import yaml

from ..export import ExportError
from ..export.tables import table_format, write_table
from ..export.trajectory_export import ros2_joint_trajectory, trajectory_columns
from ..files import write_text
from ..path import load_path
from ..path_dynamics import PathDynamics
from ..trajectory import PhaseTrajectory, check_trajectory, plan
from ..trajectory.planner import METHODS
from ..analysis.phase_plane import MAX_GRID_POINTS, MIN_GRID_POINTS
from ..trajectory.check import MAX_SAMPLES_PER_INTERVAL, SAMPLES_PER_INTERVAL
from ..trajectory.trapezoid import DEFAULT_PEAK_SDOT, DEFAULT_RAMP, MAX_PEAK_SDOT
from .commands import help_for
from .arguments import add_limit_arguments, number, output_file, print_json, resolve_robot

#: Exit status of ``check`` when the trajectory is not feasible.
EXIT_INFEASIBLE = 4
from .progress import progress_bar
from .robust_options import add_uncertainty_arguments, control_rate, load_set, print_robust

PLAN_HELP = help_for("plan")
CHECK_HELP = help_for("check")


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("plan", help=PLAN_HELP, description=PLAN_HELP + ".",
                              formatter_class=argparse.RawDescriptionHelpFormatter, epilog="""examples:
  pmsing plan robots/planar_2rpr.urdf --path thesis:2 --method time-optimal --out traj.json
  pmsing plan robots/planar_2rpr.urdf --path thesis:3 --method time-optimal --margin 0.15 --out m.json
  pmsing plan robots/planar_2rpr.urdf --path thesis:5 --method eta --out eta.json""")
    p.add_argument("robot", metavar="ROBOT", help="robot file, or example-robot-data:NAME")
    p.add_argument("--open-chain", action="store_true", help="read a plain URDF as an open chain")
    add_limit_arguments(p)
    p.add_argument("--path", required=True, metavar="SPEC", help="thesis:N or a YAML path file")
    p.add_argument("--method", required=True, choices=METHODS,
                   help="time-optimal: the fastest feasible trajectory (checked and repaired); eta: the thesis's "
                        "eta-segments (Table 2.2 on thesis paths, searched automatically on other paths, or "
                        "--segments); trapezoid: the sdot-trapezoid baseline that ignores the dynamics")
    p.add_argument("--margin", type=number("margin", 0, 1, high_open=True, hint="e.g. 0.25"), default=0.0,
                   metavar="F", help="fraction of each actuator's range kept in reserve for feedback, in [0, 1) "
                                     "(e.g. 0.15; default 0)")
    p.add_argument("--segments", metavar="FILE",
                   help="eta: JSON rows [direction F|B, s, sdot in 1/s, eta_percent in 0-100]")
    p.add_argument("--grid", type=number("grid", MIN_GRID_POINTS, MAX_GRID_POINTS, integer=True), default=1000,
                   metavar="N", help=f"grid points along s, {MIN_GRID_POINTS} to {MAX_GRID_POINTS} (default 1000)")
    p.add_argument("--sdot-peak", type=number("sdot-peak", 0, MAX_PEAK_SDOT, low_open=True),
                   help=f"trapezoid: cruise path velocity ṡ in 1/s, at most {MAX_PEAK_SDOT:g} (default {DEFAULT_PEAK_SDOT:g})")
    p.add_argument("--ramp", type=number("ramp", 0, 0.5, low_open=True),
                   help=f"trapezoid: fraction of the path used to accelerate, in (0, 0.5] (default {DEFAULT_RAMP:g})")
    p.add_argument("--out", required=True, metavar="TRAJ.json", type=output_file("--out"),
                   help="trajectory file to write (JSON)")
    p.add_argument("--export", metavar="FILE", type=output_file("--export"),
                   help="also write the trajectory sampled at --rate: .csv/.parquet (t, s, sdot, sddot, x, xdot, "
                        "xddot, and q, qdot, qddot, feed-forward tau per actuator) or .yaml with --format ros2")
    p.add_argument("--rate", type=number("rate", 0, 100_000, low_open=True), default=100.0, metavar="HZ",
                   help="sample rate of --export in Hz (default 100; the end is always included)")
    p.add_argument("--format", choices=("table", "ros2"), default=None,
                   help="--export format: table (.csv/.parquet) or ros2 (trajectory_msgs/JointTrajectory as YAML); "
                        "default from the extension")
    add_uncertainty_arguments(p)
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.set_defaults(run=run_plan)

    c = subparsers.add_parser("check", help=CHECK_HELP, description=CHECK_HELP + (
        ". Exit status 0 when feasible (excess at most 1e-6 of the smallest actuator range), 4 when not."),
        formatter_class=argparse.RawDescriptionHelpFormatter, epilog="""examples:
  pmsing check robots/planar_2rpr.urdf --path thesis:2 --trajectory traj.json
  pmsing check robots/planar_2rpr.urdf --path thesis:2 --trajectory traj.json --samples 200 --json""")
    c.add_argument("robot", metavar="ROBOT", help="robot file, or example-robot-data:NAME")
    c.add_argument("--open-chain", action="store_true", help="read a plain URDF as an open chain")
    add_limit_arguments(c)
    c.add_argument("--path", required=True, metavar="SPEC", help="thesis:N or a YAML path file (the trajectory's path)")
    c.add_argument("--trajectory", required=True, metavar="TRAJ.json", help="trajectory file written by 'pmsing plan'")
    c.add_argument("--samples", type=number("samples", 1, MAX_SAMPLES_PER_INTERVAL, integer=True),
                   default=SAMPLES_PER_INTERVAL, metavar="K",
                   help=f"samples per trajectory interval, both ends included, 1 to {MAX_SAMPLES_PER_INTERVAL} "
                        f"(default {SAMPLES_PER_INTERVAL})")
    c.add_argument("--json", action="store_true", help="print the report as JSON")
    c.set_defaults(run=run_check)


def _export_kind(args: argparse.Namespace) -> str | None:
    if not args.export:
        return None
    kind = args.format or ("ros2" if args.export.lower().endswith((".yaml", ".yml")) else "table")
    if kind == "ros2" and not args.export.lower().endswith((".yaml", ".yml")):
        raise ExportError(f"--export {args.export}: a ROS 2 trajectory is written as .yaml")
    if kind == "table":
        table_format(args.export)
    return kind


def run_plan(args: argparse.Namespace) -> int:
    kind = _export_kind(args)
    rate = control_rate(args)
    robot = resolve_robot(args.robot, args.open_chain, args)
    path = load_path(args.path)
    robust = None
    if args.uncertainty:
        from ..uncertainty import RobustAnalysisError
        from ..uncertainty.robust_analysis import robust_plan

        if args.method != "time-optimal" or args.margin:
            raise RobustAnalysisError("--uncertainty plans with --method time-optimal and derives its own reserve "
                                      "(no --margin)")
        robust = robust_plan(robot, path, load_set(args, robot), args.tolerance, args.grid,
                             progress=progress_bar("robust planning"), rate=rate)
        if not robust.robust_trackable:
            raise RobustAnalysisError(f"{path.name}: no robust plan within {args.tolerance * 1e3:g} mm: {robust.reason}")
        trajectory = robust.trajectory
    else:
        trajectory = plan(robot, path, args.method, args.margin, args.grid, args.segments, args.sdot_peak, args.ramp,
                          progress=progress_bar("planning"))
    trajectory.save(args.out)
    if kind is not None:
        columns = trajectory_columns(robot, path, trajectory, args.rate)
        if kind == "ros2":
            write_text(args.export, yaml.safe_dump(ros2_joint_trajectory(robot, columns), sort_keys=False), "export")
        else:
            write_table(columns, args.export)
    summary = {"method": trajectory.method, "path": path.name, "duration": trajectory.duration,
               "nodes": int(trajectory.s.size), "out": args.out, "margin": args.margin,
               "check": trajectory.meta.get("check"), "export": args.export}
    if robust is not None:
        summary |= {"robust": robust.as_dict()}
    if args.json:
        print_json(summary)
    else:
        print(f"{trajectory.method} trajectory on {path.name}: duration {trajectory.duration:.4f} s, "
              f"{trajectory.s.size} nodes, written to {args.out}")
        if trajectory.meta.get("automatic"):
            print(f"eta-segments searched automatically (Table 2.2 covers thesis paths only): "
                  f"{len(trajectory.meta.get('segments', []))} segments, in the file's meta")
        if args.export:
            print(f"exported at {args.rate:g} Hz to {args.export}")
        if robust is not None:
            print_robust(robust, path, robot)
    return 0


def run_check(args: argparse.Namespace) -> int:
    robot = resolve_robot(args.robot, args.open_chain, args)
    path = load_path(args.path)
    trajectory = PhaseTrajectory.load(args.trajectory)
    report = check_trajectory(PathDynamics(robot, path), trajectory, args.samples, progress_bar("checking"))
    payload = report.as_dict() | {"duration": trajectory.duration, "method": trajectory.method}
    if args.json:
        print_json(payload)
    else:
        unit = report.unit
        print(f"{'feasible' if report.feasible else 'NOT FEASIBLE'}: max force excess {report.max_force_excess:.4g} "
              f"{unit} at s = {report.worst_s:.6g}, t = {report.worst_t:.6g} s (unproducible part "
              f"{report.max_unproducible:.3g} {unit}; tolerance {report.tolerance:.3g}), {report.samples} samples")
        for joint, excess, unit in zip(report.actuator_names, report.actuator_excess, report.actuator_units):
            print(f"  {joint:24s} excess {excess:.4g} {unit}")
    return 0 if report.feasible else EXIT_INFEASIBLE
