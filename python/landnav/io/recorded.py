"""What the recorded drives' readers (io/phone.py, io/comma.py, io/wid.py) share: accelerometer
and gyro streams sampled at different instants paired onto one grid, a boot clock linked to
GPS time, held (repeated) fixes dropped and counted, and the stds of fixes that carry none
left NaN (not reported: the GNSS noise model gives them theirs).

Pairing: the gyro's instants are the grid and the accelerometer is interpolated linearly onto
them. The attitude integrates the gyro, and an error of the interpolated specific force is
second order in the sample interval (0.4 mm/s^2 at 50 Hz for 1 m/s^3 of jerk); only the span
both streams cover is used, and what was cut is said.
"""

from __future__ import annotations


import numpy as np

from landnav.errors import InputError, warn_counted
from landnav.gpstime import GPS_EPOCH_UNIX_S, WEEK_S, leap_seconds
from landnav.types import GnssPositions

NS_PER_WEEK = int(WEEK_S) * 1_000_000_000


def pair_streams(t_gyro: np.ndarray, w_s: np.ndarray, t_acc: np.ndarray, f_s: np.ndarray, source: str,
                 notes: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Gyro times, rates and the accelerometer interpolated onto them, over the overlap. Both
    streams' times increase (the readers check that, naming the line)."""
    lo, hi = max(t_gyro[0], t_acc[0]), min(t_gyro[-1], t_acc[-1])
    keep = (t_gyro >= lo) & (t_gyro <= hi)
    if keep.sum() < 2:
        raise InputError("the accelerometer and gyro streams do not overlap in time", source=source)
    cut = {"gyro_before_s": float(lo - t_gyro[0]), "gyro_after_s": float(t_gyro[-1] - hi),
           "accel_before_s": float(lo - t_acc[0]), "accel_after_s": float(t_acc[-1] - hi)}
    if max(cut.values()) > 0.5:
        warn_counted("s of one IMU stream outside the other's span, not used (accelerometer and gyro cover "
                     "different spans)", [f"{k} {v:.2f}" for k, v in cut.items() if v > 0], source)
    notes["imu_pairing"] = {"grid": "gyro", "accelerometer": "linear interpolation", **cut}
    t = t_gyro[keep]
    f = np.stack([np.interp(t, t_acc, f_s[:, i]) for i in range(3)], -1)
    return t, w_s[keep], f


def link_boot_clock(boot_ns: np.ndarray, utc_ms: np.ndarray, leap_s: int, source: str,
                    notes: dict) -> tuple[int, int]:
    """(boot offset, UTC offset) in ns: a boot-clock stamp plus the first, or a UTC time in ns
    plus the second, is GPS ns since the GPS epoch. The boot clock's link is the median over
    the fixes of their UTC time less their boot stamp (a fix is stamped on delivery, with tens
    of ms of jitter: one offset for the drive, not one per fix)."""
    d = utc_ms.astype(np.int64) * 1_000_000 - boot_ns.astype(np.int64)
    med = int(np.median(d))
    leap = leap_seconds(leap_s, unix_s=float(utc_ms[0]) / 1e3)
    scatter = (d - med) / 1e6
    notes["clock_link"] = {"boot_to_utc_s": med / 1e9, "leap_seconds": leap, "fixes": len(d),
                           "scatter_p1_p99_ms": [float(np.percentile(scatter, 1)), float(np.percentile(scatter, 99))]}
    if np.percentile(np.abs(scatter), 99) > 500:
        raise InputError(f"the fixes' boot stamps and UTC times disagree by up to {np.abs(scatter).max():.0f} ms "
                         "against their median: a clock jump or reset in the log", source=source)
    utc = (leap - int(GPS_EPOCH_UNIX_S)) * 1_000_000_000
    return med + utc, utc


def week_start_ns(gps_ns: int) -> int:
    """GPS ns since the epoch of the start of the week holding ``gps_ns``."""
    return (int(gps_ns) // NS_PER_WEEK) * NS_PER_WEEK


def seconds_of_week(gps_ns: np.ndarray, week0_ns: int, source: str) -> np.ndarray:
    """Seconds of the week starting at ``week0_ns`` (one week a run), from integer ns: a
    double of ns since boot would keep 0.2 ns, of seconds of week 0.1 ns."""
    s = (np.asarray(gps_ns, dtype=np.int64) - week0_ns) / 1e9
    if len(s) and s.max() >= WEEK_S:
        raise InputError("the drive crosses into the next GPS week: one week per run", source=source)
    return s


def drop_held(t: np.ndarray, lat: np.ndarray, lon: np.ndarray, source: str, notes: dict) -> np.ndarray:
    """Which fixes to keep: a fix repeating the previous one's exact latitude and longitude is
    a logger holding its last value, not a new measurement (counted, dropped)."""
    held = np.r_[False, (lat[1:] == lat[:-1]) & (lon[1:] == lon[:-1])]
    notes["gnss_held_fixes"] = int(held.sum())
    if held.any():
        warn_counted("held GNSS fixes (the same position as the fix before) not used as measurements",
                     [f"{x:.3f} s" for x in t[held]], source)
    return ~held


def no_std(n: int, what: str, notes: dict) -> np.ndarray:
    """NaN stds for fixes that carry none (the noise model gives them ``drive.gnss_std_ned_m``),
    said in the notes."""
    notes["gnss_std"] = f"{what}: not reported"
    return np.full((n, 3), np.nan)


def positions(t, lat_deg, lon_deg, h, std, source, v_n=None, v_std=None, lines=None, speed_std=None,
              course_std=None) -> GnssPositions:
    return GnssPositions(t, np.radians(lat_deg), np.radians(lon_deg), h, std, v_n, v_std, source, lines, speed_std,
                         course_std)
