"""RINEX 3.0x navigation files (RINEX 3.04 specification, A6-A14): the broadcast ephemerides of
GPS LNAV, Galileo and BeiDou D1/D2, and the header's ionosphere parameters and leap seconds.
Several files (one per system, as stations write them) merge into one set. The leap seconds are
GPS - UTC (a BeiDou header's BDT - UTC plus 14 s).

A record is its epoch line (satellite, time of clock, af0 af1 af2) and seven lines of four
fields (4X, 4D19.12; FORTRAN "D" exponents); a GLONASS record its epoch line and three lines of
the state (four from RINEX 3.05), its UTC time moved onto GPS time. A record of another system
(QZSS, SBAS, NavIC) is counted in ``skipped`` (not damage: no warning); a damaged record (a field that is no number, a short record) is
counted with its line and skipped; a file with no record read is one error naming the file.
RINEX 2 GPS navigation files are read too (a PRN of two digits, a two-digit year, 3X indents,
the header's ION ALPHA / ION BETA).
"""

from __future__ import annotations

import datetime as dt
from pathlib import Path
from typing import Any

import numpy as np

from landnav.ephemeris import Ephemerides, GlonassEphemerides, Klobuchar, NavigationData
from landnav.errors import InputError, warn_counted
from landnav.gpstime import BDT_BEHIND_GPS_S, BDT_WEEK0_GPS_WEEK, WEEK_S, gps_seconds, leap_seconds_on

# the lines of a record after its epoch line, by system (RINEX 3.04 tables A6, A8, A14)
BODY_LINES = {"G": 7, "E": 7, "C": 7, "J": 7, "I": 7, "R": 3, "S": 3}
# the fields of lines 1-7, in order, by system; None: not kept
_COMMON = ["iode", "crs", "delta_n", "m0", "cuc", "e", "cus", "sqrt_a", "toe_sow_s", "cic", "omega0", "cis",
           "i0", "crc", "omega", "omega_dot", "idot", None, "week", None]
FIELDS = {"G": _COMMON + ["accuracy_m", "health", "tgd_s", "iodc", "transmit_sow_s", None],
          "E": _COMMON + ["accuracy_m", "health", "tgd2_s", "tgd_s", "transmit_sow_s", None],
          "C": _COMMON + ["accuracy_m", "health", "tgd_s", "tgd2_s", "transmit_sow_s", "iodc"]}


def read_rinex_nav(*paths: str | Path) -> NavigationData:
    """The ephemerides of one or more navigation files, merged (in time order per satellite;
    a record repeated in two files is kept once)."""
    parts = [_read_one(Path(p)) for p in paths]
    glo = [g for p in parts for r in p[0] if "glonass" in r for g in r["glonass"]]
    recs = [r for p in parts for r in p[0] if "glonass" not in r]
    if not recs and not glo:
        raise InputError("no GPS, Galileo, BeiDou or GLONASS ephemeris in the navigation file(s)",
                         source=", ".join(map(str, paths)))
    seen, unique = set(), []
    for r in sorted(recs, key=lambda r: (r["sat"], r["toe_s"], r["toc_s"])):
        key = (r["sat"], r["toe_s"], r["toc_s"], r["iode"])
        if key not in seen:
            seen.add(key)
            unique.append(r)
    klob: dict[str, Klobuchar] = {}
    leap: int | None = None
    skipped: dict[str, int] = {}
    for _r, k, ls, sk in parts:
        klob = k | klob
        leap = leap if leap is not None else ls
        for s, n in sk.items():
            skipped[s] = skipped.get(s, 0) + n
    eph = Ephemerides.from_records(unique, ", ".join(map(str, paths)))
    glonass = None
    if glo:
        glo = list({(r["sat"], r["toe_s"]): r for r in sorted(glo, key=lambda r: (r["sat"], r["toe_s"]))}.values())
        col = {k: np.array([r[k] for r in glo], dtype=float) for k in ("pos_m", "vel_m_s", "acc_m_s2", "tau_n_s",
                                                                        "gamma_n", "health")}
        glonass = GlonassEphemerides(np.array([r["sat"] for r in glo]), np.array([r["toe_s"] for r in glo]),
                                     col["pos_m"], col["vel_m_s"], col["acc_m_s2"], col["tau_n_s"], col["gamma_n"],
                                     np.array([r["channel"] for r in glo], dtype=int), col["health"],
                                     ", ".join(map(str, paths)), np.array([r["line"] for r in glo]))
    return NavigationData(eph, klob, leap, skipped, glonass)


def _number(text: str) -> float:
    t = text.strip().replace("D", "E").replace("d", "e")
    return float(t) if t else np.nan


