"""GPSD's regression corpus (test/daemon/*.log and GPSD's own decoding of each, *.log.chk)
through `landnav convert LOG --out DIR`, with no configuration, as a user would run it.

Per log: landnav's exit (0 written, 2 one error line, anything else or a traceback a crash);
GPSD's fixes (its TPV reports with mode >= 2, one per time) and how many landnav found at the
same time; landnav's fixes at a time GPSD reports none at (extra); and landnav's fixes more
than WRONG_M from every position GPSD reports within a second of them (wrong). Logs whose
reports carry no time are compared by position. Where GPSD keeps lat/lon at the first
NAV-SOL's (a u-blox 5-8 log), pyubx2's decoding of NAV-SOL is the reference instead.
The corpus is not shipped: GPSD's source (BSD-2) has it, e.g. Debian's `apt-get source gpsd`.

    python scripts/gpsd_corpus.py /path/to/gpsd-3.22/test/daemon [--csv OUT.csv]
"""

from __future__ import annotations

import argparse
import csv
import datetime as dt
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

TOL_DEG = 2e-6           # positions without times: the same digits, to 1e-4 arc-minute (0.19 m)
WRONG_M = 1.0            # further than this from what GPSD reports is a wrong position
TIME_TOL_S = 0.01
# GPSD's regression outputs date old logs 1024 weeks on (its GPS week rollover rule, run long
# after the logs were made): times are compared modulo 1024 weeks
ROLLOVER_S = 1024 * 604800.0


def gpsd_fixes(chk: Path) -> tuple[dict, np.ndarray]:
    """GPSD's TPV reports with a fix (mode >= 2): {UTC time or None: [(lat, lon), ...]}, and the distinct (lat, lon) of all, degrees. Where a TPV carries ECEF (a u-blox
    NAV-SOL log), its position is that: GPSD 3.22 leaves lat/lon at their first value there."""
    import pymap3d
    by_time: dict[dt.datetime, list] = {}
    seen: dict[tuple[float, float], None] = {}
    for line in chk.read_text(errors="replace").splitlines():
        if '"class":"TPV"' not in line:
            continue
        try:
            tpv = json.loads(line)
        except json.JSONDecodeError:
            continue
        if tpv.get("mode", 0) < 2 or "lat" not in tpv:
            continue
        if "ecefx" in tpv:
            lat, lon, _ = pymap3d.ecef2geodetic(tpv["ecefx"], tpv["ecefy"], tpv["ecefz"])
        else:
            lat, lon = tpv["lat"], tpv["lon"]
        seen[(round(float(lat), 9), round(float(lon), 9))] = None
        when = dt.datetime.fromisoformat(tpv["time"].replace("Z", "+00:00")) if "time" in tpv else None
        by_time.setdefault(when, []).append((float(lat), float(lon)))     # None: reports without a time
    return by_time, np.array(list(seen), float).reshape(-1, 2)


def _convert(log: Path, out: Path) -> tuple[int, str, str]:
    run = subprocess.run(["landnav", "convert", str(log), "--out", str(out)], capture_output=True, text=True)
    return run.returncode, run.stdout, run.stderr


def landnav_fixes(log: Path, out: Path, convert=_convert) -> tuple[int, str, np.ndarray, list]:
    """landnav's exit code, its messages, its fixes (lat, lon) and their UTC times (None in a
    log without a date). ``convert(log, out)`` runs `landnav convert` (exit code, stdout,
    stderr): by default as a user would, in its own process."""
    code, stdout, stderr = convert(log, out)
    gnss = out / "gnss.txt"
    if code != 0 or not gnss.exists():
        return code, stderr, np.zeros((0, 2)), []
    rows = np.loadtxt(gnss, comments="#", ndmin=2)
    week = re.search(r"GPS week (\d+)", stdout + stderr)
    times: list = [None] * len(rows)
    if week:
        from landnav.gpstime import leap_seconds_on, utc_from_gps
        w = int(week.group(1))
        leap = leap_seconds_on(utc_from_gps(w, float(rows[0, 0]), 18).date())
        times = [utc_from_gps(w, float(t), leap) for t in rows[:, 0]]
    return code, stderr, rows[:, 1:3], times


def _metres(a, b) -> float:
    dlat = (a[0] - b[0]) * 111_320.0
    return float(np.hypot(dlat, (a[1] - b[1]) * 111_320.0 * np.cos(np.radians(a[0]))))


def nav_sol_positions(log: Path) -> np.ndarray:
    """(lat, lon) of every NAV-SOL with a fix, decoded by pyubx2 and converted by pymap3d: the
    reference for logs whose GPSD report keeps lat/lon at their first value."""
    import pymap3d
    from pyubx2 import UBXReader
    out = []
    with log.open("rb") as f:
        for _raw, msg in UBXReader(f, protfilter=2, quitonerror=0):
            if msg is not None and msg.identity == "NAV-SOL" and msg.gpsFix >= 2 and msg.gpsfixOK:
                lat, lon, _ = pymap3d.ecef2geodetic(msg.ecefX / 100, msg.ecefY / 100, msg.ecefZ / 100)
                out.append((lat, lon))
    return np.array(out).reshape(-1, 2)


