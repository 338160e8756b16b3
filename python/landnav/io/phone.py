"""An Android phone's drive as Nav Sensor Recorder writes it (``input.format = "nsr"``): a
folder with ``*_Acc.csv``, ``*_Gyro.csv`` and ``*_GNSS.csv`` (or the path of one of them).

- The streams are stamped in ns of the phone's boot clock; each fix also carries its UTC time
  (ms). The boot clock is linked to GPS time by the median of UTC - boot stamp over the fixes
  (:func:`landnav.io.recorded.link_boot_clock`), and a fix is placed at its UTC time.
- The sensor axes are Android's (x right across the screen, y up the long edge, z out of the
  face); ``imu_columns.axes`` says where they point on the vehicle ("right,up,back" for a
  phone upright in a holder facing the driver). The residual tilt is the mounting.
- Accuracies are Android's: the horizontal one is a 68 % radius, so the std of each horizontal
  axis is it over 1.509 (a circular Gaussian holds 68 % within 1.509 sigma); the vertical and
  speed ones are 1 sigma, the course accuracy an angle (reported as speed x it, a cross-track
  speed). A column holding one value in every row is a placeholder (the 2020-11-04 phone
  writes Vert Acc 100 and Speed Acc 20 throughout): reported as not given (NaN), and said.
  Fixes with an accuracy of zero or less, or beyond 10 km, are not used (counted); a course
  of -3000 deg (the logger's "no course") gives no horizontal velocity (NaN). The phone
  measures no vertical speed (NaN). What the filter makes of these is the noise model's
  (:mod:`landnav.processing.gnss_noise`: floors and defaults from ``[drive]``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from landnav.errors import InputError, warn_counted, warn_data
from landnav.io.columns import axes_matrix
from landnav.io.recorded import (NS_PER_WEEK, drop_held, link_boot_clock, pair_streams, positions, seconds_of_week,
                               week_start_ns)
from landnav.io.formats import RunInputs
from landnav.types import ImuIncrements

CEP68_PER_SIGMA = 1.509   # sqrt(-2 ln 0.32): the 68 % radius of a circular Gaussian, in sigmas
NO_COURSE_DEG = -3000.0
ABSURD_M = 1e4      # an accuracy beyond this is no fix (the placeholder 100 of Vert Acc is below it)
GNSS_COLUMNS = ("boot_ns", "utc_ms", "lat", "lon", "h", "speed", "heading", "hacc", "vacc", "sacc", "hdgacc")


def files(path: Path) -> dict[str, Path]:
    """The drive's three files from its folder or any one of them."""
    folder = path if path.is_dir() else path.parent
    found = {}
    for kind in ("Acc", "Gyro", "GNSS"):
        hits = sorted(folder.glob(f"*_{kind}.csv"))
        if len(hits) != 1:
            raise InputError(f"expected one *_{kind}.csv in the folder, found {len(hits)} "
                             "(a Nav Sensor Recorder drive: *_Acc.csv, *_Gyro.csv, *_GNSS.csv)", source=folder)
        found[kind] = hits[0]
    return found


