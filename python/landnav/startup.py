"""What a landnav process of its own (the command, a benchmark's baseline) sets at its start,
before numpy is imported: one OpenBLAS thread, and freed memory kept (landnav/memory.py). Dask
workers get both from their nanny's environment (fleet/batch.py)."""

from __future__ import annotations

import os

from landnav.memory import keep_freed_memory


def prepare_process() -> None:
    """Call before numpy's import. numpy's OpenBLAS starts a thread per core when numpy is
    imported: 0.17 s of CPU on two cores, a twentieth of processing an hour, for no work (the
    numerics are in the Rust core, the numpy work elementwise), and its idle pool takes cores
    from other processes. A value the user set stands."""
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    keep_freed_memory()   # fewer page faults
