"""NMEA 0183 as receivers write it (pynmea2 parses each sentence, checksums verified).

Fixes come from GGA, else GNS, of any talker (GP, GN, GL, GA, GB, BD, GQ, QZ, ...), with the
position std from a GST of the same epoch; without a GST the fix carries its HDOP and no std,
and a fix without an altitude (a 2-D fix) no height: the GNSS noise model
(:mod:`landnav.processing.gnss_noise`) decides what those become. An epoch with no GGA or GNS
fix takes the position of its valid RMC, else GLL, as a 2-D fix with no DOP (as gpsd reports
mode 2), counted; a GGA from fewer than 3 satellites gives no position (gpsd's rule), and one
that says "no fix" leaves its epoch without one. An epoch is the run of sentences that share
one UTC time of day (to 5 ms: receivers give some sentences fewer decimals).
A fix's date is that of the RMC or ZDA of its own epoch, whichever comes first; an epoch
without one takes the nearest dated epoch's date, crossing midnight where the time of day
wraps. UTC becomes GPS time with the leap seconds of that date (``landnav.gpstime``'s table,
or ``leap_s``). A log with no date at all is in seconds of the UTC day throughout (stated in
the notes), unless ``date`` is given. Heights are ellipsoidal: altitude above mean sea level
plus the geoid separation.

Damage is counted, never fatal while good fixes remain: sentences with a bad checksum or a
malformed field, sentences without a checksum (taken unverified, as NMEA 0183 allows),
proprietary (``$P...``) and unused sentence types, fixes without a valid position, repeated
epochs from a second talker (kept once). A log restarted (time going back) is split into
segments at the jumps; ``segments="longest"`` keeps the longest, ``"all"`` joins them in time
order when none overlaps another.
"""

from __future__ import annotations

import datetime as dt
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from landnav.errors import InputError, warn_counted
from landnav.gpstime import gps_seconds_of_week, leap_seconds_on
from landnav.types import GnssPositions
from landnav.units import DEG

FIX_TYPES = ("GGA", "GNS")
FLAT_TYPES = ("RMC", "GLL")       # a position with no height and no DOP: a fix only where no GGA/GNS gives one
GGA_NOT_GNSS = {"6": "dead reckoning", "7": "manual input", "8": "simulation"}


class NotAFix(Exception):
    """A fix sentence whose quality says it is no GNSS fix (what it is, in the message)."""


class TooFewSatellites(NotAFix):
    """A GGA position from fewer than 3 satellites: no fix from it, though the epoch's RMC or
    GLL may still state one (a Garmin's GGA says 00 satellites beside its fix)."""


USED_TYPES = FIX_TYPES + ("RMC", "GLL", "ZDA", "GST")
DAY_S = 86400.0
SAME_EPOCH_S = 0.005     # a GLL stamped .30 beside a GGA's .303 (a Magellan's) is the same epoch


@dataclass
class _Epoch:
    tod_s: float                      # UTC seconds of the day
    line: int
    fix: tuple | None = None          # (lat_deg, lon_deg, h_m or NaN for a 2-D fix, hdop or NaN, kind, no quality field)
    flat: tuple | None = None         # the same from an RMC or GLL: no height, no DOP
    refused: bool = False             # a GGA or GNS of the epoch said it is no fix
    date: dt.date | None = None
    std: tuple | None = None          # GST (lat, lon, alt) std, m


@dataclass
class NmeaLog:
    """What a file holds: fixes per segment and counts of everything else."""

    source: str
    segments: list[GnssPositions]
    week: int | None
    time_scale: str                   # "GPS seconds of week" or "seconds of the UTC day"
    sentences: Counter = field(default_factory=Counter)   # per talker+type, e.g. "GNGGA"
    skipped: dict = field(default_factory=dict)           # reason -> [places]
    leap_s: int | None = None
    restarts: list = field(default_factory=list)          # (line, time before, time after)
    taken: dict = field(default_factory=dict)             # fixes used with a stated assumption -> [places]


