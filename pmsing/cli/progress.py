"""A small progress bar on stderr for long work (shown only on a terminal or when forced)."""

from __future__ import annotations

import sys
import time
from typing import Callable, Optional

#: Work shorter than this (s) shows no bar.
PROGRESS_DELAY = 1.0


def progress_bar(label: str, enabled: Optional[bool] = None) -> Callable[[int, int], None]:
    """A callback ``(done, total)`` drawing ``label [#####     ] 50%  12.3/s, 40 s left`` after
    PROGRESS_DELAY seconds (rate and time left from the average so far)."""
    enabled = sys.stderr.isatty() if enabled is None else enabled
    start = time.perf_counter()
    state = {"last": -1}

    def update(done: int, total: int) -> None:
        if not enabled or time.perf_counter() - start < PROGRESS_DELAY:
            return
        percent = int(100 * done / max(total, 1))
        if percent == state["last"]:
            return
        state["last"] = percent
        filled = percent // 4
        elapsed = time.perf_counter() - start
        rate = done / elapsed if elapsed > 0 else 0.0
        eta = (total - done) / rate if rate > 0 else float("inf")
        tail = f"  {rate:.3g}/s, {eta:.0f} s left" if 0 < done < total and eta < 1e7 else ""
        sys.stderr.write(f"\r{label} [{'#' * filled}{' ' * (25 - filled)}] {percent:3d}%{tail}   ")
        if done >= total:
            sys.stderr.write("\n")
        sys.stderr.flush()

    return update
