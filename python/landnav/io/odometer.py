"""Odometer files: seconds of week and speed (m/s), whitespace separated, # comments."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from landnav.io.table import read_table
from landnav.types import Odometer, check_time


def read_odometer(path: str | Path) -> Odometer:
    """An odometer file: seconds of week, speed (m/s); whitespace separated, # comments."""
    d, lines = read_table(path, (2,))
    check_time(d[:, 0], str(path), lines)
    return Odometer(np.ascontiguousarray(d[:, 0]), np.ascontiguousarray(d[:, 1]), str(path))
