"""RINEX 3.0x observation files (RINEX 3.04 section 5.4, tables A2-A3): every satellite's
pseudorange, carrier phase, Doppler and C/N0 per signal, as the header's SYS / # / OBS TYPES
lists them per system.

An epoch is its line (``>``, time, flag, satellite count) and one line per satellite: the
satellite and, per code, an F14.3 value with its loss-of-lock and signal-strength digits. Flags
2-5 (events: the receiver moved, a new site, header lines, an external event) carry that many
special records, which are skipped and counted; flag 6 lines (cycle slips reported apart) too.
Damage (an epoch line that does not parse, fewer satellite lines than said) is a counted
warning with its line. The values are parsed column by column with numpy (a day at 1 Hz is
~2 million lines): the F14.3 field has its decimal point in column 11 by the format.
"""

from __future__ import annotations

import datetime as dt
from pathlib import Path

import numpy as np

from landnav.errors import InputError, warn_counted
from landnav.gpstime import BDT_BEHIND_GPS_S, gps_seconds
from landnav.observations import Observations

# the time systems an observation file's epochs can be in, their offset to GPS time (s)
TIME_SYSTEMS = {"GPS": 0.0, "GAL": 0.0, "BDT": BDT_BEHIND_GPS_S, "QZS": 0.0, "IRN": 0.0}
FIELD = 16           # F14.3 + LLI + SSI