def _tod(ts) -> float:
    return ts.hour * 3600 + ts.minute * 60 + ts.second + ts.microsecond * 1e-6


def _parse(line: str, lineno: int, skip, counts: Counter):
    """One sentence as (type, pynmea2 message) or None (counted in ``skip``)."""
    import pynmea2
    start = line.find("$")
    if start < 0:
        skip("lines that are not NMEA sentences", lineno)
        return None
    line = line[start:].strip()
    head = line[1:].split(",", 1)[0]
    if head.startswith("P"):
        counts[head[:5]] += 1
        skip("proprietary sentences (not used)", lineno)
        return None
    if len(head) < 5:
        skip("sentences with a malformed header", lineno)
        return None
    counts[head] += 1
    kind = head[2:5]
    if kind not in USED_TYPES:
        return None
    try:
        msg = pynmea2.parse(line, check="*" in line)
    except pynmea2.ChecksumError:
        skip("NMEA sentences with a bad checksum", lineno)
        return None
    except Exception:     # pynmea2 raises many kinds on a malformed sentence
        skip("NMEA sentences that do not parse", lineno)
        return None
    if "*" not in line:
        skip("NMEA sentences without a checksum, taken unverified", lineno)
    return kind, msg


def _position(msg) -> tuple[float, float]:
    lat, lon = float(msg.latitude), float(msg.longitude)
    if not (abs(lat) <= 90.0 and abs(lon) <= 180.0):
        raise ValueError("coordinate out of range")
    return lat, lon


def _fields(kind: str, msg):
    """The values landnav uses; ValueError/TypeError/AttributeError on a malformed field."""
    if kind in FIX_TYPES:
        # a GGA's empty quality field is no statement (gpsd takes its position as a fix); 0 is "no
        # fix", and 6-8 are no GNSS fix either: the receiver's dead reckoning, a position typed in,
        # a simulation (a Garmin's demo mode writes 8)
        no_quality = kind == "GGA" and msg.gps_qual in (None, "")
        if kind == "GGA" and str(msg.gps_qual) in GGA_NOT_GNSS:
            raise NotAFix(f"of the receiver's {GGA_NOT_GNSS[str(msg.gps_qual)]} (quality {msg.gps_qual})")
        valid = (no_quality or msg.gps_qual not in (0, "0")) if kind == "GGA" else \
            bool(msg.mode_indicator) and set(str(msg.mode_indicator)) != {"N"}
        if not valid or msg.lat in (None, "") or msg.lon in (None, ""):
            return None
        if kind == "GGA" and str(msg.num_sats).isdigit() and int(msg.num_sats) < 3:
            # no position from fewer than 3 satellites (gpsd's rule too): a receiver coasting
            raise TooFewSatellites("with fewer than 3 satellites used")
        lat, lon = _position(msg)
        h = float(msg.altitude) + float(msg.geo_sep or 0.0) if msg.altitude not in (None, "") else np.nan
        dop = msg.horizontal_dil if kind == "GGA" else msg.hdop
        hdop = float(dop) if dop not in (None, "") else np.nan     # no DOP said: the noise model decides
        if not (np.isnan(hdop) or (np.isfinite(hdop) and hdop > 0)) or np.isinf(h):
            raise ValueError("height or HDOP not a positive finite number")
        return lat, lon, h, hdop, kind, no_quality
    if kind in FLAT_TYPES:
        date = None
        if kind == "RMC" and msg.datestamp:
            if not isinstance(msg.datestamp, dt.date):
                raise ValueError("date not ddmmyy")
            date = msg.datestamp
        mode = msg.mode_indicator if kind == "RMC" else msg.faa_mode
        valid = msg.status == "A" and mode != "N" and msg.lat not in (None, "") and msg.lon not in (None, "")
        return date, (*_position(msg), np.nan, np.nan, kind, False) if valid else None
    if kind == "ZDA":
        return dt.date(int(msg.year), int(msg.month), int(msg.day))
    s = (float(msg.std_dev_latitude), float(msg.std_dev_longitude), float(msg.std_dev_altitude))
    if not all(np.isfinite(x) and x > 0 for x in s):
        raise ValueError("GST std not a positive number")
    return s


