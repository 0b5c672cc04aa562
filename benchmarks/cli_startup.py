"""Start-up cost of the command line: wall time of ``pmsing --help`` and of ``pmsing verify ... --json``
against the analysis time that verify reports in its JSON (``elapsed_s``), paired in one run.

Target (issue 12): verify's wall time ≤ its analysis time + 0.3 s — the rest is Python's start, the
imports and the robot file. Runs alternate and the table shows medians, since the host's speed drifts.

Python normally caches compiled modules (``__pycache__``); with ``PYTHONDONTWRITEBYTECODE=1`` (this
CI machine sets it) an editable install recompiles pmsing's ~60 modules on every start, about 45 ms
more. The benchmark measures the normal case: it unsets the variable, so the first (warm-up) run writes
the cache.

    python benchmarks/cli_startup.py [--repeats 7] [--baseline REV]

``--baseline REV`` (e.g. ``v0.2.0`` or a commit) also times that revision of pmsing, checked out in a
temporary git worktree and run from it with the same Python, alternating with the current code.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ROBOT = os.path.join(ROOT, "robots", "planar_2rpr.urdf")
TARGET_OVERHEAD = 0.3
CASES = [("thesis:2", ROBOT), ("thesis:5", ROBOT),
         (os.path.join(ROOT, "robots", "paths", "planar_away_from_singularity.yaml"), ROBOT)]


def timed(command: list[str], source: str | None = None) -> tuple[float, str]:
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    if source is not None:  # another checkout's pmsing shadows the installed one
        env["PYTHONPATH"] = source
    start = time.perf_counter()
    # From a neutral folder: with ``-m``, the working directory would come first on sys.path.
    result = subprocess.run(command, capture_output=True, text=True, check=False, env=env, cwd=os.path.sep)
    wall = time.perf_counter() - start
    if result.returncode not in (0,):
        raise SystemExit(f"{' '.join(command)} failed: {result.stderr.strip()}")
    return wall, result.stdout


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--baseline", metavar="REV", help="also time this git revision of pmsing")
    args = parser.parse_args()
    if args.baseline:
        from revision import checkout

        with checkout(args.baseline) as tree:
            return run(args, tree)
    return run(args, None)


def run(args: argparse.Namespace, baseline: str | None) -> int:
    pmsing = [sys.executable, "-m", "pmsing"]
    sources = {"current": None} | ({f"baseline {args.baseline}": baseline} if baseline else {})
    help_walls: dict[str, list[float]] = {name: [] for name in sources}
    rows = {(name, spec): ([], []) for name in sources for spec, _ in CASES}
    for source in sources.values():  # warm the file and bytecode caches
        timed(pmsing + ["verify", ROBOT, "--path", "thesis:2", "--json"], source)
    for _ in range(args.repeats):
        for name, source in sources.items():
            help_walls[name].append(timed(pmsing + ["--help"], source)[0])
            for spec, _ in CASES:
                wall, out = timed(pmsing + ["verify", ROBOT, "--path", spec, "--json"], source)
                rows[name, spec][0].append(wall)
                rows[name, spec][1].append(json.loads(out)["elapsed_s"])
    for name in sources:
        print(f"pmsing --help ({name}): median wall {statistics.median(help_walls[name]):.3f} s over "
              f"{args.repeats} runs")
    print(f"\n{'pmsing verify --json':36s} {'code':>22s} {'wall (s)':>9s} {'analysis (s)':>13s} "
          f"{'overhead (s)':>13s}  target")
    ok = True
    for (name, spec), (walls, analyses) in rows.items():
        overhead = statistics.median([w - a for w, a in zip(walls, analyses)])
        met = overhead <= TARGET_OVERHEAD
        if name == "current":
            ok &= met
        print(f"{os.path.basename(spec):36s} {name:>22s} {statistics.median(walls):9.3f} "
              f"{statistics.median(analyses):13.3f} {overhead:13.3f}  {'≤' if met else '>'} {TARGET_OVERHEAD} "
              f"{'met' if met else 'MISSED'}")
    modules = subprocess.run([sys.executable, "-c", "import sys, io, contextlib\nfrom pmsing.cli.main import main\n"
                              "with contextlib.redirect_stdout(io.StringIO()): main(['verify', sys.argv[1], '--path', "
                              "'thesis:2', '--json'])\nprint(' '.join(sorted({m.split('.')[0] for m in sys.modules "
                              "if m.split('.')[0] in ('scipy', 'matplotlib', 'meshcat', 'pandas', 'pyarrow', "
                              "'yaml', 'zmq', 'tornado')})))", ROBOT], capture_output=True, text=True).stdout.strip()
    print(f"\nheavy packages imported by verify --json: {modules or 'none'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
