"""The robust verdict against enlarging the set, on random nested pairs (docs/robustness.md §6).

    python scripts/check_monotone.py [--paths 2,3,5] [--seeds 0:17] [--grid 1000]

For each seed and thesis path it draws a set A — masses ×[1, 1 + U(0, 0.15)], revolute damping
[0, U(0, 3)] N·m·s/rad, prismatic [0, U(0, 6)] N·s/m, payload [0, U(0, 4)] kg at the task point —
and a set B ⊇ A with every upper bound's excess grown by a factor 1 + U(0, 0.3), verifies both
(tolerance 2 mm) and prints a row per pair. A violation is B trackable while A is refused; the
script exits 1 if it finds one.
"""

from __future__ import annotations

import argparse
import pathlib
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent


def nested_pair(rng: np.random.Generator) -> tuple[dict, dict]:
    """(A, B) as uncertainty documents, B ⊇ A."""
    a = [rng.uniform(0, 0.15), rng.uniform(0, 3), rng.uniform(0, 6), rng.uniform(0, 4.0)]
    grow = 1 + rng.uniform(0, 0.3, 4)
    b = [x * g for x, g in zip(a, grow)]

    def document(v):
        return {"mass_scale": [1.0, 1.0 + v[0]], "damping": {"revolute": [0.0, v[1]], "prismatic": [0.0, v[2]]},
                "payload": {"mass": [0.0, v[3]]}}

    return document(a), document(b)


def show(document: dict) -> str:
    """A set's four upper bounds (mass excess, revolute and prismatic damping, payload)."""
    return (f"{document['mass_scale'][1] - 1:.3g}, {document['damping']['revolute'][1]:.3g}, "
            f"{document['damping']['prismatic'][1]:.3g}, {document['payload']['mass'][1]:.3g}")


def main() -> int:
    from pmsing import load_robot
    from pmsing.path import load_path
    from pmsing.uncertainty import parse_uncertainty
    from pmsing.uncertainty.robust_analysis import robust_verify

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--paths", default="2,3,5")
    parser.add_argument("--seeds", default="0:17", help="first:last+1")
    parser.add_argument("--grid", type=int, default=1000)
    args = parser.parse_args()
    first, last = (int(x) for x in args.seeds.split(":"))
    robot = load_robot(ROOT / "robots" / "planar_2rpr.urdf")
    print("| seed | path | A: mass +, revolute, prismatic damping, payload | B | A | B | s |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    violations = changes = pairs = 0
    for seed in range(first, last):
        rng = np.random.default_rng(seed)
        for n in args.paths.split(","):
            path = load_path(f"thesis:{n}")
            a, b = nested_pair(rng)
            start = time.perf_counter()
            va = robust_verify(robot, path, parse_uncertainty(a), 2e-3, args.grid).robust_trackable
            vb = robust_verify(robot, path, parse_uncertainty(b), 2e-3, args.grid).robust_trackable
            pairs += 1
            changes += va != vb
            violations += vb and not va
            print(f"| {seed} | {n} | {show(a)} | {show(b)} | {va} | {vb}{' **violation**' if vb and not va else ''} | "
                  f"{time.perf_counter() - start:.0f} |", flush=True)
    print(f"\n{pairs} pairs, {changes} where the verdict changes, {violations} violations")
    return 1 if violations else 0


if __name__ == "__main__":
    sys.exit(main())
