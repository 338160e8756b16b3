"""RINEX 2.10/2.11 observation files (RINEX 2.11 specification, tables A1-A2), read into the same
``Observations`` as RINEX 3 with the observation types named by their RINEX 3 codes.

The header's ``# / TYPES OF OBSERV`` lists one set of types for every system (C1, P1, L1, D1,
S1, C2, P2, L2, ...); an epoch line (two-digit year, flag, satellite count, up to 12 satellites
and continuation lines) is followed by each satellite's values, five F14.3 fields (with their
loss-of-lock and strength digits) a line. A satellite written as a bare number is GPS. Event
epochs (flags 2-5) and their special records are skipped and counted, as are damaged lines.

The types map onto RINEX 3 codes by system as RINEX 3.04 table A23 gives for RINEX 2 files:
GPS C1 -> C1C, P1 -> C1W, C2 -> C2X (L2C), P2 -> C2W, C5 -> C5X; GLONASS C1 -> C1C, P1 -> C1P,
C2 -> C2C, P2 -> C2P; Galileo C1 -> C1X, C5 -> C5X, C7 -> C7X, C8 -> C8X; SBAS C1 -> C1C; the
phase (L), Doppler (D) and strength (S) types alike. Types a system has no code for here are
left out of its rows.
"""

from __future__ import annotations

import datetime as dt
from pathlib import Path

import numpy as np

from landnav.errors import InputError, warn_counted
from landnav.gpstime import gps_seconds
from landnav.io.rinex_obs import FIELD, _f14_3
from landnav.observations import Observations

# the RINEX 3 attribute of each RINEX 2 type's band, by system and whether it is the P code
ATTRIBUTE = {"G": {"1": "C", "1P": "W", "2": "X", "2P": "W", "5": "X"},
             "R": {"1": "C", "1P": "P", "2": "C", "2P": "P"},
             "E": {"1": "X", "5": "X", "6": "X", "7": "X", "8": "X"},
             "S": {"1": "C", "5": "X"}}


def code3(system: str, type2: str) -> str | None:
    """The RINEX 3 code of RINEX 2 observation type ``type2`` for ``system``; None if none."""
    kind, band = type2[0], type2[1:]
    if kind == "P":
        attr = ATTRIBUTE.get(system, {}).get(band + "P")
        return f"C{band}{attr}" if attr else None
    if kind not in "CLDS":
        return None
    if kind != "C" and system in ("G", "R") and band in ("1", "2") and type2[0] in "LDS":
        # phase, Doppler, strength on L1 and L2 go with the code the receiver tracked there: the
        # civil code on L1, the P code on L2 (GPS) or the civil code (GLONASS), as RINEX 3 maps them
        attr = ATTRIBUTE[system]["1" if band == "1" else "2P"]
        return f"{kind}{band}{attr}"
    attr = ATTRIBUTE.get(system, {}).get(band)
    return f"{kind}{band}{attr}" if attr else None


