#!/usr/bin/env python3
"""Write the notebooks in notebooks/ (without outputs); edit the cells here, then run this script."""

from __future__ import annotations

import pathlib

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

ROOT = pathlib.Path(__file__).resolve().parent.parent / "notebooks"
SETUP = """import pathlib, numpy as np, matplotlib.pyplot as plt
ROOT = pathlib.Path.cwd().parent if pathlib.Path.cwd().name == "notebooks" else pathlib.Path.cwd()
%matplotlib inline"""

NOTEBOOKS = {
    "01_quick_start.ipynb": [
        new_markdown_cell("# pmsing quick start\nLoad a closed-chain URDF, look at its task-space dynamics, "
                          "verify a path through a force singularity and plot the phase plane."),
        new_code_cell(SETUP),
        new_code_cell("from pmsing import load_robot\nrobot = load_robot(ROOT / 'robots' / 'planar_2rpr.urdf')\n"
                      "state = robot.dynamics([0.5601, 0.0], [0.03, 0.09])\n"
                      "print(robot)\nprint('M =', state.M.round(3))\nprint('J =', state.J.round(4), ' sigma_min =', state.sigma_min_J)"),
        new_code_cell("from pmsing.path import load_path\nfrom pmsing.analysis import verify_path\n"
                      "result = verify_path(robot, load_path('thesis:2'))\n"
                      "print(result.trackable, result.reason, result.singular_s)"),
        new_code_cell("from pmsing.views import plot_verification\nplot_verification(result, portrait=True);"),
    ],
    "02_thesis_chapter2.ipynb": [
        new_markdown_cell("# Chapter 2: trackability and trajectories\nFigures 2.10 (velocity limit curves), "
                          "2.16 (phase portrait), 2.24 and 2.29–2.32 (boundary curves), 2.33–2.36 (Table 2.2 "
                          "trajectories) and 2.38 (actuator forces along a trajectory), in pmsing's terms."),
        new_code_cell(SETUP + "\nfrom pmsing import load_robot\nfrom pmsing.path import load_path\n"
                      "from pmsing.analysis import verify_path\nfrom pmsing.views import plot_verification\n"
                      "robot = load_robot(ROOT / 'robots' / 'planar_2rpr.urdf')\n"
                      "results = {n: verify_path(robot, load_path(f'thesis:{n}')) for n in range(1, 7)}\n"
                      "for n, r in results.items(): print(n, r.trackable, r.locally_trackable, r.reason)"),
        new_markdown_cell("## Figure 2.10: UVC (thick) and LVC (thin) of the six paths"),
        new_code_cell("fig, axes = plt.subplots(2, 3, figsize=(13, 6), sharex=True)\n"
                      "for ax, (n, r) in zip(axes.flat, results.items()):\n"
                      "    p = r.plane\n    ax.plot(p.s, np.where(p.capped(), np.nan, p.uvc), 'k', lw=2)\n"
                      "    ax.plot(p.s, np.where(p.w_min > 0, p.lvc, np.nan), 'k', lw=1)\n"
                      "    for a, b in p.untrackable_intervals(): ax.axvspan(a, b, color='#f4cccc')\n"
                      "    ax.set_title(f'path {n}'); ax.set_ylim(0, 70)\nfig.tight_layout()"),
        new_markdown_cell("## Figures 2.16 and 2.24: phase portrait and upper boundary curves of path 2"),
        new_code_cell("plot_verification(results[2], portrait=True);"),
        new_markdown_cell("## Figures 2.29–2.32: boundary curves of paths 1, 2, 3, 5"),
        new_code_cell("for n in (1, 3, 5): plot_verification(results[n])"),
        new_markdown_cell("## Figures 2.33–2.36: the trajectories of Table 2.2 and the time-optimal ones"),
        new_code_cell("from pmsing.trajectory import plan\n"
                      "for n in (2, 3, 5):\n"
                      "    eta = plan(robot, load_path(f'thesis:{n}'), 'eta')\n"
                      "    fast = plan(robot, load_path(f'thesis:{n}'), 'time-optimal')\n"
                      "    plot_verification(results[n], trajectories=[('Table 2.2', eta), ('time-optimal', fast)])"),
        new_markdown_cell("## Figure 2.38: actuator forces along the Table 2.2 trajectory of path 2"),
        new_code_cell("from pmsing.path_dynamics import PathDynamics\nfrom pmsing.trajectory.check import force_excess\n"
                      "path = load_path('thesis:2'); d = PathDynamics(robot, path); eta = plan(robot, path, 'eta')\n"
                      "ts = np.linspace(0, eta.duration, 400); taus = []\n"
                      "for t in ts:\n    s, sdot, sddot = eta.state_at_time(t)\n"
                      "    taus.append(force_excess(d.at(s), sdot**2, sddot, d.tau_min, d.tau_max)[2])\n"
                      "plt.figure(figsize=(9, 3.5)); plt.plot(ts, np.array(taus)); plt.axhline(2100, ls=':'); "
                      "plt.axhline(-1800, ls=':')\nplt.xlabel('t (s)'); plt.ylabel('τ (N)'); plt.legend(['leg 1', 'leg 2']);"),
    ],
    "03_thesis_chapter3.ipynb": [
        new_markdown_cell("# Chapter 3: tracking under model errors\nExamples 15–18 with the conventional and "
                          "the modified controller on the simulated closed chain, and the margin result."),
        new_code_cell(SETUP + "\nfrom pmsing import load_robot\nfrom pmsing.path import load_path\n"
                      "from pmsing.trajectory import plan\nfrom pmsing.simulation import PlantParameters\n"
                      "from pmsing.simulation.closed_loop import simulate\n"
                      "robot = load_robot(ROOT / 'robots' / 'planar_2rpr.urdf')"),
        new_markdown_cell("## Example 16: +10 % mass, damping 1 N·m·s/rad and 3 N·s/m"),
        new_code_cell("ex16 = PlantParameters(1.10, 1.0, 3.0)\nruns = {}\n"
                      "for n in (2, 3, 5):\n    path = load_path(f'thesis:{n}'); traj = plan(robot, path, 'eta')\n"
                      "    for c in ('modified', 'conventional'):\n"
                      "        runs[n, c] = r = simulate(robot, path, traj, c, ex16)\n"
                      "        print(n, c, r.reason, f'max {r.max_deviation * 1e3:.2f} mm')"),
        new_code_cell("fig, axes = plt.subplots(1, 3, figsize=(13, 3.5))\n"
                      "for ax, n in zip(axes, (2, 3, 5)):\n    for c in ('modified', 'conventional'):\n"
                      "        r = runs[n, c]; ax.plot(r.s, 1e3 * np.linalg.norm(r.x - r.reference, axis=1), label=c)\n"
                      "    ax.set_title(f'path {n}'); ax.set_xlabel('s'); ax.set_ylabel('deviation (mm)')\naxes[0].legend();"),
        new_markdown_cell("## Example 17 (+15 %, damping 3 and 6) and a margin-planned trajectory"),
        new_code_cell("ex17 = PlantParameters(1.15, 3.0, 6.0); path = load_path('thesis:3')\n"
                      "for label, traj in [('Table 2.2', plan(robot, path, 'eta')),\n"
                      "                    ('time-optimal, 40 % margin', plan(robot, path, 'time-optimal', margin=0.4))]:\n"
                      "    r = simulate(robot, path, traj, 'modified', ex17)\n"
                      "    print(label, f'{traj.duration:.3f} s:', r.reason, f'max {r.max_deviation * 1e3:.2f} mm')"),
        new_markdown_cell("## Example 18 (+20 %), path 2\nTrajectory 1 keeps well above the type (b) lower "
                          "boundary curve near the singular position (margin 0.25); trajectory 2 runs in the narrow "
                          "corridor just above it (margin 0.36) and stalls there: ṡ → 0, then the end effector sags off the path."),
        new_code_cell("ex18 = PlantParameters(1.20, 3.0, 6.0); path = load_path('thesis:2')\n"
                      "plt.figure(figsize=(9, 3.5))\n"
                      "for name, margin in [('trajectory 1', 0.25), ('trajectory 2', 0.36)]:\n"
                      "    r = simulate(robot, path, plan(robot, path, 'time-optimal', margin=margin), 'modified', ex18)\n"
                      "    print(name, r.reason, f'max {r.max_deviation * 1e3:.2f} mm, saturated {r.saturated_fraction:.0%}')\n"
                      "    plt.plot(r.time, r.s, label=name)\n"
                      "plt.axhline(-0.3213, ls=':', c='k'); plt.xlabel('t (s)'); plt.ylabel('s'); plt.legend();"),
    ],
    "04_stewart_platform.ipynb": [
        new_markdown_cell("# The Stewart platform through its singular pose\nVerify a rotation about the vertical "
                          "through Fichter's singularity (90°), plan, simulate and view it in meshcat."),
        new_code_cell(SETUP + "\nfrom pmsing import load_robot\nfrom pmsing.path import load_path\n"
                      "from pmsing.analysis import verify_path\nfrom pmsing.views import plot_verification\n"
                      "robot = load_robot(ROOT / 'robots' / 'stewart_platform.urdf')\n"
                      "path = load_path(str(ROOT / 'robots' / 'paths' / 'stewart_through_singularity.yaml'))\n"
                      "result = verify_path(robot, path)\nprint(result.trackable, result.singular_s)\n"
                      "plot_verification(result);"),
        new_code_cell("from pmsing.trajectory import plan\nfrom pmsing.simulation import PlantParameters\n"
                      "from pmsing.simulation.closed_loop import simulate\n"
                      "traj = plan(robot, path, 'time-optimal', margin=0.5, grid_points=500)\n"
                      "run = simulate(robot, path, traj, 'modified', PlantParameters(1.1, 0.5, 5.0))\n"
                      "print(f'{traj.duration:.3f} s:', run.reason, f'max {run.max_deviation * 1e3:.3f} mm')"),
        new_code_cell("from IPython.display import HTML\nfrom pmsing.views.meshcat_view import export_motion_html\n"
                      "from pmsing.views.motion import singular_points\n"
                      "points = path.sample(np.linspace(path.s_start, path.s_end, 200))[0]\n"
                      "view = export_motion_html(robot, points, list(run.q[::10]), run.time[::10], 'stewart.html', "
                      "run.x[::10], singular_points(robot, path, traj))\n"
                      "HTML('<iframe src=\"stewart.html\" width=\"100%\" height=\"420\"></iframe>')"),
    ],
}


def main() -> None:
    ROOT.mkdir(exist_ok=True)
    for name, cells in NOTEBOOKS.items():
        notebook = new_notebook(cells=cells, metadata={"kernelspec": {"name": "python3", "display_name": "Python 3",
                                                                      "language": "python"}})
        nbformat.write(notebook, ROOT / name)
        print(f"wrote notebooks/{name}")


if __name__ == "__main__":
    main()
