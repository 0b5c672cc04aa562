"""``pmsing view``, ``pmsing animate`` and ``pmsing demo``: the robot and its motion in the browser."""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from ..analysis import verify_path
from ..files import OutputFileError
from ..model import load_robot
from ..path import load_path
from ..simulation import PlantParameters
from ..simulation.closed_loop import control_rate_for, simulate
from ..trajectory import PhaseTrajectory, plan
from .commands import help_for
from .arguments import (add_limit_arguments, add_plant_arguments, number, output_file, parse_numbers, plant_parameters,
                        print_json, resolve_robot)
from .progress import progress_bar

VIEW_HELP = help_for("view")
ANIMATE_HELP = help_for("animate")
DEMO_HELP = help_for("demo")
DEMO_ROBOT = os.path.join(os.path.dirname(__file__), "..", "..", "robots", "planar_2rpr.urdf")


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    v = subparsers.add_parser("view", help=VIEW_HELP, description=VIEW_HELP + ".",
                              formatter_class=argparse.RawDescriptionHelpFormatter, epilog="""examples:
  pmsing view robots/planar_2rpr.urdf --x 0.5,0.1
  pmsing view robots/stewart_platform.urdf --seconds 60
  pmsing view example-robot-data:ur5 --host 0.0.0.0     # reachable from other machines: only if you mean it""")
    v.add_argument("robot", metavar="ROBOT", help="robot file, or example-robot-data:NAME")
    v.add_argument("--open-chain", action="store_true", help="read a plain URDF as an open chain")
    add_limit_arguments(v)
    v.add_argument("--x", help="task coordinates to show, comma-separated (default: home)")
    v.add_argument("--seconds", type=number("seconds", 0, 1e6), default=None,
                   help="serve this long in s, then exit (default: until Ctrl-C or SIGTERM)")
    v.add_argument("--host", default="127.0.0.1",
                   help="address the viewer listens on (default 127.0.0.1: this machine only)")
    v.add_argument("--json", action="store_true", help="print {\"url\": ...} as JSON")
    v.set_defaults(run=run_view)

    a = subparsers.add_parser("animate", help=ANIMATE_HELP, description=ANIMATE_HELP + ".",
                              formatter_class=argparse.RawDescriptionHelpFormatter, epilog="""examples:
  pmsing animate robots/planar_2rpr.urdf --path thesis:2 --trajectory traj.json --html motion.html
  pmsing animate robots/planar_2rpr.urdf --path thesis:2 --trajectory traj.json --simulate \\
      --controller modified --mass-scale 1.1 --damping 1,3 --html tracked.html""")
    a.add_argument("robot", metavar="ROBOT", help="robot file (URDF + <pmsing>), or example-robot-data:NAME (e.g. ur5)")
    a.add_argument("--open-chain", action="store_true", help="read a plain URDF as an open chain: task = joint space, all joints actuated")
    add_limit_arguments(a)
    a.add_argument("--path", required=True, metavar="SPEC", help="thesis:N (1-6) or a YAML path file (the trajectory's path)")
    a.add_argument("--trajectory", required=True, metavar="TRAJ.json", help="trajectory file written by 'pmsing plan'")
    a.add_argument("--simulate", action="store_true",
                   help="animate the simulated (tracked) motion instead of the plan (controller: --controller, "
                        "default modified)")
    add_plant_arguments(a)
    a.add_argument("--speed", type=number("speed", 0, 100, low_open=True), metavar="F",
                   help="playback speed, in (0, 100]: 0.1 plays ten times slower than real time (default: slow "
                        "enough that the motion plays for at least 6 s, never faster than real time)")
    a.add_argument("--force-colours", action="store_true",
                   help="colour each actuator's moving part by its force relative to its limit (blue idle, red at "
                        "the limit)")
    a.add_argument("--html", required=True, metavar="OUT.html", type=output_file("--html"),
                   help="page to write (standalone, works offline)")
    a.add_argument("--json", action="store_true",
                   help="print {html, frames, duration, speed, playback_s} as JSON (duration: of the motion, s)")
    a.set_defaults(run=run_animate)

    d = subparsers.add_parser("demo", help=DEMO_HELP, description=DEMO_HELP + " (the README's main job).",
                              formatter_class=argparse.RawDescriptionHelpFormatter, epilog="""examples:
  pmsing demo
  pmsing demo --out /tmp/demo --json""")
    d.add_argument("--out", default="pmsing-demo", metavar="DIR", help="output folder (default ./pmsing-demo)")
    d.add_argument("--json", action="store_true", help="print the files written and the results as JSON")
    d.set_defaults(run=run_demo)


def run_view(args: argparse.Namespace) -> int:
    import signal

    from ..views.meshcat_view import RobotView

    robot = resolve_robot(args.robot, args.open_chain, args)
    x = robot.home_x if args.x is None else robot.task.parse(parse_numbers(args.x, "--x"), "--x")
    q = robot.configuration(x, robot.home_q)

    def stop(signum, frame):  # SIGTERM: leave through the finally clause, which stops the server
        raise SystemExit(0)

    previous = signal.signal(signal.SIGTERM, stop)
    view = RobotView(robot, host=args.host)
    try:
        view.display(q)
        if args.json:
            print_json({"url": view.url, "x": x})
        else:
            print(f"meshcat: {view.url}", flush=True)
        deadline = None if args.seconds is None else time.monotonic() + args.seconds
        while deadline is None or time.monotonic() < deadline:
            time.sleep(0.2)
    except KeyboardInterrupt:
        pass
    finally:
        view.close()
        signal.signal(signal.SIGTERM, previous)
    return 0


