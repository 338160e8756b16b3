"""A Wheel Inertial Dataset car trial (``input.format = "wid"``): ``GNSS.csv`` (or its
folder), one row per IMU sample of the Inertial Labs unit with the GNSS position of that
moment: ``Timestamp, Lat_GNSS, Long_GNSS, Height_GNSS, Acc_X..Z (g), Gyro_X..Z (deg/s),
Magn_X..Z``.

- The time column is checked against the configured IMU rate (``input.imu_rate_hz``): where it
  steps a whole factor too coarsely or finely (the published trials step 0.1 a row at 100 Hz),
  the rows are taken as 1 / rate apart and that is said; any other disagreement, or an uneven
  column, is an error.
- The positions are held between updates (a new one about every 20 rows): only the rows where
  the position changes are fixes, at that row's time; the held rows are counted.
- They carry no std: NaN, given ``drive.gnss_std_ned_m`` by the noise model (the preset: cm-level
  corrected fixes).
- No absolute time: the trial runs from 0 s on an unknown GPS week.
- Axes: ``imu_columns.axes`` (the preset: "forward,left,up", from the signs: z reads +1 g at
  rest and turns counter-clockwise positive; the horizontal mounting is estimated).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from landnav.errors import InputError, warn_data
from landnav.io.columns import axes_matrix
from landnav.io.recorded import no_std, positions
from landnav.io.formats import RunInputs
from landnav.types import ImuIncrements
from landnav.units import DEG, G0_M_S2

COLUMNS = ("Timestamp", "Lat_GNSS", "Long_GNSS", "Height_GNSS", "Acc_X", "Acc_Y", "Acc_Z", "Gyro_X", "Gyro_Y", "Gyro_Z")


def _row_times(stamps: np.ndarray, rate_hz: float, source: Path, notes: dict) -> np.ndarray:
    """Row times (s) from the time column, checked against the configured rate."""
    step = np.diff(stamps)
    med = float(np.median(step))
    if not (med > 0 and np.all(np.abs(step - med) < 0.05 * med)):
        i = int(np.argmax(np.abs(step - med) >= 0.05 * med)) if med > 0 else 0
        raise InputError(f"the Timestamp column is not even (step {step[i]!r} where the median is {med:g}): "
                         "a gap or reset", source=source, line=i + 3)
    ratio = med * rate_hz
    if abs(ratio - 1) < 0.01:
        notes["time_column"] = "as written"
        return stamps - stamps[0]
    whole = round(ratio) if ratio >= 1 else 1 / round(1 / ratio)
    if abs(ratio / whole - 1) < 0.01:
        warn_data(f"the Timestamp column steps {med:g} s a row, {ratio:g}x the interval of the configured "
                  f"{rate_hz:g} Hz (input.imu_rate_hz): it is mis-scaled, the {len(stamps)} rows are taken as "
                  f"{1 / rate_hz:g} s apart", source)
        notes["time_column"] = f"mis-scaled {ratio:g}x: rows taken as 1/{rate_hz:g} s apart"
        return np.arange(len(stamps)) / rate_hz
    raise InputError(f"the Timestamp column steps {med:g} s a row, which is not 1/{rate_hz:g} s "
                     "(input.imu_rate_hz) nor a whole factor of it", source=source)


def read_wid(path: Path, cfg) -> RunInputs:
    v = cfg.values
    f = path / "GNSS.csv" if path.is_dir() else path
    try:
        df = pd.read_csv(f, usecols=list(COLUMNS))
    except (ValueError, OSError, pd.errors.ParserError) as e:
        raise InputError(f"not a WID GNSS.csv (columns {', '.join(COLUMNS)}): {e}", source=f) from None
    a = df.to_numpy(dtype=float)
    bad = ~np.isfinite(a).all(axis=1)
    if bad.any():
        raise InputError("a field is not a number", source=f, line=int(np.argmax(bad)) + 2)
    notes: dict = {"format": "wid (Wheel Inertial Dataset GNSS.csv)"}
    t = _row_times(a[:, 0], v["input"]["imu_rate_hz"], f, notes)
    c_bs = axes_matrix(v["imu_columns"]["axes"], "imu_columns.axes")
    imu = ImuIncrements.from_rates(t, (a[:, 7:10] * DEG) @ c_bs.T, (a[:, 4:7] * G0_M_S2) @ c_bs.T, str(f))
    lat, lon, h = a[:, 1], a[:, 2], a[:, 3]
    new = np.r_[True, (lat[1:] != lat[:-1]) | (lon[1:] != lon[:-1]) | (h[1:] != h[:-1])]
    notes["gnss_updates"] = int(new.sum())
    notes["gnss_held_rows"] = int((~new).sum())
    std = no_std(int(new.sum()), "WID positions carry no std", notes)
    lines = np.flatnonzero(new) + 2
    gnss = positions(t[new], lat[new], lon[new], h[new], std, str(f), lines=lines)
    return RunInputs(imu, gnss, None, None, notes)