def read_rinex2_obs(path: str | Path) -> Observations:
    """The observations of a RINEX 2 observation file (see the module docstring)."""
    path = Path(path)
    try:
        lines = path.read_bytes().decode("ascii", errors="replace").splitlines()
    except FileNotFoundError:
        raise InputError("file not found", source=path) from None
    if not lines or "RINEX VERSION / TYPE" not in lines[0] or not lines[0][:9].strip().startswith("2") \
            or lines[0][20:21] != "O":
        raise InputError("not a RINEX 2 observation file (its first line must be a 'RINEX VERSION / TYPE' of "
                         "version 2 and type O)", source=path, line=1)
    types: list[str] = []
    approx = None
    body = None
    for i, line in enumerate(lines):
        label = line[60:].strip()
        if label == "# / TYPES OF OBSERV":
            types += line[6:60].split()
        elif label == "APPROX POSITION XYZ":
            try:
                approx = np.array([float(line[14 * k:14 * k + 14]) for k in range(3)])
            except ValueError:
                approx = None
        elif label == "TIME OF FIRST OBS" and line[48:51].strip() not in ("", "GPS"):
            raise InputError(f"epochs in {line[48:51].strip()} time: landnav reads RINEX 2 files in GPS time",
                             source=path, line=i + 1)
        elif label == "END OF HEADER":
            body = i + 1
            break
    if body is None:
        raise InputError("no END OF HEADER line", source=path)
    if not types:
        raise InputError("no # / TYPES OF OBSERV line: no observation types", source=path)
    per_sat = (len(types) + 4) // 5
    t_rows: list[float] = []
    sat_rows: list[str] = []
    text_rows: list[str] = []
    line_rows: list[int] = []
    flags: list[int] = []
    damaged: list[str] = []
    events: list[str] = []
    i = body
    n = len(lines)
    while i < n:
        line = lines[i]
        if not line.strip():
            i += 1
            continue
        try:
            flag = int(line[28:29] or "0")
            count = int(line[29:32])
        except ValueError:
            damaged.append(f"line {i + 1}")
            i += 1
            continue
        if flag >= 2:
            events.append(f"line {i + 1} (flag {flag})")
            i += 1 + count
            continue
        head_lines = (count + 11) // 12
        try:
            t = _epoch_time(line)
            sats = "".join(lines[i + k][32:68].ljust(36) for k in range(head_lines))
            names = [_sat(sats[3 * k:3 * k + 3]) for k in range(count)]
        except (ValueError, IndexError):
            damaged.append(f"line {i + 1}")
            i += 1
            continue
        j = i + head_lines
        if j + count * per_sat > n:
            damaged.append(f"line {i + 1} (cut)")
            break
        for k, s in enumerate(names):
            first = j + k * per_sat
            t_rows.append(t)
            sat_rows.append(s)
            text_rows.append("".join(lines[first + q][:80].ljust(80) for q in range(per_sat)))
            line_rows.append(first + 1)
            flags.append(flag)
        i = j + count * per_sat
    if damaged:
        warn_counted("observation epochs or lines damaged (skipped)", damaged, source=path)
    if events:
        warn_counted("event epochs (flags 2-5: their special records skipped)", events, source=path)
    if not t_rows:
        raise InputError("no observation epoch", source=path)
    t_arr = np.array(t_rows)
    if np.any(np.diff(t_arr) < 0):
        k = int(np.flatnonzero(np.diff(t_arr) < 0)[0]) + 1
        raise InputError("this epoch is before the one before it: observation epochs go back in time", source=path,
                         line=line_rows[k])
    return _values(t_arr, np.array(sat_rows), text_rows, np.array(line_rows), np.array(flags, dtype=np.int8), types,
                   path, approx)


def _sat(text: str) -> str:
    s = text.strip()
    if not s:
        raise ValueError("no satellite")
    if s[0].isdigit():
        return f"G{int(s):02d}"
    return f"{s[0]}{int(s[1:]):02d}"


def _epoch_time(line: str) -> float:
    yy = int(line[1:3])
    sec = line[15:26].strip()
    whole, _, frac = sec.partition(".")
    when = dt.datetime(2000 + yy if yy < 80 else 1900 + yy, int(line[4:6]), int(line[7:9]), int(line[10:12]),
                       int(line[13:15]), int(whole), tzinfo=dt.timezone.utc)
    return gps_seconds(when) + (float("0." + frac) if frac else 0.0)


def _values(t: np.ndarray, sats: np.ndarray, texts: list[str], lines: np.ndarray, flags: np.ndarray, types: list[str],
            path: Path, approx: np.ndarray | None) -> Observations:
    m = len(t)
    width = FIELD * len(types)
    block = np.frombuffer("".join(x[:width].ljust(width) for x in texts).encode("ascii", "replace"),
                          dtype=np.uint8).reshape(m, width)
    system = np.array([s[0] for s in sats])
    values: dict[str, np.ndarray] = {}
    lli: dict[str, np.ndarray] = {}
    bad: list[str] = []
    for k, ty in enumerate(types):
        v, ok = _f14_3(block[:, FIELD * k:FIELD * k + 14])
        flag = block[:, FIELD * k + 14]
        digit = np.where((flag >= 48) & (flag <= 57), flag - 48, 0).astype(np.int8)
        bad += [f"line {lines[j]} ({ty})" for j in np.flatnonzero(~ok)]
        for s in np.unique(system):
            c = code3(str(s), ty)
            if c is None:
                continue
            sel = system == s
            values.setdefault(c, np.full(m, np.nan))[sel] = v[sel]
            if c[0] == "L":
                lli.setdefault(c, np.zeros(m, dtype=np.int8))[sel] = digit[sel]
    if bad:
        warn_counted("observation values that are no F14.3 number (NaN)", bad, source=path)
    return Observations(t, sats, values, lli, flags, str(path), lines, approx)
