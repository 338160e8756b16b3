"""The text formats of KF-GINS and the open GNSS/INS data sets (awesome-gins-datasets).

Whitespace separated, one epoch per line, ``#`` comments allowed. Degrees, deg/h, mGal and ppm
exist only in the files; the returned types are SI and radians.

=================  =========================================================================
file               columns
=================  =========================================================================
IMU                sow (s, end of interval); dtheta x y z (rad); dv x y z (m/s); body FRD
GNSS position      sow; lat, lon (deg); h (m); std N E D (m) [; v N E D (m/s); v std N E D]
nav / truth        week; sow; lat, lon (deg); h (m); v N E D (m/s); roll pitch yaw (deg)
IMU errors         sow; gyro bias (deg/h); accel bias (mGal); gyro, accel scale factor (ppm)
state std          sow; pos std N E D (m); vel std (m/s); att std (deg); the IMU error stds
=================  =========================================================================

Writers print increments with 17 significant digits (binary round trip of float64); the other
columns with fixed decimals chosen far below the data's own accuracy (1e-12 deg is 0.1 um).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from landnav.errors import InputError, warn_counted
from landnav.types import GnssPositions, ImuErrors, ImuIncrements, StateStd, Trajectory
from landnav.units import DEG, DEG_PER_H, MGAL, PPM
from landnav.io.table import SHORTEST, read_table, read_table_head, write_table

TIME_FMT = "%.9f"
INCREMENT_FMT = SHORTEST     # bit-exact round trips in the fewest digits
ANGLE_DEG_FMT = "%.12f"
METRE_FMT = "%.6f"
VELOCITY_FMT = "%.9f"
ATT_DEG_FMT = "%.9f"
IMU_ERR_FMT = "%.6f"


def read_imu(path: str | Path, *, strict: bool = False, max_gap_intervals: float = 5.0) -> ImuIncrements:
    """Read an IMU increment file (7 columns).

    A gap longer than ``max_gap_intervals`` nominal intervals is a :class:`DataWarning` with
    the count and the first places, or with ``strict`` an :class:`InputError` at the first.
    """
    d, lines = read_table(path, (7,))
    c = np.ascontiguousarray  # the core takes contiguous rows; copy once here, not per run
    imu = ImuIncrements(c(d[:, 0]), c(d[:, 1:4]), c(d[:, 4:7]), source=str(path), lines=lines)
    gaps = imu.gaps(max_gap_intervals) if len(imu) > 2 else np.array([], dtype=int)
    if len(gaps):
        dt = np.diff(imu.time_s)[gaps - 1]
        places = [f"line {lines[i]} ({d:.6g} s after the previous record)" for i, d in zip(gaps, dt)]
        what = f"gaps longer than {max_gap_intervals:g} sample intervals ({imu.nominal_dt_s:.6g} s)"
        if strict:
            raise InputError(f"gap of {dt[0]:.6g} s: longer than {max_gap_intervals:g} sample intervals "
                             f"({imu.nominal_dt_s:.6g} s); {len(gaps)} such gaps in the file",
                             source=path, line=int(lines[gaps[0]]))
        warn_counted(what, places, source=path)
    return imu


def write_imu(path: str | Path, imu: ImuIncrements) -> None:
    write_table(path, [imu.time_s, imu.dtheta_b, imu.dv_b], [TIME_FMT, INCREMENT_FMT, INCREMENT_FMT],
                ["sow (s), dtheta x y z (rad), dv x y z (m/s), body forward-right-down"])


def read_gnss(path: str | Path) -> GnssPositions:
    """Read a GNSS position file (7 columns, or 13 with velocity and its std)."""
    d, lines = read_table(path, (7, 13))
    v, vstd = (d[:, 7:10], d[:, 10:13]) if d.shape[1] == 13 else (None, None)
    return GnssPositions(d[:, 0], d[:, 1] * DEG, d[:, 2] * DEG, d[:, 3], d[:, 4:7], v, vstd,
                         source=str(path), lines=lines)


def write_gnss(path: str | Path, g: GnssPositions) -> None:
    cols = [g.time_s, g.lat_rad / DEG, g.lon_rad / DEG, g.height_m, g.std_ned_m]
    fmts = [TIME_FMT, ANGLE_DEG_FMT, ANGLE_DEG_FMT, METRE_FMT, METRE_FMT]
    head = "sow (s), lat lon (deg), h (m), std N E D (m)"
    if g.v_n is not None:
        if g.v_std_ned is None:
            raise InputError("velocity without its standard deviation cannot be written", source=path)
        cols += [g.v_n, g.v_std_ned]
        fmts += [VELOCITY_FMT, VELOCITY_FMT]
        head += ", v N E D (m/s), v std N E D (m/s)"
    write_table(path, cols, fmts, [head])


def read_nav(path: str | Path, until_s: float | None = None) -> Trajectory:
    """Read a navigation result or truth file (11 columns); with ``until_s``, only its epochs up
    to that time (seconds of week) and a few beyond."""
    d, lines = read_table(path, (11,)) if until_s is None else read_table_head(path, (11,), until_s, column=1)
    weeks = np.unique(d[:, 0])
    if len(weeks) > 1:
        i = int(np.argmax(d[:, 0] != d[0, 0]))
        raise InputError(f"GNSS week changes from {d[0, 0]:g} to {d[i, 0]:g}: one week per file",
                         source=path, line=int(lines[i]))
    if weeks[0] != np.round(weeks[0]) or weeks[0] < 0:
        raise InputError(f"GNSS week {float(weeks[0])!r} is not a whole non-negative number",
                         source=path, line=int(lines[0]))
    return Trajectory(d[:, 1], d[:, 2] * DEG, d[:, 3] * DEG, d[:, 4], d[:, 5:8], d[:, 8:11] * DEG,
                      week=int(weeks[0]), source=str(path), lines=lines)


NAV_HEADER = "week, sow (s), lat lon (deg), h (m), v N E D (m/s), roll pitch yaw (deg)"
IMU_ERR_HEADER = "sow (s), gyro bias (deg/h), accel bias (mGal), gyro scale (ppm), accel scale (ppm)"
STD_HEADER = ("sow (s), pos std N E D (m), vel std N E D (m/s), att std roll pitch yaw (deg), "
              "gyro bias std (deg/h), accel bias std (mGal), gyro scale std (ppm), accel scale std (ppm)")


def nav_columns(t: Trajectory) -> tuple[list, list[str]]:
    """A trajectory's nav-file columns and their formats (for whole files or blocks of rows)."""
    week = np.full(len(t), t.week if t.week is not None else 0)
    return ([week, t.time_s, t.lat_rad / DEG, t.lon_rad / DEG, t.height_m, t.v_n, t.rpy_rad / DEG],
            ["%d", TIME_FMT, ANGLE_DEG_FMT, ANGLE_DEG_FMT, METRE_FMT, VELOCITY_FMT, ATT_DEG_FMT])


