"""GNSS time scales. landnav's time is GPS time as (week, seconds of week); UTC differs by
the leap seconds (GPS - UTC = 18 s since 2017-01-01 and, as of 2026, no new one announced:
``LEAP_SECONDS``, overridable as ``time.leap_seconds``; by date, for logs of earlier years,
:func:`leap_seconds_on`)."""

from __future__ import annotations

import datetime as dt

import numpy as np
from numpy.typing import ArrayLike

LEAP_SECONDS = 18

# GPS - UTC from the UTC date each leap second took effect: IERS Bulletin C (the leap
# seconds since the GPS epoch, 1980-01-06, when GPS - UTC was 0).
LEAP_TABLE = ((dt.date(1981, 7, 1), 1), (dt.date(1982, 7, 1), 2), (dt.date(1983, 7, 1), 3), (dt.date(1985, 7, 1), 4),
              (dt.date(1988, 1, 1), 5), (dt.date(1990, 1, 1), 6), (dt.date(1991, 1, 1), 7), (dt.date(1992, 7, 1), 8),
              (dt.date(1993, 7, 1), 9), (dt.date(1994, 7, 1), 10), (dt.date(1996, 1, 1), 11), (dt.date(1997, 7, 1), 12),
              (dt.date(1999, 1, 1), 13), (dt.date(2006, 1, 1), 14), (dt.date(2009, 1, 1), 15), (dt.date(2012, 7, 1), 16),
              (dt.date(2015, 7, 1), 17), (dt.date(2017, 1, 1), LEAP_SECONDS))


def leap_seconds_on(date: dt.date) -> int:
    """GPS - UTC (s) on a UTC date, from :data:`LEAP_TABLE` (before 1980-01-06: 0)."""
    n = 0
    for start, value in LEAP_TABLE:
        if date >= start:
            n = value
    return n
GPS_EPOCH = dt.datetime(1980, 1, 6, tzinfo=dt.timezone.utc)
GPS_EPOCH_UNIX_S = 315964800.0
WEEK_S = 604800.0
BDT_BEHIND_GPS_S = 14.0        # BeiDou time: GPS time less 14 s (they were one on 2006-01-01 00:00 UTC)
BDT_WEEK0_GPS_WEEK = 1356      # ... and BDT's week 0 is GPS week 1356


def _since_epoch(when: dt.datetime) -> tuple[int, int]:
    """Whole seconds and microseconds from the GPS epoch to ``when`` (its own time scale)."""
    d = when - GPS_EPOCH
    return d.days * 86400 + d.seconds, d.microseconds


def gps_seconds(when: dt.datetime) -> float:
    """Seconds since the GPS epoch of a time already on the GPS scale (no leap seconds added),
    from whole seconds and microseconds: a float of that size resolves 0.24 us, and forming it
    once keeps that; a timedelta's total_seconds() loses more."""
    whole, micro = _since_epoch(when)
    return float(whole) + micro / 1e6


def leap_seconds(leap_s: int | None, week: int | None = None, unix_s: float | None = None) -> int:
    """``leap_s`` when set (0 or more, the configuration's ``time.leap_seconds``), else by the
    data's date: that of the GPS week's start or of a Unix time, else today's value."""
    if leap_s is not None and leap_s >= 0:
        return int(leap_s)
    if week is not None:
        return leap_seconds_on((GPS_EPOCH + dt.timedelta(weeks=int(week))).date())
    if unix_s is not None and np.isfinite(unix_s):
        return leap_seconds_on(dt.datetime.fromtimestamp(float(unix_s), dt.timezone.utc).date())
    return LEAP_SECONDS


def gps_seconds_of_week(when: dt.datetime, leap_s: int = LEAP_SECONDS) -> tuple[int, float]:
    """GPS week and seconds of week of a UTC time. In whole seconds and microseconds: a float
    of the seconds since 1980 keeps only 0.2 us (an NMEA time of .438 s became .437999964)."""
    whole, micro = _since_epoch(when)
    whole += int(leap_s)
    week = whole // int(WEEK_S)
    return week, float(whole - week * int(WEEK_S)) + micro / 1e6


def utc_datetime64(week: int, sow_s: ArrayLike, leap_s: int = LEAP_SECONDS) -> np.ndarray:
    """UTC as datetime64[ns], in integer nanoseconds (a float of Unix seconds keeps only
    0.25 us)."""
    sow = np.asarray(sow_s, dtype=float)
    whole = np.floor(sow)
    base = int(week) * int(WEEK_S) + int(GPS_EPOCH_UNIX_S) - int(leap_s)
    ns = (base + whole.astype(np.int64)) * 1_000_000_000 + np.round((sow - whole) * 1e9).astype(np.int64)
    out: np.ndarray = ns.astype("datetime64[ns]")
    return out


def utc_iso(week: int, sow_s: ArrayLike, leap_s: int = LEAP_SECONDS, digits: int = 3) -> list[str]:
    """ISO 8601 UTC strings ("2026-12-14T01:02:03.250Z") of GPS week and seconds of week."""
    unit = {0: "s", 3: "ms", 6: "us", 9: "ns"}[digits]
    stamps = np.datetime_as_string(utc_datetime64(week, sow_s, leap_s), unit=unit)  # type: ignore[call-overload]
    return [str(s) + "Z" for s in stamps]


def utc_from_gps(week: int, sow_s: float, leap_s: int = LEAP_SECONDS) -> dt.datetime:
    return GPS_EPOCH + dt.timedelta(seconds=week * WEEK_S + float(sow_s) - leap_s)
