"""``pmsing limits``: the largest payload (or mass error) a path stays robustly trackable with."""

from __future__ import annotations

import argparse

from ..path import load_path
from .arguments import add_limit_arguments, number, output_file, print_json, resolve_robot
from .commands import help_for
from .progress import progress_bar
from .robust_options import add_uncertainty_arguments, control_rate, load_set

HELP = help_for("limits")


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("limits", help=HELP, description=HELP + " (bisection on the robust verdict).",
                              formatter_class=argparse.RawDescriptionHelpFormatter, epilog="""examples:
  pmsing limits robots/planar_2rpr.urdf --path thesis:2 --uncertainty robots/uncertainty/example16.yaml --payload
  pmsing limits robots/planar_2rpr.urdf --path thesis:2 --uncertainty set.yaml --mass-scale --tolerance 2mm""")
    p.add_argument("robot", metavar="ROBOT", help="robot file, or example-robot-data:NAME")
    p.add_argument("--open-chain", action="store_true", help="read a plain URDF as an open chain")
    add_limit_arguments(p)
    p.add_argument("--path", required=True, metavar="SPEC", help="thesis:N or a YAML path file")
    add_uncertainty_arguments(p, required=True)
    which = p.add_mutually_exclusive_group(required=True)
    which.add_argument("--payload", action="store_true", help="largest payload mass (kg) at the task frame")
    which.add_argument("--mass-scale", action="store_true", help="largest upper bound of the global mass scale")
    p.add_argument("--upper", type=number("upper", 0, 1e4, low_open=True), default=None, metavar="V",
                   help="search up to V (default 20 kg, or a mass scale of 2)")
    p.add_argument("--steps", type=number("steps", 1, 20, integer=True), default=12, metavar="K",
                   help="at most K bisection steps (default 12; it stops once the refused bound is within 2 %% "
                        "of the trackable one)")
    p.add_argument("--grid", type=number("grid", 50, 100_000, integer=True), default=1000, metavar="N",
                   help="grid points along s (default 1000)")
    p.add_argument("--out", metavar="TRAJ.json", type=output_file("--out"),
                   help="write the robust trajectory at the limit")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..uncertainty.robust_analysis import robust_limit

    robot = resolve_robot(args.robot, args.open_chain, args)
    path = load_path(args.path)
    uset = load_set(args, robot)
    parameter = "payload" if args.payload else "mass-scale"
    found = robust_limit(robot, path, uset, parameter, args.tolerance, args.upper, args.steps, args.grid,
                         progress_bar("robust analysis"), control_rate(args))
    limit, at_limit, beyond = found.limit, found.at_limit, found.beyond
    if args.out and at_limit.trajectory is not None:
        at_limit.trajectory.save(args.out)
    unit = " kg" if parameter == "payload" else ""
    if args.json:
        print_json({"parameter": parameter, "limit": limit, "refused_from": found.refused_from,
                    "tolerance": args.tolerance, "control_rate": at_limit.control_rate,
                    "at_limit": at_limit.as_dict(), "beyond": {"value": 1.25 * limit, **beyond.as_dict()},
                    "out": args.out})
        return 0
    print(f"{parameter} limit {limit:.4g}{unit} on {path.name} within {args.tolerance * 1e3:g} mm "
          f"(predicted {at_limit.predicted_deviation * 1e3:.3g} mm; plan {at_limit.trajectory.duration:.4g} s)")
    if found.refused_from is not None:
        print(f"refused from {found.refused_from:.4g}{unit} (the bisection's other end)")
    else:
        print(f"trackable up to the search's end {limit:.4g}{unit} (--upper searches further)")
    print(f"at 1.25 × the limit: {'robustly trackable' if beyond.robust_trackable else 'refused'} — {beyond.reason}")
    return 0
