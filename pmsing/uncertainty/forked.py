"""Forked worker processes for the robust analysis's parallel parts: member simulations, member
predictions in chunks, the widened sets' searches.

The work reaches the workers by fork, not by pickling: :func:`forked_map` keeps the callable (a
closure or partial over the robot, path, trajectory, …) in a module global while its pool lives, and
the workers, forked from this process, call it on each job. Only the jobs and the results are
pickled. The global is restored afterwards, so a worker that maps again (a search predicting many
members) leaves its parent's call intact for its next job.
"""

from __future__ import annotations

from typing import Any, Callable, Iterable, Iterator, Optional

_CALL: Optional[Callable[[Any], Any]] = None  # what the forked workers call (set around one pool's life)


def fork_allowed() -> bool:
    """Whether this process may fork workers: not a daemonic process (a Dask worker), no other
    threads (a child could be stuck on a lock another thread held), and a platform with fork."""
    import multiprocessing
    import threading

    return (not multiprocessing.current_process().daemon and threading.active_count() == 1
            and "fork" in multiprocessing.get_all_start_methods())


def _call(job):
    return _CALL(job)  # type: ignore[misc]


def forked_map(call: Callable[[Any], Any], jobs: Iterable, workers: int) -> Iterator:
    """``call(job)`` for each job, in the jobs' order, in ``workers`` processes forked from this one
    (a pool's errors, e.g. ``BrokenProcessPool`` when a worker dies, reach the caller)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    global _CALL
    previous, _CALL = _CALL, call
    try:
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork")) as pool:
            yield from pool.map(_call, jobs)
    finally:
        _CALL = previous
