"""``pmsing simulate``: track a planned trajectory on the simulated closed chain."""

from __future__ import annotations

import argparse
import sys

from ..path import load_path
from ..simulation.closed_loop import CONTROL_RATE, MAX_CONTROL_RATE, MIN_CONTROL_RATE, planned_control_rate, simulate
from ..trajectory import PhaseTrajectory
from ..export.run_table import run_columns
from ..export.tables import table_format, write_table
from .commands import help_for
from .arguments import (add_limit_arguments, add_plant_arguments, number, output_file, plant_parameters, print_json,
                        resolve_robot)
from .robust_options import load_set
from .progress import progress_bar

HELP = help_for("simulate")


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("simulate", help=HELP, description=HELP + ".",
                              formatter_class=argparse.RawDescriptionHelpFormatter, epilog="""examples:
  pmsing simulate robots/planar_2rpr.urdf --path thesis:2 --trajectory traj.json --controller modified \\
      --mass-scale 1.1 --damping 1,3 --json""")
    p.add_argument("robot", metavar="ROBOT", help="robot file (URDF + <pmsing>), or example-robot-data:NAME (e.g. ur5)")
    p.add_argument("--open-chain", action="store_true", help="read a plain URDF as an open chain: task = joint space, all joints actuated")
    add_limit_arguments(p)
    p.add_argument("--path", required=True, metavar="SPEC", help="thesis:N (1-6) or a YAML path file (the trajectory's path)")
    p.add_argument("--trajectory", required=True, metavar="TRAJ.json", help="trajectory file written by 'pmsing plan'")
    add_plant_arguments(p)  # --controller defaults to modified, the law robust plans are designed for
    p.add_argument("--out", metavar="RUN.csv|RUN.parquet", type=output_file("--out"),
                   help="write the run, one row per control step (t, s, sdot, s_ref, sdot_ref, x, x_ref, deviation, "
                        "q, qdot, tau and a saturation flag per actuator, closure drift); Parquet needs pandas, pyarrow")
    p.add_argument("--uncertainty", metavar="FILE",
                   help="simulate members of this uncertainty set instead of one plant (with --members)")
    p.add_argument("--members", default="vertices", metavar="vertices|N|vertices+N",
                   help="with --uncertainty: every vertex, N random members, or both (default vertices)")
    p.add_argument("--seed", type=number("seed", 0, 2**31, integer=True), default=0,
                   help="seed of the random members (default 0)")
    p.add_argument("--workers", type=number("workers", 1, 256, integer=True), default=None,
                   help="worker processes for --members (default: one per core)")
    p.add_argument("--rate", "--control-rate", dest="rate", type=number("rate", MIN_CONTROL_RATE, MAX_CONTROL_RATE),
                   default=None, metavar="HZ",
                   help=f"control rate, in [{MIN_CONTROL_RATE:g}, {MAX_CONTROL_RATE:g}] Hz; forces are held over each "
                        f"period (default: the rate a robust plan was made for, else {CONTROL_RATE:g})")
    p.add_argument("--json", action="store_true", help="print the run's summary as JSON")
    p.set_defaults(run=run)


def run_members(args: argparse.Namespace, robot, path, trajectory) -> int:
    from ..uncertainty.member_runs import choose_members, distribution, simulate_members

    uset = load_set(args, robot)
    members = choose_members(uset, args.members, args.seed)
    runs = simulate_members(robot, path, trajectory, args.controller, members, args.workers, args.lost_deviation,
                            progress=progress_bar("simulating members"), rate=args.rate)
    summary = distribution(runs)
    if args.json:
        print_json({"controller": args.controller, "rate": args.rate, "uncertainty": uset.as_dict(), "distribution": summary,
                    "runs": [r.as_dict() for r in runs]})
        return 0
    for r in runs:
        print(f"{r.kind:6s} {r.member.describe()}: {r.reason}; max deviation {r.max_deviation * 1e3:.3g} mm, "
              f"saturated {r.saturated_fraction:.1%}")
    print(f"{summary['reached_end']}/{summary['members']} members reached the end; max deviation worst "
          f"{summary['worst_max_deviation'] * 1e3:.3g} mm, median {summary['median_max_deviation'] * 1e3:.3g} mm, "
          f"95th percentile {summary['p95_max_deviation'] * 1e3:.3g} mm (control at {args.rate:g} Hz)")
    return 0


def run(args: argparse.Namespace) -> int:
    parameters = plant_parameters(args)
    if args.out:
        table_format(args.out)  # refuse an unknown extension before the run
    robot = resolve_robot(args.robot, args.open_chain, args)
    path = load_path(args.path)
    trajectory = PhaseTrajectory.load(args.trajectory)
    planned = planned_control_rate(trajectory)
    if args.rate is None:
        args.rate = planned if planned is not None else CONTROL_RATE
    elif planned is not None and args.rate != planned:
        print(f"note: this robust plan's deviations were predicted for {planned:g} Hz control; simulating at "
              f"{args.rate:g} Hz", file=sys.stderr)
    if args.uncertainty:
        return run_members(args, robot, path, trajectory)
    result = simulate(robot, path, trajectory, args.controller, parameters,
                      progress=progress_bar("simulating"), lost_deviation=args.lost_deviation,
                      record_reference=bool(args.out), rate=args.rate)
    if args.out:
        write_table(run_columns(result, robot), args.out)
    if args.json:
        print_json({"controller": args.controller, "rate": args.rate} | result.as_dict() | ({"out": args.out} if args.out else {}))
    else:
        print(f"{args.controller} controller at {args.rate:g} Hz on {path.name}: {result.reason}; max deviation "
              f"{result.max_deviation * 1e3:.3g} mm, RMS {result.rms_deviation * 1e3:.3g} mm, saturated "
              f"{result.saturated_fraction:.1%} of the time, final s = {result.final_s:.4g}"
              + (f", max rotation deviation {result.max_rotation_deviation * 1e3:.3g} mrad"
                 if robot.task.rotation_rows.stop else "") + " "
              f"({result.elapsed_s:.1f} s wall for {result.simulated_s:.2f} s simulated)"
              + (f"; run written to {args.out}" if args.out else ""))
    return 0
