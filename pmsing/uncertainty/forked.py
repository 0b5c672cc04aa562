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


class ForkedCallLost(RuntimeError):
    """A :class:`ForkedCall`'s process ended without handing back a result (killed, or exited)."""


def _run_call(call: Callable[[Any], Any], job: Any, gate, result, parent_ends: tuple) -> None:
    """The forked process's whole life: wait for the gate (if any), call, send the result back."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to report; it stops this one
    for end in parent_ends:
        end.close()  # (so that this process sees EOF on the gate when the parent is gone)
    try:
        if gate is not None and not gate.recv():
            return
        outcome = call(job)
    except EOFError:  # the parent went away before opening the gate
        return
    except BaseException as exc:  # noqa: BLE001 (handed back, raised in the parent)
        outcome = exc
    try:
        result.send(outcome)
    except Exception as exc:  # noqa: BLE001 (an outcome that cannot be pickled: say what it was)
        result.send(RuntimeError(f"a forked call's result could not be sent back: {type(exc).__name__}: {exc}"))


class ForkedCall:
    """``call(job)`` in one process forked now, so that it sees this process's memory as it is at
    this moment, whatever this process does next. With ``gated`` the process waits, idle, until
    :meth:`start`. :meth:`result` waits for the outcome (what the call returned or the exception it
    raised, raised here) and raises :class:`ForkedCallLost` if the process died; :meth:`cancel` kills
    it. Not a daemonic process, so the call may fork workers of its own; always :meth:`cancel` (or
    read) it, e.g. in a ``finally``."""

    def __init__(self, call: Callable[[Any], Any], job: Any, gated: bool = False) -> None:
        import multiprocessing

        context = multiprocessing.get_context("fork")
        self._result, child_result = context.Pipe(duplex=False)
        child_gate, self._gate = context.Pipe(duplex=False) if gated else (None, None)
        parent_ends = (self._result,) + ((self._gate,) if gated else ())
        self._process = context.Process(target=_run_call, args=(call, job, child_gate, child_result, parent_ends),
                                        daemon=False)
        try:
            self._process.start()
        finally:
            child_result.close()
            if child_gate is not None:
                child_gate.close()
        self.gated = gated

    def __repr__(self) -> str:
        return f"ForkedCall(pid={self._process.pid}, gated={self.gated})"

    def start(self) -> None:
        """Open the gate (a gated call starts its work now; no effect otherwise)."""
        if self.gated:
            self.gated = False
            try:
                self._gate.send(True)
            except OSError:  # already gone: result() says so
                pass

    def result(self) -> Any:
        """The call's outcome (starting a gated call first); its exception is raised here."""
        self.start()
        try:
            outcome = self._result.recv()
        except (EOFError, OSError) as exc:
            self._process.join()
            raise ForkedCallLost(f"the forked process {self._process.pid} ended with status "
                                 f"{self._process.exitcode} before handing back its result") from exc
        self._process.join()
        if isinstance(outcome, BaseException):
            raise outcome
        return outcome

    def cancel(self) -> None:
        """Kill the process (if it still runs) and reap it."""
        if self._process.exitcode is None:
            self._process.kill()
        self._process.join()
        for end in (self._result, self._gate):
            if end is not None:
                end.close()