def _read_one(path: Path) -> tuple[list[dict[str, Any]], dict[str, Klobuchar], int | None, dict[str, int]]:
    try:
        lines = path.read_text(encoding="ascii", errors="replace").splitlines()
    except FileNotFoundError:
        raise InputError("file not found", source=path) from None
    if not lines or "RINEX VERSION / TYPE" not in lines[0]:
        raise InputError("not a RINEX file: its first line has no 'RINEX VERSION / TYPE' label", source=path, line=1)
    version = lines[0][:9].strip()
    v2 = version.startswith("2")
    if not (version.startswith("3") or v2) or lines[0][20:21] != "N":
        raise InputError(f"RINEX {version} file of type {lines[0][20:21]!r}: landnav reads RINEX 3 navigation files "
                         "(type N) and RINEX 2 GPS navigation files", source=path, line=1)
    klob: dict[str, list[Any]] = {}
    leap = None
    body = None
    for i, line in enumerate(lines):
        label = line[60:].strip()
        if v2 and label in ("ION ALPHA", "ION BETA"):       # RINEX 2: 2X, 4D12.4
            try:
                klob.setdefault("GPS", [None, None])[label == "ION BETA"] = tuple(
                    _number(line[2 + 12 * k:14 + 12 * k]) for k in range(4))
            except ValueError:
                raise InputError(f"{label}: a field is no number", source=path, line=i + 1) from None
        elif label == "IONOSPHERIC CORR" and line[:4] in ("GPSA", "GPSB", "BDSA", "BDSB"):
            try:
                klob.setdefault(line[:3], [None, None])["AB".index(line[3])] = tuple(
                    _number(line[5 + 12 * k:17 + 12 * k]) for k in range(4))
            except ValueError:
                raise InputError(f"IONOSPHERIC CORR {line[:4]}: a field is no number", source=path, line=i + 1) from None
        elif label == "LEAP SECONDS":
            try:
                leap = int(line[:6])
            except ValueError:
                raise InputError("LEAP SECONDS: not a whole number", source=path, line=i + 1) from None
            # BDT - UTC where the line says BDS, or in a BeiDou file that names no time system
            # (its week is a BDT week): GPS - UTC is 14 s more
            if line[24:27] == "BDS" or (not line[24:27].strip() and lines[0][40:41] == "C"):
                leap += int(BDT_BEHIND_GPS_S)
        elif label == "END OF HEADER":
            body = i + 1
            break
    if body is None:
        raise InputError("no END OF HEADER line", source=path)
    records: list[dict[str, Any]] = []
    glonass: list[dict[str, Any]] = []
    skipped: dict[str, int] = {}
    damaged: list[str] = []
    # RINEX 3.05 gives GLONASS a fourth line (status, L1-L2 delay, URA, health flags)
    r_lines = 4 if not v2 and _version_at_least(version, 3.05) else 3
    i = body
    while i < len(lines):
        line = lines[i]
        if not line.strip():
            i += 1
            continue
        if v2:
            try:
                records.append(_record_v2(lines, i))
            except (ValueError, IndexError):
                damaged.append(f"line {i + 1}")
            i += 8
            continue
        s = line[0]
        n_body = r_lines if s == "R" else BODY_LINES.get(s)
        if n_body is None:
            damaged.append(f"line {i + 1}")
            i += 1
            continue
        if s == "R":
            try:
                glonass.append(_glonass_record(lines, i, leap))
            except (ValueError, IndexError):
                damaged.append(f"line {i + 1}")
            i += 1 + n_body
            continue
        if s not in FIELDS:
            skipped[s] = skipped.get(s, 0) + 1
            i += 1 + n_body
            continue
        try:
            records.append(_record(lines, i, n_body))
        except (ValueError, IndexError):
            damaged.append(f"line {i + 1}")
        i += 1 + n_body
    if damaged:
        warn_counted("navigation records damaged (skipped)", damaged, source=path)
    k = {s: Klobuchar(*ab) for s, ab in klob.items() if None not in ab}
    for r in records + glonass:
        r["line"] = r.pop("_line")
    if glonass:
        records.append({"glonass": glonass})
    return records, k, leap, skipped


def _version_at_least(version: str, v: float) -> bool:
    try:
        return float(version) >= v - 1e-9
    except ValueError:
        return False


