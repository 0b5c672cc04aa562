"""A temporary git worktree of another revision of pmsing, for benchmarks paired against it in one run.

    with checkout("0bc8617") as root:   # the revision's tree; import it with PYTHONPATH=root
        ...
"""

from __future__ import annotations

import contextlib
import os
import subprocess
import tempfile
from typing import Iterator

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@contextlib.contextmanager
def checkout(revision: str) -> Iterator[str]:
    """The revision checked out (detached) in a temporary worktree, removed on exit.

    Its optional C extensions (``setup.py``, when the revision has one) are built in place, as
    ``pip install -e .`` builds this tree's: without them the revision would run its Python
    fallbacks and look slower than it is."""
    import sys

    with tempfile.TemporaryDirectory() as folder:
        tree = os.path.join(folder, "baseline")
        subprocess.run(["git", "-C", ROOT, "worktree", "add", "--detach", tree, revision], check=True,
                       capture_output=True)
        try:
            if os.path.exists(os.path.join(tree, "setup.py")):
                subprocess.run([sys.executable, "setup.py", "-q", "build_ext", "--inplace"], cwd=tree,
                               capture_output=True, check=True)
            yield tree
        finally:
            subprocess.run(["git", "-C", ROOT, "worktree", "remove", "--force", tree], capture_output=True)


def emitted(script: str, source: str, *arguments: str) -> dict:
    """The JSON a benchmark script prints with ``--emit-json``, run in a fresh process that imports
    pmsing from ``source`` (a checkout's root: this tree or a :func:`checkout`)."""
    import json
    import sys

    done = subprocess.run([sys.executable, script, "--emit-json", *arguments], capture_output=True, text=True,
                          check=True, env=dict(os.environ, PYTHONPATH=source))
    return json.loads(done.stdout)
