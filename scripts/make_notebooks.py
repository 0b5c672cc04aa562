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
                          "trajectories) and 2.38 (actuator forces along a trajectory), in pmsing's terms. Each "
                          "section states what the thesis reports and whether pmsing reproduces it; the comparisons "
                          "are computed in the cells, not written by hand."),
        new_code_cell(SETUP + "\nfrom pmsing import load_robot\nfrom pmsing.path import load_path\n"
                      "from pmsing.analysis import verify_path\nfrom pmsing.views import plot_verification\n"
                      "robot = load_robot(ROOT / 'robots' / 'planar_2rpr.urdf')\n"
                      "results = {n: verify_path(robot, load_path(f'thesis:{n}')) for n in range(1, 7)}"),
        new_markdown_cell("## The six paths' verdicts\nThe thesis (with the physically correct J): paths 2, 3 "
                          "and 5 trackable; path 1 locally trackable everywhere but globally untrackable; paths 4 "
                          "(near s ≈ −0.8) and 6 (near s ≈ 1.5–1.7) locally untrackable."),
        new_code_cell("thesis = {1: (False, True), 2: (True, True), 3: (True, True), 4: (False, False), "
                      "5: (True, True), 6: (False, False)}  # (trackable, locally trackable everywhere)\n"
                      "for n, r in results.items():\n"
                      "    same = (r.trackable, r.locally_trackable) == thesis[n]\n"
                      "    print(f'path {n}: trackable {r.trackable!s:5}  locally {r.locally_trackable!s:5}  '\n"
                      "          f'{\"reproduced\" if same else \"NOT reproduced\"}  ({r.reason})')"),
        new_markdown_cell("## Figure 2.10: UVC (thick) and LVC (thin) of the six paths\nEach panel shows the "
                          "whole UVC (path 6's rises to about 360 1/s near its singular position); shaded: locally "
                          "untrackable intervals, dotted: singular positions."),
        new_code_cell("fig, axes = plt.subplots(2, 3, figsize=(13, 6.5), sharex=True)\n"
                      "for ax, (n, r) in zip(axes.flat, results.items()):\n"
                      "    p = r.plane; uvc = np.where(p.capped(), np.nan, p.uvc)\n"
                      "    ax.plot(p.s, uvc, 'k', lw=2, label='UVC')\n"
                      "    ax.plot(p.s, np.where(p.admissible & (p.w_min > 0), p.lvc, np.nan), 'k', lw=1, label='LVC')\n"
                      "    for a, b in p.untrackable_intervals(): ax.axvspan(a, b, color='#f4cccc')\n"
                      "    for v in p.singular_s: ax.axvline(v, color='#777', ls=':')\n"
                      "    ax.set_title(f'path {n}'); ax.set_ylim(0, 1.05 * np.nanmax(uvc)); ax.grid(alpha=0.3)\n"
                      "for ax in axes[1]: ax.set_xlabel('s')\nfor ax in axes[:, 0]: ax.set_ylabel('ṡ (1/s)')\n"
                      "axes[0, 0].legend(loc='upper right', fontsize=8); fig.tight_layout()"),
        new_markdown_cell("## Figures 2.16 and 2.24: phase portrait and upper boundary curves of path 2\n"
                          "The thesis finds path 2 trackable: the forward and backward curves from the ends "
                          "and the switching points bound a corridor from s = −2 to s = 5 through both singular "
                          "positions (−0.3213 and 3.4629)."),
        new_code_cell("plot_verification(results[2], portrait=True);\n"
                      "print('singular positions', np.round(results[2].singular_s, 4), '(thesis: -0.3213, 3.4629)')"),
        new_markdown_cell("## Figures 2.29–2.32: boundary curves of paths 1, 3 and 5\nPath 1: an upper boundary "
                          "curve hits the s-axis (globally untrackable); path 3: trackable with an LVC near "
                          "s ≈ 1.56–1.60; path 5: trackable, with the upper (b) discontinuity switching point "
                          "(π, 23.61) of Example 7."),
        new_code_cell("for n in (1, 3, 5): plot_verification(results[n])\n"
                      "point = min(results[5].switching_points, key=lambda p: abs(p.s - np.pi))\n"
                      "print(f'path 5 switching point ({point.s:.3f}, {point.sdot:.2f}), {point.kind} on the '\n"
                      "      f'{point.curve.upper()}; thesis (3.14, 23.61): '\n"
                      "      f'{\"reproduced\" if abs(point.sdot - 23.61) < 0.01 * 23.61 else \"NOT reproduced\"} within 1 %')"),
        new_markdown_cell("## Figures 2.33–2.36: the trajectories of Table 2.2 and the time-optimal ones\n"
                          "The thesis builds Table 2.2's trajectories from η-segments (2.26) and prints no "
                          "durations to compare; pmsing integrates the same segments and, beside them, plans the "
                          "time-optimal trajectory inside the same feasible region."),
        new_code_cell("from pmsing.trajectory import plan\n"
                      "plans = {}\nfor n in (2, 3, 5):\n"
                      "    plans[n] = eta, fast = plan(robot, load_path(f'thesis:{n}'), 'eta'), "
                      "plan(robot, load_path(f'thesis:{n}'), 'time-optimal')\n"
                      "    plot_verification(results[n], trajectories=[('Table 2.2', eta), ('time-optimal', fast)])\n"
                      "    print(f'path {n}: Table 2.2 {eta.duration:.3f} s, time-optimal {fast.duration:.3f} s')"),
        new_markdown_cell("## Figure 2.38: actuator forces along the Table 2.2 trajectory of path 2\nThe thesis "
                          "shows both forces within their limits [−1800, 2100] N along the whole trajectory, with "
                          "jumps at the segments' junctions. `plot_forces` draws the feed-forward forces (2.28) with the "
                          "limits and the times of the singular crossings."),
        new_code_cell("from pmsing.views.tracking_plots import plot_forces\n"
                      "from pmsing.trajectory.check import forces_over_time\nfrom pmsing.path_dynamics import PathDynamics\n"
                      "path = load_path('thesis:2'); eta = plans[2][0]\n"
                      "plot_forces(robot, path, trajectory=eta, singular_s=results[2].singular_s);\n"
                      "_, tau, excess = forces_over_time(PathDynamics(robot, path), eta, np.linspace(0, eta.duration, 2000))\n"
                      "print(f'forces in [{tau.min():.0f}, {tau.max():.0f}] N; largest excess over the limits '\n"
                      "      f'{excess.max():.2g} N: {\"within\" if excess.max() < 1e-6 * 3900 else \"BEYOND\"} the limits, as in the thesis')"),
    ],
    "03_thesis_chapter3.ipynb": [
        new_markdown_cell("# Chapter 3: tracking under model errors\nExamples 15–18 with the conventional and "
                          "the modified controller on the simulated closed chain (Pinocchio's constrained dynamics, "
                          "masses scaled, viscous friction at every joint, actuator saturation). For each example: "
                          "what the thesis reports, what pmsing gets, reproduced or not."),
        new_code_cell(SETUP + "\nfrom pmsing import load_robot\nfrom pmsing.path import load_path\n"
                      "from pmsing.trajectory import plan\nfrom pmsing.simulation import PlantParameters\n"
                      "from pmsing.simulation.closed_loop import simulate\n"
                      "robot = load_robot(ROOT / 'robots' / 'planar_2rpr.urdf')\n"
                      "TRACKED_MM = 2.0  # 'tracked' = end reached with max deviation below 2 mm\n"
                      "def tracked(run): return run.reached_end and run.max_deviation * 1e3 < TRACKED_MM"),
        new_markdown_cell("## Example 16: +10 % mass, damping 1 N·m·s/rad and 3 N·s/m\nThe thesis: both "
                          "methods track path 3; only the modified method tracks paths 2 and 5."),
        new_code_cell("ex16 = PlantParameters(1.10, 1.0, 3.0)\nruns = {}\n"
                      "thesis16 = {(2, 'modified'): True, (2, 'conventional'): False, (3, 'modified'): True,\n"
                      "            (3, 'conventional'): True, (5, 'modified'): True, (5, 'conventional'): False}\n"
                      "for n in (2, 3, 5):\n    path = load_path(f'thesis:{n}'); traj = plan(robot, path, 'eta')\n"
                      "    for c in ('modified', 'conventional'):\n"
                      "        runs[n, c] = r = simulate(robot, path, traj, c, ex16)\n"
                      "        verdict = 'reproduced' if tracked(r) == thesis16[n, c] else 'NOT reproduced'\n"
                      "        print(f'path {n} {c:12s} {r.reason}, max {r.max_deviation * 1e3:.2f} mm: {verdict}')"),
        new_code_cell("fig, axes = plt.subplots(1, 3, figsize=(13, 3.5))\n"
                      "for ax, n in zip(axes, (2, 3, 5)):\n    for c in ('modified', 'conventional'):\n"
                      "        r = runs[n, c]; ax.semilogy(r.s, 1e3 * np.maximum(r.deviation, 1e-7), label=c)\n"
                      "    ax.set_title(f'path {n}'); ax.set_xlabel('s'); ax.set_ylabel('deviation (mm)'); ax.grid(alpha=0.3)\n"
                      "axes[0].legend(); fig.tight_layout()"),
        new_markdown_cell("## Example 17: +15 %, damping 3 and 6, path 3\nThe thesis: the modified method "
                          "**fails** on the Table 2.2 trajectory — its velocity is too low and the motion crosses "
                          "the LVC near s ≈ 1.56–1.60. pmsing's modified controller tracks it instead: its online "
                          "time scaling keeps ṡ well above the LVC there (about 5.4 1/s against the LVC's 3.7), so "
                          "the thesis's failure is **not reproduced**. The plant's friction model and the "
                          "controller's internal saturation handling are not fully specified in the thesis; either "
                          "could explain the difference (docs/experiments.md). A trajectory planned with a 40 % "
                          "margin is tracked too."),
        new_code_cell("ex17 = PlantParameters(1.15, 3.0, 6.0); path = load_path('thesis:3')\n"
                      "for label, traj in [('Table 2.2', plan(robot, path, 'eta')),\n"
                      "                    ('time-optimal, 40 % margin', plan(robot, path, 'time-optimal', margin=0.4))]:\n"
                      "    r = simulate(robot, path, traj, 'modified', ex17)\n"
                      "    print(f'{label} ({traj.duration:.3f} s): {r.reason}, max {r.max_deviation * 1e3:.2f} mm')\n"
                      "    if label == 'Table 2.2':\n"
                      "        print('thesis: fails;', 'pmsing: tracks -> NOT reproduced' if tracked(r) else 'pmsing: fails -> reproduced')"),
        new_markdown_cell("## Example 18 (+20 %), path 2\nThe thesis: trajectory 1, kept away from the boundary "
                          "curves, succeeds; trajectory 2, close to a type (b) lower boundary curve, stalls at "
                          "s ≈ −0.32. The thesis does not give its trajectories; pmsing's stand-ins are "
                          "time-optimal with margins 0.25 (trajectory 1) and 0.36 (trajectory 2, in the narrow "
                          "corridor just above the curve; 0.365 is no longer trackable). pmsing's trajectory 2 "
                          "does **not** stall: it reaches the end, and the same at 4 kHz, so the answer is the "
                          "controller's and not its control period's. (Until 0.3.0.dev4 it stalled at s ≈ −0.15, "
                          "at 1 kHz only: that version's semi-implicit step on s let the reference lead the plant; "
                          "docs/robustness.md §5.)"),
        new_code_cell("ex18 = PlantParameters(1.20, 3.0, 6.0); path = load_path('thesis:2')\n"
                      "plt.figure(figsize=(9, 3.5))\n"
                      "for name, margin in [('trajectory 1', 0.25), ('trajectory 2', 0.36)]:\n"
                      "    traj = plan(robot, path, 'time-optimal', margin=margin)\n"
                      "    r = simulate(robot, path, traj, 'modified', ex18)\n"
                      "    fine = simulate(robot, path, traj, 'modified', ex18, rate=4000.0)\n"
                      "    print(name, r.reason, f'max {r.max_deviation * 1e3:.2f} mm, saturated {r.saturated_fraction:.0%}; '\n"
                      "          f'at 4 kHz: {fine.reason}, max {fine.max_deviation * 1e3:.2f} mm')\n"
                      "    if name == 'trajectory 2':\n"
                      "        print('thesis: stalls;', 'pmsing: stalls -> reproduced' if not r.reached_end else 'pmsing: tracks -> NOT reproduced')\n"
                      "    plt.plot(r.time, r.s, label=name)\n"
                      "plt.axhline(-0.3213, ls=':', c='k', label='singular position')\n"
                      "plt.xlabel('t (s)'); plt.ylabel('s'); plt.legend();"),
        new_markdown_cell("## Try it: margin and plant mass\nMove the sliders: pmsing re-plans path 2 with the "
                          "margin, simulates the modified controller on a plant with that mass scale (damping 1 and "
                          "3), and redraws the simulated (s, ṡ) over the phase plane and the deviation along s. "
                          "(Needs ipywidgets: `pip install -e '.[notebooks]'`.)"),
        new_code_cell("import ipywidgets as widgets\nfrom pmsing.analysis import verify_path\n"
                      "from pmsing.views.tracking_plots import plot_deviation, plot_tracking_phase\n"
                      "path2 = load_path('thesis:2'); verification2 = verify_path(robot, path2, grid_points=400)\n"
                      "def show(margin=0.25, mass_scale=1.1):\n"
                      "    traj = plan(robot, path2, 'time-optimal', margin=margin, grid_points=400)\n"
                      "    run = simulate(robot, path2, traj, 'modified', PlantParameters(mass_scale, 1.0, 3.0))\n"
                      "    plot_tracking_phase(verification2, run, trajectory=traj); plt.show()\n"
                      "    plot_deviation(robot, path2, run, singular_s=verification2.singular_s, lost_deviation=0.01); plt.show()\n"
                      "widgets.interact(show, margin=widgets.FloatSlider(0.25, min=0.0, max=0.45, step=0.05, continuous_update=False),\n"
                      "                 mass_scale=widgets.FloatSlider(1.1, min=0.8, max=1.3, step=0.05, continuous_update=False));"),
    ],
    "04_stewart_platform.ipynb": [
        new_markdown_cell("# The Stewart platform through its singular pose\nBeyond the thesis: a rotation of the "
                          "platform about the vertical from 50° to 130° through Fichter's singular pose (90°) is "
                          "verified, planned with a 50 % margin, simulated with +10 % mass and joint friction, "
                          "drawn and animated."),
        new_code_cell(SETUP + "\nfrom pmsing import load_robot\nfrom pmsing.path import load_path\n"
                      "from pmsing.analysis import verify_path\nfrom pmsing.views import plot_verification\n"
                      "robot = load_robot(ROOT / 'robots' / 'stewart_platform.urdf')\n"
                      "path = load_path(str(ROOT / 'robots' / 'paths' / 'stewart_through_singularity.yaml'))\n"
                      "result = verify_path(robot, path)\nprint(result.trackable, result.reason, result.singular_s)\n"
                      "plot_verification(result, ylim=120);"),
        new_code_cell("from pmsing.trajectory import plan\nfrom pmsing.simulation import PlantParameters\n"
                      "from pmsing.simulation.closed_loop import simulate\n"
                      "from pmsing.views.tracking_plots import plot_forces, plot_tracking_phase\n"
                      "traj = plan(robot, path, 'time-optimal', margin=0.5, grid_points=500)\n"
                      "run = simulate(robot, path, traj, 'modified', PlantParameters(1.1, 0.5, 5.0))\n"
                      "print(f'{traj.duration:.3f} s:', run.reason, f'max {run.max_deviation * 1e3:.3f} mm, '\n"
                      "      f'max rotation {run.max_rotation_deviation * 1e3:.3f} mrad')\n"
                      "plot_forces(robot, path, trajectory=traj, run=run, singular_s=result.singular_s)\n"
                      "plot_tracking_phase(result, run, trajectory=traj);"),
        new_code_cell("from IPython.display import IFrame\nfrom pmsing.views.meshcat_view import export_motion_html\n"
                      "from pmsing.views.motion import simulated_motion, singular_points\n"
                      "points = path.sample(np.linspace(path.s_start, path.s_end, 200))[0]\n"
                      "motion = simulated_motion(run)\n"
                      "export_motion_html(robot, points, motion.configurations, motion.times, 'stewart.html', motion.x,\n"
                      "                   singular_points(robot, path, traj), path_s=motion.s, forces=motion.forces,\n"
                      "                   title='Stewart platform through its singular pose')\n"
                      "IFrame('stewart.html', width='100%', height=480)"),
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
