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


def thread_cap_problem() -> str | None:
    """What is wrong with ``LANDNAV_THREADS``, or None: a value the core takes for no cap at all
    (a word, 0), by the core's own rule, so that a command stops instead of running on every
    core. Empty counts as unset, as in a shell; the core is loaded only when the value is set."""
    value = os.environ.get("LANDNAV_THREADS", "")
    if not value:
        return None
    from landnav._core import text_thread_cap

    if text_thread_cap() is not None:
        return None
    return (f"LANDNAV_THREADS={value!r}: expected a whole number of text threads, at least 1 (unset, "
            "landnav uses the cores it may use, up to 8)")
