"""``pmsing simulate``: track a planned trajectory on the simulated closed chain."""

from __future__ import annotations

import argparse

from ..path import load_path
from ..simulation.closed_loop import simulate
from ..trajectory import PhaseTrajectory
from ..export.run_table import run_columns
from ..export.tables import table_format, write_table
from .commands import help_for
from .arguments import add_limit_arguments, add_plant_arguments, output_file, plant_parameters, print_json, resolve_robot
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
    add_plant_arguments(p, controller_required=True)
    p.add_argument("--out", metavar="RUN.csv|RUN.parquet", type=output_file("--out"),
                   help="write the run, one row per control step (t, s, sdot, s_ref, sdot_ref, x, x_ref, deviation, "
                        "q, qdot, tau and a saturation flag per actuator, closure drift); Parquet needs pandas, pyarrow")
    p.add_argument("--json", action="store_true", help="print the run's summary as JSON")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    parameters = plant_parameters(args)
    if args.out:
        table_format(args.out)  # refuse an unknown extension before the run
    robot = resolve_robot(args.robot, args.open_chain, args)
    path = load_path(args.path)
    trajectory = PhaseTrajectory.load(args.trajectory)
    result = simulate(robot, path, trajectory, args.controller, parameters,
                      progress=progress_bar("simulating"), lost_deviation=args.lost_deviation,
                      record_reference=bool(args.out))
    if args.out:
        write_table(run_columns(result, robot), args.out)
    if args.json:
        print_json(result.as_dict() | ({"out": args.out} if args.out else {}))
    else:
        print(f"{args.controller} controller on {path.name}: {result.reason}; max deviation "
              f"{result.max_deviation * 1e3:.3g} mm, RMS {result.rms_deviation * 1e3:.3g} mm, saturated "
              f"{result.saturated_fraction:.1%} of the time, final s = {result.final_s:.4g}"
              + (f", max rotation deviation {result.max_rotation_deviation * 1e3:.3g} mrad"
                 if robot.task.rotation_rows.stop else "") + " "
              f"({result.elapsed_s:.1f} s wall for {result.simulated_s:.2f} s simulated)"
              + (f"; run written to {args.out}" if args.out else ""))
    return 0
