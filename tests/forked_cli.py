"""Run many ``pmsing`` command lines, each in its own process, without paying the interpreter's
imports for each: this script imports pmsing's command line and its heavy dependencies once, then
forks one child per command line (two at a time), which runs exactly what ``python -m pmsing ARGS``
runs after its imports — :func:`pmsing.cli.main.entry` with that ``sys.argv`` — under the memory
limit, in the repository, with stdout and stderr captured, killed at the time limit.

    python tests/forked_cli.py < requests.json > results.json

Request: ``{"cases": [[arg, ...], ...], "cwd": DIR, "memory": BYTES, "time": SECONDS, "workers": N,
"env": {NAME: VALUE}}``. Result: one ``[status, stdout, stderr, elapsed]`` per case, in order; the
status is the exit status, or minus the signal that ended the child (−9 at the time limit).
``tests/test_hostile_inputs.py`` checks that these results equal the real command's on a sample.
"""

from __future__ import annotations

import importlib
import json
import os
import resource
import signal
import sys
import tempfile
import time
import traceback


#: The imports every command pays before it reads its input (done once, before any fork).
WARM_MODULES = ("numpy", "pinocchio", "scipy.linalg", "scipy.optimize", "yaml", "pmsing.analysis.verdict",
                "pmsing.cli.main", "pmsing.model", "pmsing.path", "pmsing.trajectory",
                "pmsing.uncertainty.robust_analysis")


def _warm() -> None:
    for name in WARM_MODULES:
        importlib.import_module(name)


def _child(args: list[str], cwd: str, memory: int, out: int, err: int) -> None:
    """In the forked child: become ``python -m pmsing ARGS`` and never return."""
    try:
        null = os.open(os.devnull, os.O_RDONLY)
        os.dup2(null, 0)
        os.dup2(out, 1)
        os.dup2(err, 2)
        resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
        os.chdir(cwd)
        sys.argv = ["pmsing", *args]
        from pmsing.cli.main import entry

        entry()  # ends the process with os._exit
    except SystemExit as exc:  # what the interpreter does with it
        code = exc.code
        if code is not None and not isinstance(code, int):
            print(code, file=sys.stderr)
            code = 1
        status = code or 0
    except BaseException:  # noqa: BLE001 (an uncaught exception: the interpreter prints the traceback)
        traceback.print_exc()
        status = 1
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    finally:
        os._exit(status)


def run_all(request: dict) -> list[list]:
    cases, cwd = request["cases"], request["cwd"]
    memory, limit, workers = int(request["memory"]), float(request["time"]), int(request.get("workers", 2))
    os.environ.update(request.get("env", {}))
    folder = tempfile.mkdtemp(prefix="forked-cli-")
    results: list = [None] * len(cases)
    running: dict[int, tuple[int, float, str, str]] = {}  # pid → (index, start, stdout file, stderr file)
    pending = list(range(len(cases)))
    sys.stdout.flush()
    sys.stderr.flush()
    while pending or running:
        while pending and len(running) < workers:
            index = pending.pop(0)
            names = (os.path.join(folder, f"{index}.out"), os.path.join(folder, f"{index}.err"))
            out, err = (os.open(n, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600) for n in names)
            pid = os.fork()
            if pid == 0:
                _child(cases[index], cwd, memory, out, err)
            os.close(out)
            os.close(err)
            running[pid] = (index, time.perf_counter(), *names)
        pid, status = os.waitpid(-1, os.WNOHANG)
        now = time.perf_counter()
        if pid == 0:
            for other, (index, start, *_rest) in running.items():
                if now - start > limit:
                    os.kill(other, signal.SIGKILL)
            time.sleep(0.005)
            continue
        index, start, out_name, err_name = running.pop(pid)
        code = os.waitstatus_to_exitcode(status)
        with open(out_name, errors="replace") as o, open(err_name, errors="replace") as e:
            results[index] = [code, o.read(), e.read(), now - start]
        os.unlink(out_name)
        os.unlink(err_name)
    os.rmdir(folder)
    return results


if __name__ == "__main__":
    _warm()
    request = json.load(sys.stdin)
    json.dump(run_all(request), sys.stdout)
