"""DGPS inputs of the 2004 study's kind: NMEA 0183 (``landnav.io.nmea``) and a Trimble-style
CSV export with a column map (seconds of week, degrees, metres)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from landnav.errors import InputError
from landnav.types import GnssPositions
from landnav.units import DEG

from landnav.gpstime import gps_seconds_of_week  # noqa: F401  (re-exported)
from landnav.io.nmea import read_nmea, write_nmea  # noqa: F401  (re-exported)


def read_trimble_csv(path: str | Path, columns: dict[str, str] | None = None,
                     std_m: tuple[float, float, float] = (0.5, 0.5, 1.0)) -> GnssPositions:
    """A CSV export with a header; ``columns`` maps time, lat, lon, height (and optionally
    std_n, std_e, std_d) to the file's column names. Times are seconds of week, degrees,
    metres."""
    path = Path(path)
    cmap = {"time": "time", "lat": "lat", "lon": "lon", "height": "height"} | (columns or {})
    try:
        f = path.open(newline="")
    except FileNotFoundError:
        raise InputError("file not found", source=path) from None
    with f:
        reader = csv.DictReader(f)
        header = reader.fieldnames or []
        for key in ("time", "lat", "lon", "height"):
            if cmap[key] not in header:
                raise InputError(f"no column {cmap[key]!r} for {key}: the header has {header}; map it with "
                                 f"columns={{'{key}': ...}}", source=path, line=1)
        rows, nums = [], []
        for lineno, r in enumerate(reader, 2):
            try:
                vals = [float(r[cmap[k]]) for k in ("time", "lat", "lon", "height")]
                sd = [float(r[cmap[k]]) if k in cmap and cmap[k] in header else d
                      for k, d in zip(("std_n", "std_e", "std_d"), std_m)]
            except (TypeError, ValueError):
                raise InputError(f"a field is not a number: {r}", source=path, line=lineno) from None
            rows.append(vals + sd)
            nums.append(lineno)
    if not rows:
        raise InputError("no data lines", source=path)
    d = np.array(rows)
    return GnssPositions(d[:, 0], d[:, 1] * DEG, d[:, 2] * DEG, d[:, 3], d[:, 4:7], source=str(path), lines=np.array(nums))


def read_dgps(path: str | Path):
    """A DGPS log by its name: NMEA (``.nmea``), Trimble CSV (``.csv``), else KF-GINS gnss.txt."""
    from landnav.io.kfgins import read_gnss
    suffix = Path(path).suffix.lower()
    return read_nmea(path) if suffix == ".nmea" else read_trimble_csv(path) if suffix == ".csv" else read_gnss(path)
