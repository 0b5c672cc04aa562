"""The deviation predictor's reduced loop against the full plant, over feedback reserves.

For each case (robot, path, uncertainty set) and reserve ρ this plans the robust trajectory at ρ
(the planner's own design step), predicts every vertex's deviation with the reduced loop and
simulates every vertex on the full-tree plant. It prints one row per design: the largest share of
steps the reduced loops spend at a force limit outside the crossing bands (the trust rule's
measure, ``MAX_SATURATED_OUTSIDE``), the reduced/full ratio of the set's worst deviation and of
every member's, and how many members reach the end in each. docs/robustness.md §5 chooses the trust
bound from this table; the bound is therefore calibrated on these cases, not independent of them.

Run: python scripts/calibrate_predictor.py   (about 5 minutes on 2 cores)
"""

from __future__ import annotations

import argparse
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

import run_experiments as experiments  # noqa: E402  (the experiments' case loader)

import pmsing  # noqa: E402
from pmsing.trajectory.exceptions import TrajectoryError  # noqa: E402
from pmsing.uncertainty import deviation, robust_analysis  # noqa: E402
from pmsing.uncertainty.member_runs import simulate_members  # noqa: E402

CASES = (  # (label, robot file, path spec, uncertainty file)
    ("Ex. 16 set, path 2", "planar_2rpr.urdf", "thesis:2", "example16.yaml"),
    ("Ex. 16 set, path 3", "planar_2rpr.urdf", "thesis:3", "example16.yaml"),
    ("Ex. 16 set, path 5", "planar_2rpr.urdf", "thesis:5", "example16.yaml"),
    ("Ex. 17 set, path 3", "planar_2rpr.urdf", "thesis:3", "example17.yaml"),
    ("Ex. 17 set, path 2", "planar_2rpr.urdf", "thesis:2", "example17.yaml"),
    ("Stewart 0-5 kg, ±10 %", "stewart_platform.urdf", "paths/stewart_through_singularity.yaml", "stewart_payload.yaml"),
)
RESERVES = (0.0, 0.025, 0.05, 0.075, 0.1, 0.15, 0.2, 0.3)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reserves", default=",".join(f"{r:g}" for r in RESERVES))
    args = parser.parse_args()
    reserves = [float(r) for r in args.reserves.split(",")]
    print("# Deviation predictor against the full plant, over feedback reserves\n")
    print(f"Written by `python scripts/calibrate_predictor.py > docs/predictor_calibration.md` (pmsing "
          f"{pmsing.__version__}) — do not edit by hand. Each row is one design: the robust plan at reserve ρ, "
          "every vertex predicted by the reduced loop and simulated on the full plant. The trust bound of "
          "docs/robustness.md §5 (the share of steps at a force limit outside the crossing bands, "
          "`MAX_SATURATED_OUTSIDE`) is chosen from this table.\n")
    print("| case | ρ | plan (s) | at a limit outside the bands (max over members) | worst reduced / worst full "
          "(mm) | reduced/full per member | reaching the end: reduced, full |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    designs = []
    for label, robot_file, spec, set_file in CASES:
        robot, path, uset, grid = experiments.robust_case(robot_file, spec, set_file)
        members, shared = uset.vertices(), {}
        for rho in reserves:
            try:
                trajectory, predictions = robust_analysis.robust_design(robot, path, uset, rho, grid,
                                                                        members=members, shared=shared)
            except TrajectoryError:
                print(f"| {label} | {rho:g} | no plan | | | | |", flush=True)
                continue
            runs = simulate_members(robot, path, trajectory, "modified", [(m, "vertex") for m in members])
            at_limit = max(p.saturated_outside_bands for p in predictions)
            worst_reduced = max(p.max_deviation for p in predictions)
            worst_full = max(r.max_deviation for r in runs)
            ratios = [p.max_deviation / r.max_deviation for p, r in zip(predictions, runs) if r.max_deviation > 0]
            reached = (sum(p.reached_end for p in predictions), sum(r.reached_end for r in runs))
            same_reach = all(p.reached_end == r.reached_end for p, r in zip(predictions, runs))
            designs.append((at_limit, worst_reduced / worst_full, min(ratios), same_reach))
            print(f"| {label} | {rho:g} | {trajectory.duration:.3f} | {at_limit:.2%} | {worst_reduced * 1e3:.3f} / "
                  f"{worst_full * 1e3:.3f} | {min(ratios):.3f}–{max(ratios):.3f} | {reached[0]}, {reached[1]} of "
                  f"{len(members)}{'' if same_reach else ' (differ)'} |", flush=True)
    bound = robust_analysis.MAX_SATURATED_OUTSIDE
    inside = [d for d in designs if d[0] <= bound]
    outside = sorted(d for d in designs if d[0] > bound)
    print()
    if inside:
        print(f"designs at a limit on ≤ {bound:.0%} of their steps: {len(inside)}; worst reduced/worst full "
              f"{min(d[1] for d in inside):.3f}–{max(d[1] for d in inside):.3f}; per member ≥ "
              f"{min(d[2] for d in inside):.3f}; reaching the end agrees in {sum(d[3] for d in inside)} of {len(inside)}")
    first_reach = next((d[0] for d in outside if not d[3]), None)
    first_low = next((d[0] for d in outside if d[2] < 1.0 / deviation.PREDICTION_FACTOR), None)
    print(f"above it: first disagreement on reaching the end at {first_reach if first_reach is None else f'{first_reach:.2%}'}, "
          f"first member below 1/{deviation.PREDICTION_FACTOR:g} of the full plant at "
          f"{first_low if first_low is None else f'{first_low:.2%}'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
