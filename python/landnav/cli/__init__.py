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

from landnav.memory import keep_freed_memory  # noqa: E402

keep_freed_memory()   # fewer page faults (landnav/memory.py)

from landnav.cli import navigate, outputs, fleet, sensors, thesis, files  # noqa: E402,F401,I001  (they register the commands, in this order)
from landnav.cli.app import app  # noqa: E402

__all__ = ["app", "main"]


def main() -> None:
    try:
        app()
    except KeyboardInterrupt:
        sys.exit(130)