def write_nav(path: str | Path, t: Trajectory) -> None:
    write_table(path, *nav_columns(t), [NAV_HEADER])


_IMU_ERR_UNITS = (DEG_PER_H, MGAL, PPM, PPM)


def read_imu_errors(path: str | Path) -> ImuErrors:
    """Read an IMU error file (13 columns: deg/h, mGal, ppm, ppm)."""
    d, lines = read_table(path, (13,))
    parts = [d[:, 1 + 3 * k:4 + 3 * k] * u for k, u in enumerate(_IMU_ERR_UNITS)]
    return ImuErrors(d[:, 0], *parts, source=str(path), lines=lines)


def imu_errors_columns(e: ImuErrors) -> tuple[list, list[str]]:
    parts = [e.gyro_bias_rad_s, e.accel_bias_m_s2, e.gyro_scale, e.accel_scale]
    return [e.time_s, *[p / u for p, u in zip(parts, _IMU_ERR_UNITS)]], [TIME_FMT] + [IMU_ERR_FMT] * 4


def write_imu_errors(path: str | Path, e: ImuErrors) -> None:
    write_table(path, *imu_errors_columns(e), [IMU_ERR_HEADER])


def read_std(path: str | Path) -> StateStd:
    """Read a state standard deviation file (22 columns)."""
    d, lines = read_table(path, (22,))
    imu = [d[:, 10 + 3 * k:13 + 3 * k] * u for k, u in enumerate(_IMU_ERR_UNITS)]
    return StateStd(d[:, 0], d[:, 1:4], d[:, 4:7], d[:, 7:10] * DEG, *imu, source=str(path), lines=lines)


def std_columns(s: StateStd) -> tuple[list, list[str]]:
    imu = [s.gyro_bias_rad_s, s.accel_bias_m_s2, s.gyro_scale, s.accel_scale]
    return ([s.time_s, s.pos_ned_m, s.vel_ned_m_s, s.att_rpy_rad / DEG, *[p / u for p, u in zip(imu, _IMU_ERR_UNITS)]],
            [TIME_FMT, METRE_FMT, VELOCITY_FMT, ATT_DEG_FMT] + [IMU_ERR_FMT] * 4)


def write_std(path: str | Path, s: StateStd) -> None:
    write_table(path, *std_columns(s), [STD_HEADER])