def _epochs(lines, skip, counts: Counter) -> list[_Epoch]:
    epochs: list[_Epoch] = []
    for lineno, raw in enumerate(lines, 1):
        line = raw.strip().lstrip("\ufeff")
        if not line or line.startswith("#"):
            continue
        got = _parse(line, lineno, skip, counts)
        if got is None:
            continue
        kind, msg = got
        try:
            ts = msg.timestamp
            if not isinstance(ts, dt.time):
                raise ValueError("no time")
            tod = _tod(ts)
            value = _fields(kind, msg)
        except NotAFix as e:
            skip(f"{kind} sentences {e}: no GNSS fix from them", lineno)
            value = e
        except (ValueError, TypeError, AttributeError, OverflowError):
            skip("sentences with a malformed field", lineno)
            continue
        # one epoch: the same time of day, to the 5 ms a sentence with fewer decimals rounds away
        if not epochs or abs(epochs[-1].tod_s - tod) >= SAME_EPOCH_S:
            epochs.append(_Epoch(tod, lineno))
        e = epochs[-1]
        if kind in FIX_TYPES:
            if value is None or isinstance(value, NotAFix):
                if value is None:
                    skip(f"{kind} sentences without a fix", lineno)
                # the receiver said no fix: its RMC or GLL is not taken either
                e.refused = e.refused or not isinstance(value, TooFewSatellites)
            elif e.fix is None:
                e.fix = value
            elif e.fix[4] == kind:
                skip(f"repeated {kind} of an epoch (a second talker), kept once", lineno)
        elif kind in FLAT_TYPES:
            date, pos = value
            if e.date is None and date is not None:
                e.date = date
            if pos is not None and (e.flat is None or (e.flat[4] == "GLL" and kind == "RMC")):
                e.flat = pos
        elif kind == "ZDA":
            if e.date is None:
                e.date = value
        elif e.std is None:
            e.std = value
    return epochs


def _dates(epochs: list[_Epoch]) -> None:
    """Give every epoch a date from the nearest dated one, crossing midnight forwards
    and backwards where the time of day wraps by more than half a day."""
    dated = [k for k, e in enumerate(epochs) if e.date is not None]
    if not dated:
        return
    last = None
    for k, e in enumerate(epochs):
        if e.date is not None:
            last = k
            continue
        ref = last if last is not None else dated[0]
        d = e.tod_s - epochs[ref].tod_s
        shift = 1 if (ref < k and d < -DAY_S / 2) else -1 if (ref > k and d > DAY_S / 2) else 0
        e.date = epochs[ref].date + dt.timedelta(days=shift)


def _segments(t: np.ndarray, lines: np.ndarray) -> tuple[list[slice], list]:
    back = np.flatnonzero(np.diff(t) <= 0) + 1
    cuts = [0, *back.tolist(), len(t)]
    return [slice(a, b) for a, b in zip(cuts[:-1], cuts[1:])], \
        [(int(lines[k]), float(t[k - 1]), float(t[k])) for k in back]