def compare(want: tuple[dict, np.ndarray], got: np.ndarray, times: list) -> dict:
    """GPSD's fixes found by landnav, landnav's fixes GPSD reports none at (extra), and
    landnav's fixes further than WRONG_M from what GPSD reports (at that time, or anywhere in
    a log whose reports carry no time)."""
    by_time, positions = want
    timeless = by_time.pop(None, [])
    if by_time and all(t is not None for t in times):
        keys = sorted(by_time)
        stamp = np.array([k.timestamp() for k in keys])
        hit, extra, wrong = set(), 0, 0
        for pos, t in zip(got, times):
            d = np.abs((stamp - t.timestamp() + ROLLOVER_S / 2) % ROLLOVER_S - ROLLOVER_S / 2)
            j = int(np.argmin(d))
            if d[j] > TIME_TOL_S:
                extra += 1
                continue
            hit.add(j)
            # GPSD's report of an epoch may hold the position of the one before (its cycle ends
            # at the first sentence of the next): what it reports within a second counts
            near = [q for k in np.flatnonzero(d <= 1.0 + TIME_TOL_S) for q in by_time[keys[k]]] + timeless
            if min(_metres(pos, q) for q in near) > WRONG_M:
                wrong += 1
        return {"gpsd_fixes": len(keys), "found": len(hit), "extra": extra, "wrong": wrong, "by": "time"}
    found = sum(any(np.abs(g - q).max() <= TOL_DEG for g in got) for q in positions)
    if len(positions) and not len(got):
        found = 0
    wrong = sum(all(_metres(g, q) > WRONG_M for q in positions) for g in got) if len(positions) else len(got)
    return {"gpsd_fixes": len(positions), "found": int(found), "extra": 0, "wrong": int(wrong), "by": "position"}


def one_log(log: Path, out: Path, convert=_convert) -> dict:
    """One log of the corpus through landnav against GPSD's reports of it (see the module
    docstring)."""
    want = gpsd_fixes(log.with_name(log.name + ".chk"))
    rc, err, got, times = landnav_fixes(log, out, convert)
    sol = nav_sol_positions(log) if len(want[1]) == 1 and len(got) > 1 else np.zeros((0, 2))
    if len(sol):          # GPSD's lat/lon stay at the first NAV-SOL's: check against pyubx2
        want = ({}, sol)
    head = log.read_bytes()[:200000]
    first_error = next((x for x in err.splitlines() if x.startswith("error:")), "")
    return {"log": log.name, "nmea": re.search(rb"\$[A-Z]{5},", head) is not None, "exit": rc,
            "crash": rc not in (0, 2) or "Traceback" in err, "landnav_fixes": len(got),
            **compare(want, got, times), "python_warning": "Warning:" in err,
            "error": first_error.replace(str(log), log.name)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", type=Path)
    ap.add_argument("--csv", type=Path)
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for log in sorted(args.folder.glob("*.log")):
            rows.append(r := one_log(log, Path(tmp) / log.stem))
            print(f"{log.name:36s} exit {r['exit']}  gpsd {r['gpsd_fixes']:5d}  landnav {r['landnav_fixes']:5d}  "
                  f"found {r['found']:5d}  extra {r['extra']:4d}  wrong {r['wrong']:4d}  {r['error'][:90]}", flush=True)
    if args.csv:
        with args.csv.open("w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows([r | {"error": r["error"][:160]} for r in rows])
    _summary(rows)


def _summary(rows: list[dict]) -> None:
    with_fixes = [r for r in rows if r["gpsd_fixes"] > 0]
    read = [r for r in with_fixes if r["exit"] == 0]
    refused = [r for r in with_fixes if r["exit"] != 0]
    total = sum(r["gpsd_fixes"] for r in with_fixes)
    print(f"\n{len(rows)} logs, {sum(r['crash'] for r in rows)} crashes, "
          f"{sum(r['python_warning'] for r in rows)} with a Python-format warning")
    print(f"{len(with_fixes)} logs where GPSD reports a fix: {len(read)} read, {len(refused)} refused "
          f"({', '.join(r['log'] for r in refused)})")
    nmea = [r for r in refused if r["nmea"]]
    print(f"  refused logs holding NMEA: {len(nmea)} ({', '.join(r['log'] for r in nmea)})")
    found = sum(r["found"] for r in with_fixes)
    print(f"GPSD's distinct fixes found: {found} of {total} ({100 * found / max(total, 1):.1f} %); "
          f"in the logs landnav reads: {found} of {sum(r['gpsd_fixes'] for r in read)}")
    print(f"landnav fixes at a time GPSD reports no fix at: {sum(r['extra'] for r in rows)} "
          f"(in {sum(r['extra'] > 0 for r in rows)} logs)")
    print(f"landnav fixes more than {WRONG_M:g} m from GPSD's: {sum(r['wrong'] for r in rows)} "
          f"(in {sum(r['wrong'] > 0 for r in rows)} logs)")


if __name__ == "__main__":
    sys.exit(main())
