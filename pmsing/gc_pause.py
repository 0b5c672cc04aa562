"""Pausing Python's cyclic garbage collector for one computation.

A verification or a plan allocates some 10⁵ small containers (per-node lists and tuples of floats,
Rows and coefficient objects) that live until the call returns and form no reference cycles:
reference counting frees them. The cyclic collector nevertheless traverses them repeatedly as they
accumulate — measured at 1–4 % of a planar plan and 19 % of the UR5's (``benchmarks/
compare_toppra.py``). :func:`gc_paused` switches it off for the call and back on after (if it was
on); anything cyclic made meanwhile is collected at the next collection after the call.
"""

from __future__ import annotations

import functools
import gc
from typing import Callable, TypeVar

from .heap import keep_freed_memory

F = TypeVar("F", bound=Callable)


def gc_paused(function: F) -> F:
    """Decorator: run ``function`` with the cyclic garbage collector disabled (nesting is free); the
    first such call of the process also asks glibc to keep freed memory (:mod:`pmsing.heap`)."""

    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        keep_freed_memory()  # (once per process; a dict lookup after)
        if not gc.isenabled():
            return function(*args, **kwargs)
        gc.disable()
        try:
            return function(*args, **kwargs)
        finally:
            gc.enable()

    return wrapper  # type: ignore[return-value]
