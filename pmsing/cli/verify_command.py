"""``pmsing verify``: is a path trackable through the robot's force singularities, and why."""

from __future__ import annotations

import argparse
import sys

from ..analysis import verify_path
from ..path import load_path
from ..analysis.phase_plane import MAX_GRID_POINTS, MAX_SDOT_UPPER_BOUND, MIN_GRID_POINTS
from ..export.curves import curve_columns
from ..export.tables import table_format, write_table
from .commands import help_for
from .arguments import add_limit_arguments, number, output_file, print_json, resolve_robot
from .progress import progress_bar
from .robust_options import add_uncertainty_arguments, control_rate, load_set, print_robust

#: Exit status when the 13-step and reachability verdicts still disagree after refinement.
EXIT_VERDICTS_DISAGREE = 3

HELP = help_for("verify")
EXAMPLES = """examples:
  pmsing verify robots/planar_2rpr.urdf --path thesis:2 --plot path2.png
  pmsing verify robots/planar_2rpr.urdf --path thesis:4 --json
  pmsing verify robots/stewart_platform.urdf --path robots/paths/stewart_through_singularity.yaml
  pmsing verify robots/planar_2rpr.urdf --path thesis:3 --uncertainty robots/uncertainty/example17.yaml --tolerance 2mm"""


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("verify", help=HELP, description=HELP + ".", epilog=EXAMPLES,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("robot", metavar="ROBOT",
                        help="closed-chain robot file (URDF + <pmsing>), or example-robot-data:NAME (e.g. ur5)")
    parser.add_argument("--open-chain", action="store_true",
                        help="read a plain URDF as an open chain: task = joint space, all joints actuated")
    add_limit_arguments(parser)
    parser.add_argument("--path", required=True, metavar="SPEC", help="thesis:N (1-6) or a YAML path file")
    parser.add_argument("--grid", type=number("grid", MIN_GRID_POINTS, MAX_GRID_POINTS, integer=True), default=1000,
                        metavar="N", help=f"grid points along s, {MIN_GRID_POINTS} to {MAX_GRID_POINTS} (default 1000; "
                                          "doubled automatically while the two verdicts disagree)")
    parser.add_argument("--sdot-max", type=number("sdot-max", 0, MAX_SDOT_UPPER_BOUND, low_open=True), default=None,
                        metavar="V", help="upper bound on the path velocity ṡ in 1/s, > 0 (default 1000)")
    parser.add_argument("--plot", metavar="FILE", type=output_file("--plot"),
                        help="write the phase-plane figure (.png, .svg or .pdf)")
    parser.add_argument("--portrait", action="store_true", help="draw the phase portrait's slope glyphs")
    parser.add_argument("--ylim", type=number("ylim", 0, 1e6, low_open=True), metavar="V",
                        help="clip the plot's ṡ axis at V in 1/s (the view only, never the analysis; "
                             "default: the UVC's maximum)")
    parser.add_argument("--export", metavar="CURVES.csv", type=output_file("--export"),
                        help="write the UVC, LVC, boundary curves and switching points as one table (.csv or .parquet)")
    add_uncertainty_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print JSON instead of a summary")
    parser.set_defaults(run=run)


def run_robust(args: argparse.Namespace, robot, path, rate: float) -> int:
    from ..uncertainty.robust_analysis import robust_verify

    uset = load_set(args, robot)
    result = robust_verify(robot, path, uset, args.tolerance, args.grid, progress=progress_bar("robust analysis"),
                           rate=rate)
    if args.json:
        print_json(result.as_dict())
    else:
        print_robust(result, path, robot)
    return 0


def run(args: argparse.Namespace) -> int:
    if args.export:
        table_format(args.export)
    rate = control_rate(args)  # (refused without --uncertainty, before the robot is loaded)
    robot = resolve_robot(args.robot, args.open_chain, args)
    path = load_path(args.path)
    if args.uncertainty:
        return run_robust(args, robot, path, rate)
    result = verify_path(robot, path, grid_points=args.grid, sdot_upper_bound=args.sdot_max,
                         progress=progress_bar("sampling the path"))
    if args.plot:
        from ..views import plot_verification

        plot_verification(result, args.plot, portrait=args.portrait, ylim=args.ylim)
    if args.export:
        write_table(curve_columns(result), args.export)
    status = 0 if result.verdicts_agree else EXIT_VERDICTS_DISAGREE
    if args.json:
        print_json(result.as_dict())
        return status
    print(f"path       {path.name}  s in [{path.s_start:g}, {path.s_end:g}]  on {robot.name}")
    print(f"verdict    {'TRACKABLE' if result.trackable else 'UNTRACKABLE'}: {result.reason}")
    print(f"locally trackable everywhere: {'yes' if result.locally_trackable else 'no'}")
    print(f"singular positions: {', '.join(f'{s:.4f}' for s in result.singular_s) or 'none'}")
    for p in result.switching_points:
        print(f"switching point  s = {p.s:.4f}  sdot = {p.sdot:.4f}  {p.kind} on the {p.curve.upper()}")
    for c in result.boundary_curves:
        print(f"boundary curve   {c.type:10s} from s = {c.s[0]:.4f} to {c.end_s:.4f} ({c.end_reason})")
    print(f"reachability verdict: {'trackable' if result.reachability.trackable else 'untrackable'}"
          f" ({result.reachability.reason})")
    grid = f"{result.grid_points} nodes" + (f" (refined from {args.grid} after a disagreement)"
                                            if result.grid_points > 2 * args.grid else "")
    print(f"verdicts   {result.summary()}; grid {grid}")
    print(f"elapsed    {result.timings['total']:.2f} s")
    if args.plot:
        print(f"plot       {args.plot}")
    if status:
        print("pmsing: error: the two verdicts disagree even on the finest grid tried; do not rely on either",
              file=sys.stderr)
    return status
