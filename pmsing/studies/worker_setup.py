"""Setup of pmsing's own local-cluster workers (imported only where Dask is).

Ctrl-C in a terminal sends SIGINT to the whole foreground process group, the Dask worker processes
included. Each would end with a KeyboardInterrupt traceback on the shared stderr while pmsing itself
reports the interruption in one line. The workers therefore ignore SIGINT: the study process catches
it, keeps what is written, and closes its cluster, which stops the workers. A user's own cluster
(``--scheduler``) is left as it is.
"""

from __future__ import annotations

import signal
import threading

from distributed.diagnostics.plugin import WorkerPlugin


class IgnoreInterrupt(WorkerPlugin):
    """A worker plugin: SIGINT ignored in the worker process (set from its main thread)."""

    name = "pmsing-ignore-sigint"

    def setup(self, worker) -> None:
        if threading.current_thread() is threading.main_thread():  # (signal handlers: main thread only)
            signal.signal(signal.SIGINT, signal.SIG_IGN)

    def __repr__(self) -> str:
        return "IgnoreInterrupt()"
