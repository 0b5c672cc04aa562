"""``pmsing plan`` and ``pmsing check``: timed trajectories and their dense force check."""

from __future__ import annotations

import argparse

from ..path import load_path
from ..path_dynamics import PathDynamics
from ..trajectory import PhaseTrajectory, check_trajectory, plan
from ..trajectory.planner import METHODS
from .arguments import print_json, resolve_robot
from .progress import progress_bar

PLAN_HELP = "plan a timed trajectory along a path (time-optimal, thesis eta-segments, trapezoid)"
CHECK_HELP = "check a trajectory's actuator forces densely, independent of the planner's grid"


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("plan", help=PLAN_HELP, description=PLAN_HELP + ".",
                              formatter_class=argparse.RawDescriptionHelpFormatter, epilog="""examples:
  pmsing plan robots/planar_2rpr.urdf --path thesis:2 --method time-optimal --out traj.json
  pmsing plan robots/planar_2rpr.urdf --path thesis:3 --method time-optimal --margin 0.15 --out m.json
  pmsing plan robots/planar_2rpr.urdf --path thesis:5 --method eta --out eta.json""")
    p.add_argument("robot", metavar="ROBOT", help="robot file, or example-robot-data:NAME")
    p.add_argument("--open-chain", action="store_true", help="read a plain URDF as an open chain")
    p.add_argument("--path", required=True, metavar="SPEC", help="thesis:N or a YAML path file")
    p.add_argument("--method", required=True, choices=METHODS)
    p.add_argument("--margin", type=float, default=0.0, metavar="F",
                   help="fraction of each actuator's range kept in reserve for feedback (e.g. 0.15)")
    p.add_argument("--segments", metavar="FILE", help="eta: JSON rows [direction, s, sdot, eta_percent]")
    p.add_argument("--grid", type=int, default=1000, metavar="N", help="grid points along s (default 1000)")
    p.add_argument("--sdot-peak", type=float, help="trapezoid: cruise ṡ (1/s), default 10")
    p.add_argument("--ramp", type=float, help="trapezoid: fraction of the path used to accelerate, default 0.2")
    p.add_argument("--out", required=True, metavar="TRAJ.json")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.set_defaults(run=run_plan)

    c = subparsers.add_parser("check", help=CHECK_HELP, description=CHECK_HELP + ".")
    c.add_argument("robot", metavar="ROBOT")
    c.add_argument("--open-chain", action="store_true")
    c.add_argument("--path", required=True, metavar="SPEC")
    c.add_argument("--trajectory", required=True, metavar="TRAJ.json")
    c.add_argument("--samples", type=int, default=50, metavar="K", help="samples per interval (default 50)")
    c.add_argument("--json", action="store_true")
    c.set_defaults(run=run_check)


def run_plan(args: argparse.Namespace) -> int:
    robot = resolve_robot(args.robot, args.open_chain)
    path = load_path(args.path)
    trajectory = plan(robot, path, args.method, args.margin, args.grid, args.segments, args.sdot_peak, args.ramp,
                      progress=progress_bar("planning"))
    trajectory.save(args.out)
    summary = {"method": trajectory.method, "path": path.name, "duration": trajectory.duration,
               "nodes": int(trajectory.s.size), "out": args.out, "margin": args.margin}
    if args.json:
        print_json(summary)
    else:
        print(f"{trajectory.method} trajectory on {path.name}: duration {trajectory.duration:.4f} s, "
              f"{trajectory.s.size} nodes, written to {args.out}")
    return 0


def run_check(args: argparse.Namespace) -> int:
    if args.samples < 1:
        raise argparse.ArgumentTypeError("--samples must be at least 1")
    robot = resolve_robot(args.robot, args.open_chain)
    path = load_path(args.path)
    trajectory = PhaseTrajectory.load(args.trajectory)
    report = check_trajectory(PathDynamics(robot, path), trajectory, args.samples, progress_bar("checking"))
    payload = report.as_dict() | {"duration": trajectory.duration, "method": trajectory.method}
    if args.json:
        print_json(payload)
    else:
        print(f"max force excess {report.max_force_excess:.4g} N at s = {report.worst_s:.6g} "
              f"(unproducible part {report.max_unproducible:.3g} N), {report.samples} samples")
    return 0
