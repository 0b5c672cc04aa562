"""Keeping freed heap memory for the next allocation (glibc), once per process.

A plan allocates and frees dozens of arrays of 0.1–1 MB per round (the self-check's 11 000 samples ×
six actuators, the stencils, the timing quadrature). glibc serves such sizes by ``mmap`` or returns
them to the kernel by trimming the heap, so every new one starts as untouched pages: the first write
to each 4 KiB page is a page fault, expensive in a virtual machine. Measured on the shared 2-core
hosts here: 11 % of a UR5 plan (26.1 → 23.1 ms), the self-check's second round 2.5 → 1.2 ms.

:func:`keep_freed_memory` asks glibc (``mallopt``) to serve allocations up to ``MMAP_THRESHOLD``
from the heap and to keep up to ``TRIM_THRESHOLD`` of free memory at its top instead of returning
it: the process's resident size after a plan was unchanged (147 MB both ways, the UR5), at most
that much more after a larger computation. It is process-wide, so it is done once, by the first
verification or plan (:func:`pmsing.gc_pause.gc_paused`); ``PMSING_KEEP_MEMORY=0`` leaves the
allocator as it is. Elsewhere than glibc (macOS, Windows, musl's no-op) nothing happens.
"""

from __future__ import annotations

import os

#: glibc's mallopt parameters (malloc.h).
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3
#: Allocations up to this size come from the heap (glibc's own dynamic limit is 32 MiB).
MMAP_THRESHOLD = 32 << 20
#: Free memory up to this much stays at the top of the heap.
TRIM_THRESHOLD = 64 << 20

_state: dict[str, bool] = {}


def keep_freed_memory() -> bool:
    """Ask glibc once per process to keep freed memory (see the module doc); whether it was done."""
    if "done" not in _state:
        _state["done"] = _tune()
    return _state["done"]


def _tune() -> bool:
    if os.environ.get("PMSING_KEEP_MEMORY", "1").strip() == "0":
        return False
    try:
        import ctypes

        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError, TypeError):  # not glibc (or no C library to ask)
        return False
    mallopt.argtypes, mallopt.restype = [ctypes.c_int, ctypes.c_int], ctypes.c_int
    return bool(mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD)) and bool(mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD))