def read_nmea_log(path: str | Path, date: dt.date | None = None, leap_s: int | None = None) -> NmeaLog:
    """Every fix of an NMEA file, by segment, with the counts of what was skipped."""
    path = Path(path)
    try:
        text = path.read_bytes().decode("ascii", errors="replace")
    except FileNotFoundError:
        raise InputError("file not found", source=path) from None
    except OSError as e:
        raise InputError(f"cannot read the file: {e.strerror}", source=path) from None
    skipped: dict = {}
    counts: Counter = Counter()

    def skip(reason: str, lineno: int) -> None:
        skipped.setdefault(reason, []).append(f"line {lineno}")

    epochs = _epochs(text.splitlines(), skip, counts)
    if date is not None and epochs and all(e.date is None for e in epochs):
        epochs[0].date = date          # the log's first epoch; midnight crossings follow from it
    _dates(epochs)
    taken: dict = {}
    for e in epochs:
        if e.fix is None and e.flat is not None and not e.refused:
            e.fix = e.flat
            taken.setdefault(f"epochs with no GGA or GNS fix, their {e.flat[4]} position taken as a 2-D fix "
                             "(no height, no DOP)", []).append(f"line {e.line}")
    fixes = [e for e in epochs if e.fix is not None]
    if not fixes:
        skips = "; ".join(f"{len(v)} {k}" for k, v in skipped.items())
        raise InputError(f"no GGA, GNS, RMC or GLL sentence with a fix (sentences found: {dict(counts) or 'none'}"
                         f"{'; skipped: ' + skips if skips else ''})", source=path)
    week, scale, leap = None, "seconds of the UTC day", leap_s
    if fixes[0].date is not None:
        leaps = [leap_seconds_on(e.date) if leap_s is None else leap_s for e in fixes]
        leap = max(leaps)
        sows, weeks = [], set()
        for e, n in zip(fixes, leaps):
            when = dt.datetime.combine(e.date, dt.time(), dt.timezone.utc) + dt.timedelta(seconds=e.tod_s)
            w, sow = gps_seconds_of_week(when, n)
            weeks.add(w)
            sows.append(sow)
        if len(weeks) > 1:
            raise InputError(f"the fixes span GPS weeks {sorted(weeks)}: one week per run", source=path)
        week, scale, t = weeks.pop(), "GPS seconds of week", np.array(sows)
    else:
        # seconds of the UTC day, unwrapped across midnight (a wrap of more than half a day)
        tod = np.array([e.tod_s for e in fixes])
        t = tod + DAY_S * np.concatenate(([0], np.cumsum(np.diff(tod) < -DAY_S / 2)))
    r = np.array([e.fix[:4] for e in fixes], dtype=float)
    # the receiver's word only: a GST's std, else none (NaN) beside the HDOP it gave
    std = np.array([e.std if e.std is not None else (np.nan,) * 3 for e in fixes], dtype=float)
    hdop = np.where(np.isnan(std).any(axis=1), r[:, 3], np.nan)
    flat = np.array([np.isnan(e.fix[2]) and e.fix[4] in FIX_TYPES for e in fixes])
    if flat.any():
        taken["2-D fixes (no altitude)"] = [f"line {fixes[k].line}" for k in np.flatnonzero(flat)]
    no_q = [f"line {e.line}" for e in fixes if e.fix[5]]
    if no_q:
        taken["GGA fixes without a quality field, taken as fixes"] = no_q
    lines = np.array([e.line for e in fixes])
    spans, restarts = _segments(t, lines)
    segs = [GnssPositions(t[s], r[s, 0] * DEG, r[s, 1] * DEG, r[s, 2], std[s], source=str(path), lines=lines[s],
                          hdop=hdop[s] if np.isfinite(hdop[s]).any() else None) for s in spans]
    return NmeaLog(str(path), segs, week, scale, counts, skipped, leap, restarts, taken)


def read_nmea(path: str | Path, with_week: bool = False, date: dt.date | None = None,
              leap_s: int | None = None, segments: str = "longest"):
    """The fixes of an NMEA file as antenna positions, skipped sentences as counted warnings.
    With ``with_week``, returns (positions, GPS week or None when no RMC or ZDA gave a date).
    A restarted log keeps its longest segment (``segments="all"``: all, in time order)."""
    log = read_nmea_log(path, date, leap_s)
    for reason, places in (log.skipped | log.taken).items():
        warn_counted(reason, places, source=path)
    if log.restarts:
        warn_counted("restarts of the log (time going back), split into segments",
                     [f"line {ln}: {a:.3f} s -> {b:.3f} s" for ln, a, b in log.restarts], source=path)
    if segments not in ("longest", "all"):
        raise InputError(f"segments = {segments!r}: \"longest\" or \"all\"", source=path)
    g = max(log.segments, key=len) if segments == "longest" else _join(log.segments, path)
    return (g, log.week) if with_week else g


