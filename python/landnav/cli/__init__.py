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

from landnav.startup import prepare_process

prepare_process()   # before numpy's import: one OpenBLAS thread, freed memory kept

from landnav.cli import navigate, outputs, fleet, sensors, thesis, files  # noqa: E402,F401,I001  (they register the commands, in this order)
from landnav.cli.app import app  # noqa: E402

__all__ = ["app", "main"]


def main() -> None:
    check_thread_cap()
    try:
        app()
    except KeyboardInterrupt:
        sys.exit(130)


def check_thread_cap() -> None:
    """An unusable ``LANDNAV_THREADS`` is an error before any work: the core would take it for
    no cap at all and run on every core. Empty counts as unset, as in a shell."""
    value = os.environ.get("LANDNAV_THREADS", "")
    if value:
        from landnav._core import text_thread_cap   # the core's own rule; the core only when set

        if text_thread_cap() is None:
            from landnav.cli.app import console
            console.print(f"[bold red]error:[/] LANDNAV_THREADS={value!r}: expected a whole number of text "
                          "threads, at least 1 (unset, landnav uses the cores it may use, up to 8)", highlight=False)
            sys.exit(2)