def _glonass_record(lines: list[str], i: int, leap: int | None) -> dict[str, Any]:
    """A RINEX 3 GLONASS record (table A10): the epoch line (slot, time of ephemeris in UTC,
    -tau_n, gamma_n, frame time) and the X, Y, Z lines (km, km/s, km/s^2, then health, the
    frequency channel, the age). The time moves onto GPS time by the leap seconds of the header,
    else of its date."""
    head = lines[i]
    when = dt.datetime(int(head[4:8]), int(head[9:11]), int(head[12:14]), int(head[15:17]), int(head[18:20]),
                       int(head[21:23]), tzinfo=dt.timezone.utc)
    clock = [_number(head[23 + 19 * j:42 + 19 * j]) for j in range(3)]
    rows = []
    for k in range(1, 4):
        line = lines[i + k].ljust(80)
        if not line.startswith("    "):
            raise ValueError("a record line without its 4-blank indent")
        rows.append([_number(line[4 + 19 * j:23 + 19 * j]) for j in range(4)])
    ls = leap if leap is not None else leap_seconds_on(when.date())
    m = np.array(rows, dtype=float)
    if not np.isfinite(m[:, :3]).all() or not np.isfinite(clock[:2]).all():
        raise ValueError("a state or clock field missing")
    channel = int(m[1, 3])
    return {"sat": head[:3].replace(" ", "0"), "_line": i + 1, "toe_s": gps_seconds(when) + ls,
            "pos_m": m[:, 0] * 1e3, "vel_m_s": m[:, 1] * 1e3, "acc_m_s2": m[:, 2] * 1e3, "tau_n_s": -clock[0],
            "gamma_n": clock[1], "channel": channel - 256 if channel > 128 else channel, "health": m[0, 3]}


def _record(lines: list[str], i: int, n_body: int) -> dict[str, Any]:
    head = lines[i]
    when = dt.datetime(int(head[4:8]), int(head[9:11]), int(head[12:14]), int(head[15:17]), int(head[18:20]),
                       int(head[21:23]), tzinfo=dt.timezone.utc)
    values = []
    for k in range(1, n_body + 1):
        line = lines[i + k].ljust(80)
        if not line.startswith("    "):
            raise ValueError("a record line without its 4-blank indent")
        values += [_number(line[4 + 19 * j:23 + 19 * j]) for j in range(4)]
    return _assemble(head[:3].replace(" ", "0"), when, [_number(head[23 + 19 * j:42 + 19 * j]) for j in range(3)],
                     values, i + 1)


def _record_v2(lines: list[str], i: int) -> dict[str, Any]:
    """A RINEX 2 GPS record: I2 PRN, the epoch (2-digit year: 1980-2079), 3D19.12; then seven
    lines of 3X, 4D19.12."""
    head = lines[i].ljust(79)
    yy = int(head[3:5])
    sec = float(head[17:22])
    when = dt.datetime(2000 + yy if yy < 80 else 1900 + yy, int(head[6:8]), int(head[9:11]), int(head[12:14]),
                       int(head[15:17]), int(sec), tzinfo=dt.timezone.utc)
    values = []
    for k in range(1, 8):
        line = lines[i + k].ljust(79)
        if line[:3].strip():
            raise ValueError("a record line without its 3-blank indent")
        values += [_number(line[3 + 19 * j:22 + 19 * j]) for j in range(4)]
    return _assemble(f"G{int(head[:2]):02d}", when, [_number(head[22 + 19 * j:41 + 19 * j]) for j in range(3)],
                     values, i + 1)


def _assemble(sat: str, when: dt.datetime, clock: list[float], values: list[float], line: int) -> dict[str, Any]:
    """A record's fields by name, its toe and toc on the GPS time scale."""
    s = sat[0]
    toc = gps_seconds(when)           # in the system's time, counted from 1980-01-06
    r: dict[str, Any] = {"sat": sat, "_line": line, "af0": clock[0], "af1": clock[1], "af2": clock[2]}
    for name, v in zip(FIELDS[s], values):
        if name is not None:
            r[name] = v
    for name in ("m0", "e", "sqrt_a", "toe_sow_s", "omega0", "i0", "omega", "week"):
        if not np.isfinite(r[name]):
            raise ValueError(f"{name} missing")
    week = int(r["week"])
    if s == "C":          # BDT: 14 s behind GPS time, its week 0 is GPS week 1356
        r["toe_s"] = (week + BDT_WEEK0_GPS_WEEK) * WEEK_S + r["toe_sow_s"] + BDT_BEHIND_GPS_S
        r["toc_s"] = toc + BDT_BEHIND_GPS_S
    else:                 # GPS time; Galileo's week in RINEX 3 is counted as GPS's
        r["toe_s"] = week * WEEK_S + r["toe_sow_s"]
        r["toc_s"] = toc
    return r
