"""``pmsing plot``: figures of a planned or simulated motion (forces over time, the simulated phase
plane, the deviation along the path)."""

from __future__ import annotations

import argparse

from .arguments import (add_limit_arguments, add_plant_arguments, number, output_file, plant_parameters, print_json,
                        resolve_robot)
from .commands import help_for
from .progress import progress_bar

HELP = help_for("plot")
KINDS = ("forces", "tracking", "deviation")
EXAMPLES = """kinds:
  forces     actuator forces over time with their limits (thesis Fig. 2.38): the plan's feed-forward
             forces, and with --simulate the forces the controller applied
  tracking   the simulated (s, sdot) drawn over the phase plane (UVC, LVC, boundary curves) with the plan
  deviation  the deviation |x - r(s)| in mm over s, singular positions marked
  (tracking and deviation always simulate; --controller, --mass-scale, --damping choose the run)

examples:
  pmsing plot forces robots/planar_2rpr.urdf --path thesis:2 --trajectory traj.json --out forces.png
  pmsing plot forces robots/planar_2rpr.urdf --path thesis:2 --trajectory traj.json --simulate \\
      --mass-scale 1.1 --damping 1,3 --out forces_run.png
  pmsing plot tracking robots/planar_2rpr.urdf --path thesis:2 --trajectory traj.json --ylim 40 --out phase.png
  pmsing plot deviation robots/stewart_platform.urdf --path robots/paths/stewart_through_singularity.yaml \\
      --trajectory stewart.json --out deviation.png"""


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("plot", help=HELP, description=HELP + ".", epilog=EXAMPLES,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("kind", choices=KINDS, metavar="KIND", help="forces | tracking | deviation (see below)")
    p.add_argument("robot", metavar="ROBOT", help="robot file (URDF + <pmsing>), or example-robot-data:NAME (e.g. ur5)")
    p.add_argument("--open-chain", action="store_true",
                   help="read a plain URDF as an open chain: task = joint space, all joints actuated")
    add_limit_arguments(p)
    p.add_argument("--path", required=True, metavar="SPEC", help="thesis:N (1-6) or a YAML path file (the trajectory's path)")
    p.add_argument("--trajectory", required=True, metavar="TRAJ.json", help="trajectory file written by 'pmsing plan'")
    p.add_argument("--simulate", action="store_true",
                   help="forces: also draw the simulated run's forces (tracking and deviation always simulate)")
    add_plant_arguments(p)
    p.add_argument("--ylim", type=number("ylim", 0, 1e6, low_open=True), metavar="V",
                   help="tracking: clip the ṡ axis at V in 1/s (the view only; default: the UVC's maximum)")
    p.add_argument("--out", required=True, metavar="FIG.png", type=output_file("--out"),
                   help="figure to write (.png, .svg or .pdf)")
    p.add_argument("--json", action="store_true", help="print the figure's file and the run's summary as JSON")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..analysis import verify_path
    from ..path import load_path
    from ..simulation.closed_loop import control_rate_for, simulate
    from ..trajectory import PhaseTrajectory
    from ..trajectory.check import validate_for_path
    from ..views.figure_file import figure_format
    from ..views.motion import singular_parameters
    from ..views.tracking_plots import plot_deviation, plot_forces, plot_tracking_phase

    figure_format(args.out)  # refuse an unknown extension before any work
    parameters = plant_parameters(args)
    robot = resolve_robot(args.robot, args.open_chain, args)
    path = load_path(args.path)
    trajectory = PhaseTrajectory.load(args.trajectory)
    validate_for_path(trajectory, path)
    run_result = None
    if args.kind != "forces" or args.simulate:
        run_result = simulate(robot, path, trajectory, args.controller, parameters, progress=progress_bar("simulating"),
                              lost_deviation=args.lost_deviation,
                              rate=control_rate_for(trajectory))  # (a robust plan's rate)
    if args.kind == "tracking":
        verification = verify_path(robot, path)
        singular = list(verification.singular_s)
        plot_tracking_phase(verification, run_result, args.out, trajectory=trajectory, ylim=args.ylim)
    else:
        singular = singular_parameters(robot, path)  # found again: the trajectory file is not trusted for them
        if args.kind == "forces":
            plot_forces(robot, path, args.out, trajectory=trajectory, run=run_result, singular_s=singular)
        else:
            plot_deviation(robot, path, run_result, args.out, singular_s=singular, lost_deviation=args.lost_deviation)
    summary = {"figure": args.out, "kind": args.kind, "singular_s": singular}
    if run_result is not None:
        summary["run"] = run_result.as_dict()
    if args.json:
        print_json(summary)
    else:
        print(f"{args.kind} figure written to {args.out}"
              + (f"; {args.controller} controller: {run_result.reason}, max deviation "
                 f"{run_result.max_deviation * 1e3:.3g} mm" if run_result is not None else ""))
    return 0
