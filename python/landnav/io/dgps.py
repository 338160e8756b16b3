"""DGPS inputs of the 2004 study's kind: NMEA 0183 (GGA positions, RMC date and course, VTG
speed; pynmea2, checksums verified) and a Trimble-style CSV export with a column map.

NMEA times are UTC; with a date (from RMC) they become GPS seconds of week, adding the
GPS-UTC leap seconds (18 s since 2017-01-01, stated in ``LEAP_SECONDS``). Heights are
ellipsoidal: GGA altitude above mean sea level plus the geoid separation. Position std comes
from a GST sentence of the same time when the receiver sends one (latitude, longitude and
altitude error std), else from HDOP times a user-range error (``uere_m``), vertical 1.5 times
that.
"""

from __future__ import annotations

import csv
import datetime as dt
from pathlib import Path

import numpy as np

from landnav.errors import InputError, warn_counted
from landnav.types import GnssPositions
from landnav.units import DEG

from landnav.gpstime import LEAP_SECONDS, gps_seconds_of_week  # noqa: F401  (re-exported)


def read_nmea(path: str | Path, uere_m: float = 1.0, with_week: bool = False):
    """GGA fixes (with RMC dates when present) as antenna positions. Sentences with a bad
    checksum or that do not parse, and GGA without a fix, are counted warnings. With
    ``with_week``, returns (positions, GPS week or None when no RMC gave the date)."""
    import pynmea2

    path = Path(path)
    try:
        lines = path.read_text(errors="replace").splitlines()
    except FileNotFoundError:
        raise InputError("file not found", source=path) from None
    bad, nofix = [], []
    date = None
    gst: dict = {}
    rows = []
    for lineno, line in enumerate(lines, 1):
        line = line.strip()
        if not line:
            continue
        if not line.startswith("$"):
            bad.append(f"line {lineno}")
            continue
        try:
            msg = pynmea2.parse(line, check=True)
        except (pynmea2.ChecksumError, pynmea2.ParseError, ValueError, AttributeError):
            bad.append(f"line {lineno}")
            continue
        kind = msg.sentence_type
        if kind == "RMC" and getattr(msg, "datestamp", None):
            date = msg.datestamp
        elif kind == "GST" and msg.timestamp is not None and msg.std_dev_latitude not in (None, ""):
            gst[msg.timestamp] = (float(msg.std_dev_latitude), float(msg.std_dev_longitude), float(msg.std_dev_altitude))
        elif kind == "GGA":
            if not msg.gps_qual or msg.latitude in (None, "") or msg.timestamp is None:
                nofix.append(f"line {lineno}")
                continue
            h = float(msg.altitude or 0.0) + float(msg.geo_sep or 0.0)
            hdop = float(msg.horizontal_dil or 1.0)
            rows.append((date, msg.timestamp, msg.latitude, msg.longitude, h, hdop, lineno))
    if bad:
        warn_counted("NMEA sentences with a bad checksum or that do not parse, left out", bad, source=path)
    if nofix:
        warn_counted("GGA sentences without a fix, left out", nofix, source=path)
    if not rows:
        raise InputError("no GGA sentence with a fix", source=path)
    t, weeks = [], set()
    for d, ts, *_ in rows:
        if d is not None:
            when = dt.datetime.combine(d, ts).replace(tzinfo=dt.timezone.utc)
            week, sow = gps_seconds_of_week(when)
            weeks.add(week)
            t.append(sow)
        else:  # no date: seconds of the UTC day
            t.append(ts.hour * 3600 + ts.minute * 60 + ts.second + ts.microsecond * 1e-6)
    r = np.array([(lat, lon, h, hdop) for _d, _t, lat, lon, h, hdop, _l in rows], dtype=float)
    std = np.stack([r[:, 3] * uere_m, r[:, 3] * uere_m, 1.5 * r[:, 3] * uere_m], -1)
    for k, (_d, ts, *_rest) in enumerate(rows):
        if ts in gst:
            std[k] = gst[ts]
    if len(weeks) > 1:
        raise InputError(f"the fixes span GPS weeks {sorted(weeks)}: one week per run", source=path)
    g = GnssPositions(np.array(t), r[:, 0] * DEG, r[:, 1] * DEG, r[:, 2], std, source=str(path),
                      lines=np.array([x[-1] for x in rows]))
    return (g, weeks.pop() if weeks else None) if with_week else g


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


def _nmea_angle(deg: float, width: int) -> tuple[str, bool]:
    a = abs(deg)
    d = int(a)
    m = (a - d) * 60.0
    if round(m, 7) >= 60.0:
        d, m = d + 1, 0.0
    return f"{d:0{width}d}{m:010.7f}", deg >= 0


def write_nmea(path: str | Path, gnss: GnssPositions, week: int, leap_s: int = LEAP_SECONDS) -> None:
    """RMC (date), GGA (position, ellipsoidal height as altitude with zero geoid separation)
    and GST (stds) per fix, with checksums (pynmea2): a receiver's log for tests and hand-offs.
    Latitude and longitude carry 7 decimals of minutes (0.2 mm)."""
    import pynmea2
    from landnav.gpstime import utc_from_gps
    from landnav.io.table import atomic_write_text
    out = []
    for k in range(len(gnss)):
        utc = utc_from_gps(week, float(gnss.time_s[k]), leap_s)
        hms = utc.strftime("%H%M%S") + f".{utc.microsecond // 1000:03d}"
        lat, north = _nmea_angle(float(gnss.lat_rad[k] / DEG), 2)
        lon, east = _nmea_angle(float(gnss.lon_rad[k] / DEG), 3)
        ns, ew = ("N" if north else "S"), ("E" if east else "W")
        out.append(str(pynmea2.RMC("GP", "RMC", (hms, "A", lat, ns, lon, ew, "0.0", "0.0", utc.strftime("%d%m%y"), "", ""))))
        out.append(str(pynmea2.GGA("GP", "GGA", (hms, lat, ns, lon, ew, "2", "12", "0.9", f"{gnss.height_m[k]:.4f}", "M",
                                                 "0.0", "M", "", ""))))
        sn, se, sd = (f"{x:.4f}" for x in gnss.std_ned_m[k])
        out.append(str(pynmea2.GST("GP", "GST", (hms, "", "", "", "", sn, se, sd))))
    atomic_write_text(path, "\r\n".join(out) + "\r\n")


def read_dgps(path: str | Path):
    """A DGPS log by its name: NMEA (``.nmea``), Trimble CSV (``.csv``), else KF-GINS gnss.txt."""
    from landnav.io.kfgins import read_gnss
    suffix = Path(path).suffix.lower()
    return read_nmea(path) if suffix == ".nmea" else read_trimble_csv(path) if suffix == ".csv" else read_gnss(path)
