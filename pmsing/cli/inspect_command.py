"""``pmsing inspect``: the task-space dynamics of a robot at one state."""

from __future__ import annotations

import argparse

import numpy as np

from ..model.exceptions import TaskCoordinateError
from .commands import help_for
from .arguments import add_limit_arguments, resolve_robot, parse_numbers, print_json

HELP = help_for("inspect")
EXAMPLES = """examples:
  pmsing inspect robots/planar_2rpr.urdf --x 0.5601,0.0 --xdot=0.03,0.09 --json
  pmsing inspect robots/stewart_platform.urdf --x 0,0,0.7,0,0,0.7071068,0.7071068"""


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "inspect", help=HELP, description=HELP + ".", epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("robot", metavar="ROBOT",
                        help="closed-chain robot file (URDF + <pmsing>), or example-robot-data:NAME (e.g. ur5)")
    parser.add_argument("--open-chain", action="store_true",
                        help="read a plain URDF as an open chain: task = joint space, all joints actuated")
    add_limit_arguments(parser)
    parser.add_argument("--x", help="task coordinates, comma-separated (default: the home pose)")
    parser.add_argument("--xdot", help="task velocity, comma-separated (default: zero)")
    parser.add_argument("--modes", action="store_true",
                        help="list the assembly modes (closed configurations) at the home pose, or at --x, for --mode")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a summary")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    robot = resolve_robot(args.robot, args.open_chain, args)
    x = robot.home_x if args.x is None else robot.task.parse(parse_numbers(args.x, "--x"), "--x")
    if args.modes:
        modes = robot.assembly_modes(x)
        if args.json:
            print_json({"robot": robot.name, "x": x, "actuated_joints": list(robot.actuated_joints),
                        "modes": [m.as_dict() for m in modes]})
            return 0
        with np.printoptions(precision=6, suppress=True, linewidth=120):
            print(f"{len(modes)} assembly modes of {robot.name} at x = {x} ({', '.join(robot.actuated_joints)}):")
            for m in modes:
                print(f"  --mode {m.index}   q_active {m.q_active}   sigma_min/sigma_max {m.sigma_ratio:.3g}")
        return 0
    xdot = np.zeros(robot.dim) if args.xdot is None else robot.task.parse_velocity(parse_numbers(args.xdot, "--xdot"))
    state = robot.dynamics(x, xdot)
    if not (np.all(np.isfinite(state.M)) and np.all(np.isfinite(state.b))):
        raise TaskCoordinateError(f"--xdot {args.xdot}: the dynamics at this state are not finite numbers "
                                  "(the velocity is beyond what floating point can represent)")
    report = {
        "robot": robot.name,
        "task": repr(robot.task),
        "coordinates": list(robot.task.coordinate_names),
        "actuated_joints": list(robot.actuated_joints),
        "x": state.x,
        "xdot": state.xdot,
        "M": state.M,
        "b": state.b,
        "b_velocity": state.b_velocity,
        "b_gravity": state.b_gravity,
        "J": state.J,
        "q_active": state.q_active,
        "qdot_active": state.qdot_active,
        "force_min": robot.force_min,
        "force_max": robot.force_max,
        "sigma_min_J": state.sigma_min_J,
        "sigma_max_J": state.sigma_max_J,
        "closure_residual": state.closure_residual,
    }
    if args.json:
        print_json(report)
        return 0
    with np.printoptions(precision=6, suppress=True, linewidth=120):
        print(f"robot      {robot.name}  ({robot.task!r}, {len(robot.closures)} closures)")
        print(f"x          {state.x}   ({','.join(robot.task.coordinate_names)})")
        print(f"xdot       {state.xdot}")
        print(f"q_active   {state.q_active}   ({', '.join(robot.actuated_joints)})")
        print(f"M =\n{state.M}")
        print(f"b          {state.b}   (velocity {state.b_velocity}, gravity {state.b_gravity})")
        print(f"J =\n{state.J}")
        ratio = state.sigma_min_J / state.sigma_max_J if state.sigma_max_J > 0 else 0.0
        print(f"sigma(J)   min {state.sigma_min_J:.6g}  max {state.sigma_max_J:.6g}  ratio {ratio:.3g}"
              + ("   (force singular)" if ratio < 1e-6 else ""))
        print(f"closure residual {state.closure_residual:.3g}")
    return 0
