"""RINEX 3.04 files written from landnav's raw GNSS types, so that other tools (RTKLIB, georinex,
cssrlib) and landnav itself read what the simulator or a conversion made: observation files
(``Observations``: F14.3 values, blank where NaN) and navigation files (``Ephemerides`` of GPS,
Galileo and BeiDou with the Klobuchar parameters and leap seconds)."""

from __future__ import annotations

import datetime as dt
from pathlib import Path

import numpy as np

from landnav.ephemeris import Ephemerides, Klobuchar
from landnav.gpstime import BDT_BEHIND_GPS_S, GPS_EPOCH
from landnav.io.rinex_nav import FIELDS
from landnav.io.table import atomic_write_text
from landnav.observations import Observations


def _when(gps_s: float) -> dt.datetime:
    return GPS_EPOCH + dt.timedelta(seconds=float(gps_s))


def _label(text: str, label: str) -> str:
    return f"{text:60}{label}"


def write_rinex_obs(path: str | Path, obs: Observations, program: str = "landnav") -> None:
    """``obs`` as a RINEX 3.04 observation file (GPS time), its codes per system as they hold
    values."""
    systems = sorted({str(s)[0] for s in obs.sat})
    types: dict[str, list[str]] = {}
    for c, v in obs.values.items():
        for s in systems:
            mine = np.char.startswith(obs.sat.astype(str), s)
            if np.isfinite(v[mine]).any():
                types.setdefault(s, []).append(c)
    order = "CLDS"
    for s in types:
        types[s].sort(key=lambda c: (c[1:], order.index(c[0])))
    head = [_label(f"{'3.04':>9}{'':11}{'OBSERVATION DATA':20}{'M: Mixed':20}", "RINEX VERSION / TYPE"),
            _label(f"{program:20}{'':20}{'':20}", "PGM / RUN BY / DATE")]
    if obs.approx_position_ecef_m is not None:
        head.append(_label("".join(f"{x:14.4f}" for x in obs.approx_position_ecef_m), "APPROX POSITION XYZ"))
    for s, cs in types.items():
        for k in range(0, len(cs), 13):
            lead = f"{s}  {len(cs):3d}" if k == 0 else " " * 6
            head.append(_label(lead + "".join(f" {c}" for c in cs[k:k + 13]), "SYS / # / OBS TYPES"))
    if len(obs):
        w = _when(obs.time_s[0])
        sec = w.second + w.microsecond / 1e6
        head.append(_label(f"{w.year:6d}{w.month:6d}{w.day:6d}{w.hour:6d}{w.minute:6d}{sec:13.7f}     GPS",
                           "TIME OF FIRST OBS"))
    head.append(_label("", "END OF HEADER"))
    out = head
    t = obs.time_s
    bounds = np.flatnonzero(np.r_[True, np.diff(t) > 0, True])
    for a, b in zip(bounds[:-1], bounds[1:]):
        w = _when(t[a])
        sec = w.second + w.microsecond / 1e6
        out.append(f"> {w.year:4d} {w.month:02d} {w.day:02d} {w.hour:02d} {w.minute:02d}{sec:11.7f}  "
                   f"{int(obs.epoch_flag[a]):d}{b - a:3d}")
        for r in range(a, b):
            s = str(obs.sat[r])
            fields = []
            for c in types.get(s[0], []):
                v = obs.values[c][r]
                lli = obs.lli.get(c)
                flag = " " if lli is None or not lli[r] else str(int(lli[r]))
                fields.append(" " * 16 if not np.isfinite(v) else f"{v:14.3f}{flag} ")
            out.append((s + "".join(fields)).rstrip())
    atomic_write_text(Path(path), "\n".join(out) + "\n")


def _d19(v: float) -> str:
    """A D19.12 field (FORTRAN exponent); blank for a value not known (NaN)."""
    if not np.isfinite(v):
        return " " * 19
    m, exp = f"{v:.12E}".split("E")
    return f"{m}D{int(exp):+03d}".rjust(19)


def write_rinex_nav(path: str | Path, eph: Ephemerides, klobuchar: dict[str, Klobuchar] | None = None,
                    leap_seconds: int | None = None, program: str = "landnav") -> None:
    """``eph`` as a RINEX 3.04 mixed navigation file: GPS and Galileo records in GPS time,
    BeiDou's in BDT (its time of clock 14 s earlier)."""
    head = [_label(f"{'3.04':>9}{'':11}{'N: GNSS NAV DATA':20}{'M: MIXED':20}", "RINEX VERSION / TYPE"),
            _label(f"{program:20}{'':20}{'':20}", "PGM / RUN BY / DATE")]
    for name, kl in (klobuchar or {}).items():
        for part, vals in (("A", kl.alpha), ("B", kl.beta)):
            head.append(_label(f"{name}{part} " + "".join(f"{v:12.4E}".replace("E", "D") for v in vals),
                               "IONOSPHERIC CORR"))
    if leap_seconds is not None:
        head.append(_label(f"{leap_seconds:6d}", "LEAP SECONDS"))
    head.append(_label("", "END OF HEADER"))
    out = head
    for k in range(len(eph)):
        sat = str(eph.sat[k])
        s = sat[0]
        if s not in FIELDS:
            continue
        toc = eph.toc_s[k] - (BDT_BEHIND_GPS_S if s == "C" else 0.0)
        w = _when(round(toc))
        el = {name: float(eph.elements[name][k]) for name in eph.elements}
        out.append(f"{sat} {w.year:04d} {w.month:02d} {w.day:02d} {w.hour:02d} {w.minute:02d} {w.second:02d}"
                   + "".join(_d19(el[n]) for n in ("af0", "af1", "af2")))
        values = [0.0 if n is None else el.get(n, 0.0) for n in FIELDS[s]]
        if s == "E":
            values[17] = 517.0         # data sources: I/NAV E1-B and E5b, clocks for E5b/E1 (as the BGD kept)
        for line in range(6):
            out.append("    " + "".join(_d19(v) for v in values[4 * line:4 * line + 4]))
        out.append("    " + "".join(_d19(v) for v in values[24:26]))
    atomic_write_text(Path(path), "\n".join(out) + "\n")