def read_rinex_obs(path: str | Path) -> Observations:
    """The observations of a RINEX 3 observation file (see the module docstring)."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise InputError("file not found", source=path) from None
    lines = raw.decode("ascii", errors="replace").splitlines()
    if not lines or "RINEX VERSION / TYPE" not in lines[0]:
        raise InputError("not a RINEX file: its first line has no 'RINEX VERSION / TYPE' label", source=path, line=1)
    if not lines[0][:9].strip().startswith("3") or lines[0][20:21] != "O":
        raise InputError(f"RINEX {lines[0][:9].strip()} file of type {lines[0][20:21]!r}: landnav reads RINEX 3 "
                         "observation files (type O) here", source=path, line=1)
    types, body, offset_s, approx = _header(lines, path)
    rows_line: list[int] = []
    rows_sat: list[str] = []
    rows_epoch: list[int] = []
    epoch_t: list[float] = []
    epoch_flag: list[int] = []
    epoch_line: list[int] = []
    damaged: list[str] = []
    events: list[str] = []
    i = body
    n_lines = len(lines)
    while i < n_lines:
        line = lines[i]
        if not line.startswith(">"):
            if line.strip():
                damaged.append(f"line {i + 1}")
            i += 1
            continue
        try:
            flag = int(line[31:32] or "0")
            count = int(line[32:35])
        except ValueError:
            damaged.append(f"line {i + 1}")
            i += 1
            continue
        if flag >= 2:           # events and reported cycle slips: their records follow
            events.append(f"line {i + 1} (flag {flag})")
            i += 1 + count
            continue
        try:
            t = _epoch_time(line) + offset_s
        except ValueError:
            damaged.append(f"line {i + 1}")
            i += 1 + count
            continue
        k = len(epoch_t)
        epoch_t.append(t)
        epoch_flag.append(flag)
        epoch_line.append(i + 1)
        got = 0
        for j in range(i + 1, min(i + 1 + count, n_lines)):
            s = lines[j]
            if s.startswith(">"):
                break
            rows_line.append(j)
            rows_sat.append(s[:3].replace(" ", "0"))
            rows_epoch.append(k)
            got += 1
        if got < count:
            damaged.append(f"line {i + 1} ({got} of {count} satellites)")
        i += 1 + got
    if damaged:
        warn_counted("observation epochs or lines damaged (skipped)", damaged, source=path)
    if events:
        warn_counted("event epochs (flags 2-6: their special records skipped)", events, source=path)
    if not rows_line:
        raise InputError("no observation epoch", source=path)
    back = np.flatnonzero(np.diff(epoch_t) < 0)
    if len(back):
        raise InputError("this epoch is before the one before it: observation epochs go back in time", source=path,
                         line=epoch_line[back[0] + 1])
    return _columns(lines, np.array(rows_line), np.array(rows_sat), np.array(rows_epoch), np.array(epoch_t),
                    np.array(epoch_flag, dtype=np.int8), types, path, approx)


def _header(lines: list[str], path: Path) -> tuple[dict[str, list[str]], int, float, np.ndarray | None]:
    types: dict[str, list[str]] = {}
    system, offset, approx = None, 0.0, None
    for i, line in enumerate(lines):
        label = line[60:].strip()
        if label == "SYS / # / OBS TYPES":
            if line[0] != " ":
                system = line[0]
                types[system] = []
            if system is None:
                raise InputError("SYS / # / OBS TYPES: a continuation line before its system", source=path, line=i + 1)
            types[system] += line[7:60].split()
        elif label == "TIME OF FIRST OBS":
            name = line[48:51].strip() or "GPS"
            if name not in TIME_SYSTEMS:
                raise InputError(f"epochs in {name} time: landnav reads GPS, Galileo, BeiDou, QZSS and NavIC time",
                                 source=path, line=i + 1)
            offset = TIME_SYSTEMS[name]
        elif label == "APPROX POSITION XYZ":
            try:
                approx = np.array([float(line[14 * k:14 * k + 14]) for k in range(3)])
            except ValueError:
                approx = None
        elif label == "END OF HEADER":
            if not types:
                raise InputError("no SYS / # / OBS TYPES line: no observation codes", source=path)
            return types, i + 1, offset, approx
    raise InputError("no END OF HEADER line", source=path)


def _epoch_time(line: str) -> float:
    """GPS seconds since the GPS epoch of an epoch line (whole seconds kept exact)."""
    sec = line[19:29].strip()
    whole, _, frac = sec.partition(".")
    when = dt.datetime(int(line[2:6]), int(line[7:9]), int(line[10:12]), int(line[13:15]), int(line[16:18]),
                       int(whole), tzinfo=dt.timezone.utc)
    return gps_seconds(when) + (float("0." + frac) if frac else 0.0)     # the line's 0.1 us, not datetime's 1 us


def _columns(lines: list[str], rows: np.ndarray, sats: np.ndarray, epoch: np.ndarray, epoch_t: np.ndarray,
             epoch_flag: np.ndarray, types: dict[str, list[str]], path: Path, approx: np.ndarray | None) -> Observations:
    """The values, per system's codes, parsed from the satellite lines as fixed-width bytes."""
    codes = sorted({c for cs in types.values() for c in cs})
    m = len(rows)
    values = {c: np.full(m, np.nan) for c in codes}
    lli = {c: np.zeros(m, dtype=np.int8) for c in codes}
    system = np.array([s[0] for s in sats])
    bad: list[str] = []
    for s, cs in types.items():
        sel = np.flatnonzero(system == s)
        if not len(sel):
            continue
        width = 3 + FIELD * len(cs)
        block = np.frombuffer("".join(lines[r][:width].ljust(width) for r in rows[sel]).encode("ascii", "replace"),
                              dtype=np.uint8).reshape(len(sel), width)
        for k, c in enumerate(cs):
            f = block[:, 3 + FIELD * k:3 + FIELD * k + 14]
            v, ok = _f14_3(f)
            values[c][sel] = v
            if not ok.all():
                bad += [f"line {rows[sel][j] + 1} ({c})" for j in np.flatnonzero(~ok)]
            flag = block[:, 3 + FIELD * k + 14]
            lli[c][sel] = np.where((flag >= 48) & (flag <= 57), flag - 48, 0).astype(np.int8)
    unknown = ~np.isin(system, list(types))
    if unknown.any():
        bad += [f"line {r + 1} ({s}: no codes for its system)" for r, s in zip(rows[unknown], sats[unknown])]
    if bad:
        warn_counted("observation values that are no F14.3 number (NaN)", bad, source=path)
    return Observations(epoch_t[epoch], sats, values, lli, epoch_flag[epoch], str(path), rows + 1, approx)


def _f14_3(f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """F14.3 fields (n, 14) of ASCII bytes as numbers (NaN where blank), and which parsed."""
    blank = (f == 32).all(axis=1)
    digit = (f >= 48) & (f <= 57)
    d = np.where(digit, f.astype(np.int64) - 48, 0)
    int_w = 10 ** np.arange(9, -1, -1, dtype=np.int64)        # columns 0-9: the whole part
    frac_w = np.array([100, 10, 1], dtype=np.int64)          # columns 11-13: the thousandths
    milli = d[:, :10] @ int_w * 1000 + d[:, 11:14] @ frac_w
    neg = (f[:, :10] == 45).any(axis=1)
    # a well-formed field: its point in column 10, digits after it, blanks then an optional
    # minus then digits before it
    ok = blank | ((f[:, 10] == 46) & digit[:, 11:14].all(axis=1)
                  & ((f[:, :10] == 32) | (f[:, :10] == 45) | digit[:, :10]).all(axis=1))
    v = np.where(neg, -milli, milli) / 1000.0
    return np.where(blank | ~ok, np.nan, v), ok
