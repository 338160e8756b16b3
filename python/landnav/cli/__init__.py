"""The ``landnav`` command: one small module per command group, each of which parses its
options, makes one library call and prints (no navigation or file-format logic here).

- ``navigate``: simulate, mechanize, evaluate, process
- ``outputs``: export, plot, report
- ``fleet``: outage, score, batch, study, demo
- ``sensors``: characterize, calibrate
- ``thesis``: thesis static-drift, turntable, simulate, straight
- ``files``: convert, inspect
"""

import sys

from landnav.cli import navigate, outputs, fleet, sensors, thesis, files  # noqa: F401,I001  (they register the commands, in this order)
from landnav.cli.app import app, console
from landnav.startup import thread_cap_problem

__all__ = ["app", "main"]


def main() -> None:
    check_thread_cap()
    try:
        app()
    except KeyboardInterrupt:
        sys.exit(130)


def check_thread_cap() -> None:
    """An unusable ``LANDNAV_THREADS`` is an error before any work (landnav.startup)."""
    problem = thread_cap_problem()
    if problem:
        console.print(f"[bold red]error:[/] {problem}", highlight=False)
        sys.exit(2)