def _join(segs: list[GnssPositions], path) -> GnssPositions:
    """Segments in time order as one, when none overlaps another (captures concatenated out
    of order); overlapping ones cannot be told apart and are an error."""
    segs = sorted(segs, key=lambda g: g.time_s[0])
    for a, b in zip(segs[:-1], segs[1:]):
        if b.time_s[0] <= a.time_s[-1]:
            raise InputError(f"segments {a.time_s[0]:.3f}..{a.time_s[-1]:.3f} s and {b.time_s[0]:.3f}..{b.time_s[-1]:.3f} s "
                             "overlap in time: keep one (nmea.segments = \"longest\")", source=path, line=int(b.lines[0]))
    cat = lambda name: np.concatenate([getattr(g, name) for g in segs])   # noqa: E731
    hdop = [g.hdop if g.hdop is not None else np.full(len(g), np.nan) for g in segs]
    return GnssPositions(cat("time_s"), cat("lat_rad"), cat("lon_rad"), cat("height_m"), cat("std_ned_m"),
                         source=str(path), lines=cat("lines"),
                         hdop=np.concatenate(hdop) if any(g.hdop is not None for g in segs) else None)


def _nmea_angle(deg: float, width: int) -> tuple[str, bool]:
    a = abs(deg)
    d = int(a)
    m = (a - d) * 60.0
    if round(m, 7) >= 60.0:
        d, m = d + 1, 0.0
    return f"{d:0{width}d}{m:010.7f}", deg >= 0


def write_nmea(path: str | Path, gnss: GnssPositions, week: int, leap_s: int | None = None) -> None:
    """RMC (date), GGA (position, ellipsoidal height as altitude with zero geoid separation)
    and GST (stds) per fix, with checksums (pynmea2): a receiver's log for tests and hand-offs.
    Latitude and longitude carry 7 decimals of minutes (0.2 mm). UTC with ``leap_s``, by
    default the leap seconds of the week's date."""
    from landnav.io.table import atomic_write_text
    out = [line for lines in nmea_sentences(gnss, week, leap_s) for line in lines]
    atomic_write_text(path, "\r\n".join(out) + "\r\n")


def nmea_sentences(gnss: GnssPositions, week: int, leap_s: int | None = None) -> list[list[str]]:
    """The RMC, GGA and GST sentences of each fix (see :func:`write_nmea`)."""
    import pynmea2
    from landnav.gpstime import leap_seconds, utc_from_gps
    leap = leap_seconds(leap_s, week)
    out = []
    for k in range(len(gnss)):
        utc = utc_from_gps(week, float(gnss.time_s[k]), leap)
        hms = utc.strftime("%H%M%S") + f".{utc.microsecond // 1000:03d}"
        lat, north = _nmea_angle(float(gnss.lat_rad[k] / DEG), 2)
        lon, east = _nmea_angle(float(gnss.lon_rad[k] / DEG), 3)
        ns, ew = ("N" if north else "S"), ("E" if east else "W")
        sn, se, sd = (f"{x:.4f}" for x in gnss.std_ned_m[k])
        out.append([str(pynmea2.RMC("GP", "RMC", (hms, "A", lat, ns, lon, ew, "0.0", "0.0", utc.strftime("%d%m%y"), "", ""))),
                    str(pynmea2.GGA("GP", "GGA", (hms, lat, ns, lon, ew, "2", "12", "0.9", f"{gnss.height_m[k]:.4f}", "M",
                                                  "0.0", "M", "", ""))),
                    str(pynmea2.GST("GP", "GST", (hms, "", "", "", "", sn, se, sd)))])
    return out
