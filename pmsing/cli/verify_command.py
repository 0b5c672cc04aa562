"""``pmsing verify``: is a path trackable through the robot's force singularities, and why."""

from __future__ import annotations

import argparse

from ..analysis import verify_path
from ..path import load_path
from .arguments import resolve_robot, print_json
from .progress import progress_bar

HELP = "decide whether a path is trackable (phase-plane analysis) and explain why"
EXAMPLES = """examples:
  pmsing verify robots/planar_2rpr.urdf --path thesis:2 --plot path2.png
  pmsing verify robots/planar_2rpr.urdf --path thesis:4 --json
  pmsing verify robots/stewart_platform.urdf --path robots/paths/stewart_through_singularity.yaml"""


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("verify", help=HELP, description=HELP + ".", epilog=EXAMPLES,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("robot", metavar="ROBOT",
                        help="closed-chain robot file (URDF + <pmsing>), or example-robot-data:NAME (e.g. ur5)")
    parser.add_argument("--open-chain", action="store_true",
                        help="read a plain URDF as an open chain: task = joint space, all joints actuated")
    parser.add_argument("--path", required=True, metavar="SPEC", help="thesis:N (1-6) or a YAML path file")
    parser.add_argument("--grid", type=int, default=1000, metavar="N", help="grid points along s (default 1000)")
    parser.add_argument("--sdot-max", type=float, default=None, metavar="V",
                        help="upper bound on the path velocity ṡ (1/s), default 1000")
    parser.add_argument("--plot", metavar="FILE", help="write the phase-plane figure (PNG, SVG or PDF)")
    parser.add_argument("--portrait", action="store_true", help="draw the phase portrait's slope arrows")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a summary")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    if args.grid < 10:
        raise argparse.ArgumentTypeError("--grid must be at least 10")
    robot = resolve_robot(args.robot, args.open_chain)
    path = load_path(args.path)
    result = verify_path(robot, path, grid_points=args.grid, sdot_upper_bound=args.sdot_max,
                         progress=progress_bar("sampling the path"))
    if args.plot:
        from ..views import plot_verification

        plot_verification(result, args.plot, portrait=args.portrait)
    if args.json:
        print_json(result.as_dict())
        return 0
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
    print(f"elapsed    {result.timings['total']:.2f} s")
    if args.plot:
        print(f"plot       {args.plot}")
    return 0
