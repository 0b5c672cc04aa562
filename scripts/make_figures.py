#!/usr/bin/env python3
"""Write the figures in docs/figures/ (linked from the README): for thesis paths 2 and 3 and the
Stewart path, the actuator forces over time (planned and simulated), the simulated (s, ṡ) over the
phase plane, the deviation along s, and a still of the exported animation (headless Chromium).

    python scripts/make_figures.py

It also draws the phase plane and the simulated (s, ṡ) of the zoo's five-bar, 3-RRR and Delta paths.

Plans: time-optimal with a 25 % margin; runs: the modified controller on a plant with +10 % mass and
joint friction (1 N·m·s/rad, 3 N·s/m), the demo's setting.
"""

from __future__ import annotations

import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from pmsing import load_robot  # noqa: E402
from pmsing.analysis import verify_path  # noqa: E402
from pmsing.cli.view_command import animate  # noqa: E402
from pmsing.path import load_path  # noqa: E402
from pmsing.simulation import PlantParameters  # noqa: E402
from pmsing.simulation.closed_loop import simulate  # noqa: E402
from pmsing.trajectory import plan  # noqa: E402
from pmsing.views.tracking_plots import plot_deviation, plot_forces, plot_tracking_phase  # noqa: E402

OUT = ROOT / "docs" / "figures"
CASES = [("path2", ROOT / "robots" / "planar_2rpr.urdf", "thesis:2"),
         ("path3", ROOT / "robots" / "planar_2rpr.urdf", "thesis:3"),
         ("stewart", ROOT / "robots" / "stewart_platform.urdf",
          str(ROOT / "robots" / "paths" / "stewart_through_singularity.yaml"))]
PLANT = PlantParameters(1.1, 1.0, 3.0)
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def screenshot(html: pathlib.Path, target: pathlib.Path, budget_ms: int) -> None:
    with tempfile.TemporaryDirectory() as profile:
        subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--use-angle=swiftshader",
                        "--enable-unsafe-swiftshader", "--window-size=900,700", f"--user-data-dir={profile}",
                        f"--virtual-time-budget={budget_ms}", f"--screenshot={target}", html.as_uri()],
                       check=True, capture_output=True, timeout=180)


def main() -> int:
    OUT.mkdir(parents=True, exist_ok=True)
    for name, robot_file, spec in CASES:
        start = time.perf_counter()
        robot, path = load_robot(robot_file), load_path(spec)
        verification = verify_path(robot, path)
        trajectory = plan(robot, path, "time-optimal", margin=0.25)
        run = simulate(robot, path, trajectory, "modified", PLANT)
        singular = list(verification.singular_s)
        plot_forces(robot, path, OUT / f"{name}_forces.png", trajectory=trajectory, run=run, singular_s=singular)
        plot_tracking_phase(verification, run, OUT / f"{name}_tracking.png", trajectory=trajectory)
        plot_deviation(robot, path, run, OUT / f"{name}_deviation.png", singular_s=singular, lost_deviation=0.01)
        with tempfile.TemporaryDirectory() as folder:
            html = pathlib.Path(folder) / "motion.html"
            summary = animate(robot, path, trajectory, str(html), run, force_colours=True)
            if CHROMIUM:
                # About a third into the playback: the motion is under way and the readout shows s and t.
                screenshot(html, OUT / f"{name}_animation.png", int(1000 * summary["playback_s"] / 3))
        print(f"{name}: {run.reason}, max deviation {run.max_deviation * 1e3:.3g} mm "
              f"({time.perf_counter() - start:.1f} s)")
    from pmsing.views import plot_verification

    zoo = [("zoo_five_bar", ROOT / "robots" / "five_bar.urdf", ROOT / "robots" / "paths" / "five_bar_through_singularity.yaml"),
           ("zoo_planar_3rrr", ROOT / "robots" / "planar_3rrr.urdf", ROOT / "robots" / "paths" / "planar_3rrr_rotation.yaml"),
           ("zoo_delta", ROOT / "robots" / "delta.urdf", ROOT / "robots" / "paths" / "delta_vertical.yaml")]
    for name, robot_file, spec in zoo:
        robot, path = load_robot(robot_file), load_path(str(spec))
        verification = verify_path(robot, path)
        trajectory = plan(robot, path, "time-optimal", margin=0.25)
        run = simulate(robot, path, trajectory, "modified", PlantParameters(1.1))
        plot_verification(verification, OUT / f"{name}_phase_plane.png",
                          trajectories=[("time-optimal, 25 % margin", trajectory)])
        plot_tracking_phase(verification, run, OUT / f"{name}_tracking.png", trajectory=trajectory)
        print(f"{name}: {verification.reason}; {run.reason}, max deviation {run.max_deviation * 1e3:.3g} mm, "
              f"rotation {run.max_rotation_deviation * 1e3:.3g} mrad")
    if not CHROMIUM:
        print("Chromium not found: the animation stills were not written", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
