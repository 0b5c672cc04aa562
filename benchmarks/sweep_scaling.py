"""Study throughput: the same cases in a plain loop, on Dask with 1 worker process and with 2, in one run.

Targets (issue 13): throughput on 2 workers ≥ 1.7 × that on 1 (2 cores); Dask's overhead on 1 worker
≤ 10 % against the plain loop. Each Dask run starts its own local cluster (its start-up is included).

The host's speed drifts by 15 % between runs of a few minutes, as much as the overhead bound, so the
table also splits each Dask run's wall time into the cases' own compute (the rows' ``elapsed_s``,
timed inside the workers) and the engine's time (the rest: cluster start-up and shutdown, scheduling,
results sent back and written). The engine's share is measured within one run and does not drift.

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
    import pandas as pd

    times: dict = {"loop": [], 1: [], 2: []}  # (wall, the cases' own compute summed) per run
    for _ in range(args.repeats):
        start = time.perf_counter()
        rows = [run_case(study, k, case) for k, case in enumerate(study.cases)]
        times["loop"].append((time.perf_counter() - start, sum(r["elapsed_s"] for r in rows)))
        for workers in (1, 2):
            with tempfile.TemporaryDirectory() as folder:
                out = os.path.join(folder, "out.parquet")
                start = time.perf_counter()
                summary = run_study(study, out, workers=workers)
                wall = time.perf_counter() - start
                assert summary["computed"] == n
                times[workers].append((wall, float(pd.read_parquet(out, columns=["elapsed_s"])["elapsed_s"].sum())))
    best = {k: min(v) for k, v in times.items()}  # each engine's fastest run
    print(f"{n} cases of {study.name} ({study.compute}, grid {study.grid_points}); fastest of {args.repeats} "
          "alternating runs\n")
    # compute: the rows' elapsed_s summed over the workers; engine: wall - compute / workers
    print(f"{'engine':28s} {'wall (s)':>9s} {'cases/s':>9s} {'compute (s)':>12s} {'engine (s)':>11s}")
    print(f"{'plain loop (1 process)':28s} {best['loop'][0]:9.1f} {n / best['loop'][0]:9.2f} "
          f"{best['loop'][1]:12.1f} {best['loop'][0] - best['loop'][1]:11.1f}")
    for workers in (1, 2):
        wall, compute = best[workers]
        print(f"{f'Dask, {workers} worker process(es)':28s} {wall:9.1f} {n / wall:9.2f} {compute:12.1f} "
              f"{wall - compute / workers:11.1f}")
    ratio, overhead = best[1][0] / best[2][0], best[1][0] / best["loop"][0] - 1.0
    engine_share = (best[1][0] - best[1][1]) / best[1][1]
    print(f"\nthroughput 2 workers / 1 worker: {ratio:.2f} (target ≥ 1.7)   Dask overhead on 1 worker: "
          f"{overhead:+.1%} (target ≤ 10 %)")
    print(f"of which the engine's own time (1 worker, within its run): {engine_share:+.1%}; the cases' compute "
          f"on the worker against the loop: {best[1][1] / best['loop'][1] - 1.0:+.1%} (the host's drift between runs)")
    return 0 if ratio >= 1.7 and overhead <= 0.10 else 1


if __name__ == "__main__":
    sys.exit(main())
