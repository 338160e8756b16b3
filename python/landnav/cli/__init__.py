"""The ``landnav`` command: one small module per command group, each of which parses its
options, makes one library call and prints (no navigation or file-format logic here).

- ``navigate``: simulate, mechanize, evaluate, process
- ``outputs``: export, plot, report
- ``fleet``: outage, score, batch, study, demo
- ``sensors``: characterize, calibrate
- ``thesis``: thesis static-drift, turntable, simulate, straight
- ``files``: convert, inspect
"""

import os
import sys

# numpy's OpenBLAS starts a thread per core when numpy is imported: 0.17 s of CPU on two
# cores, a twentieth of processing an hour, for no work (the numerics are in the Rust core,
# the numpy work elementwise). A value the user set stands.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def _keep_freed_memory() -> None:
    """glibc gives a freed array of more than its mmap threshold back to the system at once,
    and the next array faults all its pages in afresh: 107 000 page faults and 0.5 s of system
    time for an hour of 200 Hz data on a virtual machine. Arrays below 256 MB from the heap,
    and up to 512 MB of freed memory kept for the next (as the Dask workers get, fleet/batch.py).
    Not where the user set either threshold, and only with glibc."""
    if not sys.platform.startswith("linux") or {"MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_"} & set(os.environ):
        return
    import ctypes
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):   # not glibc
        return
    m_trim_threshold, m_mmap_threshold = -1, -3     # malloc.h
    mallopt(m_mmap_threshold, 256 << 20)
    mallopt(m_trim_threshold, 512 << 20)


_keep_freed_memory()

from landnav.cli import navigate, outputs, fleet, sensors, thesis, files  # noqa: E402,F401,I001  (they register the commands, in this order)
from landnav.cli.app import app  # noqa: E402

__all__ = ["app", "main"]


def main() -> None:
    try:
        app()
    except KeyboardInterrupt:
        sys.exit(130)
