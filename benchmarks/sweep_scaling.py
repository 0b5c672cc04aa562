"""Study throughput: the same cases in a plain loop, on Dask with 1 worker process and with 2, in one run.

Targets (issue 13): throughput on 2 workers ≥ 1.7 × that on 1 (2 cores); Dask's overhead on 1 worker
≤ 10 % against the plain loop. Each Dask run starts its own local cluster (its start-up is included).

    python benchmarks/sweep_scaling.py [--cases 2000] [--repeats 2] [--study studies/leg_pair_crossings.yaml]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from pmsing.studies.engine import run_case, run_study  # noqa: E402
from pmsing.studies.study_file import load_study  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cases", type=int, default=2000)
    parser.add_argument("--study", default=os.path.join(ROOT, "studies", "leg_pair_crossings.yaml"))
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    study = load_study(args.study)
    # An even spread over the whole study, so every run sees the same mix of cheap and costly cases.
    step = max(1, len(study.cases) // args.cases)
    study = dataclasses.replace(study, cases=study.cases[::step][: args.cases])
    n = len(study.cases)
    # The host's speed drifts (2× on these shared machines): the three engines alternate, --repeats
    # times, and each is judged by its fastest run.
    times: dict[str, list[float]] = {"loop": [], 1: [], 2: []}
    for _ in range(args.repeats):
        start = time.perf_counter()
        for k, case in enumerate(study.cases):
            run_case(study, k, case)
        times["loop"].append(time.perf_counter() - start)
        for workers in (1, 2):
            with tempfile.TemporaryDirectory() as folder:
                start = time.perf_counter()
                summary = run_study(study, os.path.join(folder, "out.parquet"), workers=workers)
                times[workers].append(time.perf_counter() - start)
                assert summary["computed"] == n
    loop = min(times["loop"])
    walls = {workers: min(times[workers]) for workers in (1, 2)}
    print(f"{n} cases of {study.name} ({study.compute}, grid {study.grid_points}); fastest of {args.repeats} "
          "alternating runs\n")
    print(f"{'engine':28s} {'wall (s)':>9s} {'cases/s':>9s}")
    print(f"{'plain loop (1 process)':28s} {loop:9.1f} {n / loop:9.2f}")
    for workers, wall in walls.items():
        print(f"{f'Dask, {workers} worker process(es)':28s} {wall:9.1f} {n / wall:9.2f}")
    ratio, overhead = walls[1] / walls[2], walls[1] / loop - 1.0
    print(f"\nthroughput 2 workers / 1 worker: {ratio:.2f} (target ≥ 1.7)   Dask overhead on 1 worker: "
          f"{overhead:+.1%} (target ≤ 10 %)")
    return 0 if ratio >= 1.7 and overhead <= 0.10 else 1


if __name__ == "__main__":
    sys.exit(main())