def animate(robot, path, trajectory, html, simulate_run=None, speed=None, force_colours: bool = False) -> dict:
    """Write the animation page of a planned trajectory, or of a simulated run of it."""
    from ..trajectory.check import validate_for_path
    from ..views.meshcat_view import default_speed, export_motion_html
    from ..views.motion import planned_motion, simulated_motion, singular_points

    validate_for_path(trajectory, path)
    path_points = path.sample(np.linspace(path.s_start, path.s_end, 400))[0]
    motion = planned_motion(robot, path, trajectory, with_forces=force_colours) if simulate_run is None \
        else simulated_motion(simulate_run)
    what = "planned" if simulate_run is None else f"simulated, {simulate_run.controller} controller"
    name = os.path.basename(str(path.name))
    export_motion_html(robot, path_points, motion.configurations, motion.times, html, motion.x,
                       singular_points(robot, path, trajectory), speed=speed, path_s=motion.s,
                       forces=motion.forces if force_colours else None, title=f"{name} on {robot.name} ({what})")
    duration = float(motion.times[-1])
    speed = default_speed(duration) if speed is None else float(speed)
    return {"html": os.path.abspath(html), "frames": len(motion.configurations), "duration": duration,
            "speed": speed, "playback_s": duration / speed}


def run_animate(args: argparse.Namespace) -> int:
    robot = resolve_robot(args.robot, args.open_chain, args)
    path = load_path(args.path)
    trajectory = PhaseTrajectory.load(args.trajectory)
    run = None
    if args.simulate:
        run = simulate(robot, path, trajectory, args.controller, plant_parameters(args),
                       progress=progress_bar("simulating"), lost_deviation=args.lost_deviation,
                       rate=control_rate_for(trajectory))  # (a robust plan's rate)
    summary = animate(robot, path, trajectory, args.html, run, speed=args.speed, force_colours=args.force_colours)
    if args.json:
        print_json(summary)
    else:
        print(f"animation of {summary['duration']:.3f} s ({summary['frames']} samples, playing for "
              f"{summary['playback_s']:.1f} s at speed {summary['speed']:.3g}) written to {summary['html']}")
    return 0


def run_demo(args: argparse.Namespace) -> int:
    from ..views import plot_verification

    start = time.perf_counter()
    if os.path.exists(args.out) and not os.path.isdir(args.out):
        raise OutputFileError(f"demo --out {args.out}: exists and is not a directory")
    try:
        os.makedirs(args.out, exist_ok=True)
    except OSError as exc:
        raise OutputFileError(f"demo --out {args.out}: the directory cannot be created ({exc.strerror})") from None
    if not os.access(args.out, os.W_OK | os.X_OK):
        raise OutputFileError(f"demo --out {args.out}: the directory is not writable")
    robot = load_robot(os.path.normpath(DEMO_ROBOT))
    path = load_path("thesis:2")
    print("1/4 verifying thesis path 2 ...", flush=True)
    verification = verify_path(robot, path)
    print(f"    {'trackable' if verification.trackable else 'untrackable'}: {verification.reason}; singular at "
          + ", ".join(f"s = {s:.4f}" for s in verification.singular_s), flush=True)
    print("2/4 planning the time-optimal trajectory with a 25 % margin ...", flush=True)
    trajectory = plan(robot, path, "time-optimal", margin=0.25)
    trajectory_file = os.path.join(args.out, "trajectory.json")
    trajectory.save(trajectory_file)
    print(f"    duration {trajectory.duration:.3f} s", flush=True)
    print("3/4 simulating the modified controller on a plant with +10 % mass and joint friction ...", flush=True)
    run = simulate(robot, path, trajectory, "modified", PlantParameters(1.1, 1.0, 3.0))
    print(f"    {run.reason}; max deviation {run.max_deviation * 1e3:.3g} mm", flush=True)
    print("4/4 writing the phase-plane plot and the animation ...", flush=True)
    plot = os.path.join(args.out, "phase_plane.png")
    plot_verification(verification, plot, trajectories=[("time-optimal, 25 % margin", trajectory)])
    html = os.path.join(args.out, "tracking.html")
    animate(robot, path, trajectory, html, run, force_colours=True)
    summary = {"phase_plane_png": os.path.abspath(plot), "animation_html": os.path.abspath(html),
               "trajectory_json": os.path.abspath(trajectory_file), "trackable": verification.trackable,
               "duration": trajectory.duration, "reached_end": run.reached_end, "max_deviation": run.max_deviation,
               "elapsed_s": time.perf_counter() - start}
    if args.json:
        print_json(summary)
    else:
        print(f"phase plane  {summary['phase_plane_png']}\nanimation    {summary['animation_html']}\n"
              f"trajectory   {summary['trajectory_json']}\ndone in {summary['elapsed_s']:.1f} s")
    return 0