def _table(path: Path, header_lines: int, names: tuple[str, ...]) -> pd.DataFrame:
    try:
        df = pd.read_csv(path, sep=";", skiprows=header_lines, header=None, usecols=range(len(names)),
                         names=list(names), dtype={names[0]: np.int64}, engine="c")
    except (ValueError, pd.errors.ParserError) as e:
        raise InputError(f"not a Nav Sensor Recorder table ({len(names)} fields a row, ';'-separated): {e}",
                         source=path) from None
    if not len(df):
        raise InputError("no data rows", source=path)
    bad = ~np.isfinite(df.to_numpy(dtype=float)).all(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise InputError(f"a field is not a number: {df.iloc[i].tolist()}", source=path, line=i + header_lines + 1)
    return df


MAX_GAP_S = 1.0   # a longer hole in a 50 Hz stream is not integrated across: the log is refused there


def _stream(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Stamps (ns) and values of one sensor stream, checked: increasing (a clock reset or a
    reordered file is an error naming the line), no hole longer than MAX_GAP_S (an error),
    shorter holes of more than 5 intervals counted."""
    df = _table(path, 3, ("t", "x", "y", "z"))
    t = df.t.to_numpy()
    d = np.diff(t)
    if (d <= 0).any():
        i = int(np.argmax(d <= 0)) + 1
        raise InputError(f"stamp {t[i]} ns does not come after {t[i - 1]} ns: the clock was reset or the file "
                         "reordered (split the log there)", source=path, line=i + 4)
    if len(d) and d.max() > MAX_GAP_S * 1e9:
        i = int(np.argmax(d)) + 1
        raise InputError(f"a {d[i - 1] / 1e9:.3f} s hole in the stream before this line (more than {MAX_GAP_S:g} s "
                         "cannot be integrated across: split the log there)", source=path, line=i + 4)
    gaps = np.flatnonzero(d > 5 * np.median(d)) + 1 if len(d) else []
    if len(gaps):
        warn_counted("gaps of more than 5 sample intervals (integrated across)",
                     [f"line {i + 4} ({d[i - 1] / 1e6:.0f} ms)" for i in gaps], path)
    return t, df[["x", "y", "z"]].to_numpy(dtype=float)


def _placeholder(values: np.ndarray, what: str, source: Path, notes: dict) -> np.ndarray:
    """``values``, or NaN (not reported) where every row holds one value."""
    if len(values) > 1 and (values == values[0]).all():
        notes.setdefault("placeholders", {})[what] = {"in_file": float(values[0])}
        warn_data(f"all {len(values)} rows of {what} hold the one value {values[0]:g} (a placeholder, not an "
                  "estimate): taken as not reported (the configuration's [drive] default is used)", source)
        return np.full(len(values), np.nan)
    return values


def read_nsr(path: Path, cfg) -> RunInputs:
    v = cfg.values
    f = files(path)
    notes: dict = {"format": "nsr (Nav Sensor Recorder)"}
    g = _table(f["GNSS"], 1, GNSS_COLUMNS)
    bad_acc = ~((g.hacc > 0) & (g.vacc > 0) & (g.hacc < ABSURD_M) & (g.vacc < ABSURD_M))
    if bad_acc.any():
        warn_counted(f"fixes with an accuracy of zero, below zero or beyond {ABSURD_M:g} m not used",
                     [f"line {i + 2}" for i in np.flatnonzero(bad_acc)], f["GNSS"])
    notes["gnss_bad_accuracy"] = int(bad_acc.sum())
    lines = np.arange(len(g)) + 2
    g, lines = g[~bad_acc.to_numpy()], lines[~bad_acc.to_numpy()]
    boot, utc = link_boot_clock(g.boot_ns.to_numpy(), g.utc_ms.to_numpy(), v["time"]["leap_seconds"],
                                str(f["GNSS"]), notes)
    t_acc_ns, acc = _stream(f["Acc"])
    t_gyr_ns, gyr = _stream(f["Gyro"])
    week0 = week_start_ns(min(t_acc_ns[0], t_gyr_ns[0]) + boot)
    c_bs = axes_matrix(v["imu_columns"]["axes"], "imu_columns.axes")
    t, w_s, f_s = pair_streams(seconds_of_week(t_gyr_ns + boot, week0, str(f["Gyro"])), gyr,
                               seconds_of_week(t_acc_ns + boot, week0, str(f["Acc"])), acc, str(f["Gyro"]), notes)
    imu = ImuIncrements.from_rates(t, w_s @ c_bs.T, f_s @ c_bs.T, str(f["Gyro"]))
    t_fix = seconds_of_week(g.utc_ms.to_numpy(np.int64) * 1_000_000 + utc, week0, str(f["GNSS"]))
    keep = drop_held(t_fix, g.lat.to_numpy(), g.lon.to_numpy(), str(f["GNSS"]), notes)
    hs = g.hacc.to_numpy() / CEP68_PER_SIGMA
    vs = _placeholder(g.vacc.to_numpy(), "Vert Acc", f["GNSS"], notes)
    std = np.stack([hs, hs, vs], -1)
    speed, course = g.speed.to_numpy(), np.radians(g.heading.to_numpy())
    sacc = _placeholder(g.sacc.to_numpy(), "Speed Acc", f["GNSS"], notes)
    no_course = (g.heading.to_numpy() == NO_COURSE_DEG) | (g.hdgacc.to_numpy() < 0)
    notes["gnss_no_course"] = int(no_course.sum())
    v_n = np.stack([speed * np.cos(course), speed * np.sin(course), np.full(len(g), np.nan)], -1)
    v_n[no_course, :2] = np.nan
    cross = speed * np.radians(np.clip(g.hdgacc.to_numpy(), 0.0, 90.0))
    gnss = positions(t_fix[keep], g.lat.to_numpy()[keep], g.lon.to_numpy()[keep], g.h.to_numpy()[keep], std[keep],
                     str(f["GNSS"]), v_n[keep], None, lines[keep], sacc[keep], cross[keep])
    return RunInputs(imu, gnss, None, week0 // NS_PER_WEEK, notes)
