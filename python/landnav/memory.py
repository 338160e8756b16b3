"""How landnav's processes keep freed memory: glibc gives a freed array of more than its mmap
threshold back to the system at once, and the next array faults all its pages in afresh
(107 000 page faults and 0.5 s of system time for an hour of 200 Hz data on a virtual machine;
twice the time of a drive in a Dask worker, whose nanny sets MALLOC_TRIM_THRESHOLD_=65536).
Arrays below ``HEAP_BELOW_BYTES`` come from the heap and up to ``KEEP_FREED_BYTES`` of freed
memory stay for the next: in the command line by :func:`keep_freed_memory`, in Dask workers
through their environment (fleet/batch.py)."""

from __future__ import annotations

import os
import sys

KEEP_FREED_BYTES = 512 << 20   # MALLOC_TRIM_THRESHOLD_
HEAP_BELOW_BYTES = 256 << 20   # MALLOC_MMAP_THRESHOLD_


def keep_freed_memory() -> None:
    """Set both thresholds in this process (glibc only; not where the user set either)."""
    if not sys.platform.startswith("linux") or {"MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_"} & set(os.environ):
        return
    import ctypes
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):   # not glibc
        return
    m_trim_threshold, m_mmap_threshold = -1, -3     # malloc.h
    mallopt(m_mmap_threshold, HEAP_BELOW_BYTES)
    mallopt(m_trim_threshold, KEEP_FREED_BYTES)
