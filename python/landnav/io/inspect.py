"""What an input file holds, for ``landnav inspect``: the format found, record counts per
message or sentence type, the span, rate, gaps and time scale, and every warning with its
count. It reads the file with the same reader a run uses, so what it says is what a run gets."""

from __future__ import annotations

import warnings
from collections import Counter
from pathlib import Path

import numpy as np

from landnav.errors import InputError


def sniff(path: Path) -> str:
    """The format from the content (:func:`landnav.io.formats.content_format`: ubx, nmea,
    parquet, rinex, nex), else from the first lines: gyroview, csv (a header of names), kfgins_imu
    or kfgins_gnss (7 or 13 numbers a line: GNSS when a latitude, longitude or height column
    exceeds 1, which increments in rad and m/s never do)."""
    from landnav.io.formats import HEAD_BYTES, _gyroview_header, _table_header, content_format
    found = content_format(path)
    if found is not None:
        return found
    if _gyroview_header(path):          # the header tests a run uses
        return "gyroview"
    if path.suffix.lower() == ".csv" or _table_header(path):
        return "csv"
    with path.open("rb") as f:
        text = f.read(HEAD_BYTES).decode(errors="replace")
    for line in text.splitlines():
        parts = line.split()
        if not parts or line.lstrip().startswith("#"):
            continue
        try:
            vals = [abs(float(x)) for x in parts]
        except ValueError:
            raise InputError(f"not a format landnav reads: its first data line is {line[:80]!r}", source=path) from None
        return "kfgins_gnss" if len(vals) >= 4 and max(vals[1:4]) > 1.0 else "kfgins_imu"
    raise InputError("empty file: no data lines", source=path)


def _timing(t: np.ndarray) -> dict:
    if len(t) < 2:
        return {"records": int(len(t)), "start_s": float(t[0]) if len(t) else None}
    d = np.diff(t)
    step = float(np.median(d))
    gaps = np.flatnonzero(d > 1.5 * step)
    return {"records": int(len(t)), "start_s": float(t[0]), "end_s": float(t[-1]), "span_s": float(t[-1] - t[0]),
            "rate_hz": 1.0 / step if step > 0 else None, "gaps": int(len(gaps)),
            "longest_gap_s": float(d[gaps].max()) if len(gaps) else 0.0,
            "first_gaps": [f"{t[k]:.3f}..{t[k + 1]:.3f} s" for k in gaps[:5]]}


def inspect_file(path: str | Path, fmt: str = "auto") -> dict:
    """A JSON-ready description of one input file."""
    path = Path(path)
    kind = sniff(path) if fmt == "auto" else fmt
    info: dict = {"file": str(path), "format": kind}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if kind == "nmea":
            from landnav.io.nmea import read_nmea_log
            log = read_nmea_log(path)
            info |= {"sentences": dict(sorted(log.sentences.items())), "time_scale": log.time_scale,
                     "gps_week": log.week, "leap_seconds": log.leap_s,
                     "segments": [_timing(g.time_s) for g in log.segments],
                     "skipped": {k: len(v) for k, v in log.skipped.items()},
                     "restarts": [f"line {ln}: {a:.3f} s -> {b:.3f} s" for ln, a, b in log.restarts]}
        elif kind == "ubx":
            from landnav import _core
            fr = _core.ubx_frames(path.read_bytes())
            has_raw = bool(np.any((fr["class"] == 0x02) & (fr["id"] == 0x15)))
            has_fix = bool(np.any(((fr["class"] == 0x01) & (fr["id"] == 0x07)) | (fr["class"] == 0x10)))
            if has_fix or not has_raw:
                from landnav.io.ubx import read_ubx
                u = read_ubx(path)
                info |= {"messages": u.counts, "gps_week": u.week, "time_scale": "GPS seconds of week"}
                for name, data in (("gnss", u.gnss), ("imu", u.imu), ("odometer", u.odometer)):
                    if data is not None:
                        info[name] = _timing(np.asarray(data.time_s))
            if has_raw:
                from landnav.io.ubx_raw import read_ubx_raw
                info |= _raw_log(read_ubx_raw(path), "a u-blox log's raw GNSS (RXM-RAWX, RXM-SFRBX)")
                info.setdefault("time_scale", "GPS seconds since 1980-01-06 (raw GNSS)")
        elif kind == "gyroview":
            from landnav.io.gyroview import read_gyroview_blocks
            blocks = read_gyroview_blocks(path)
            info |= {"blocks": [_timing(b.time_s) for b in blocks], "time_scale": "the logger's seconds"}
        elif kind in ("kfgins_imu", "kfgins_gnss"):
            from landnav.io import read_gnss, read_imu
            data = read_imu(path) if kind == "kfgins_imu" else read_gnss(path)
            info |= {"records": _timing(data.time_s), "time_scale": "GPS seconds of week"}
        elif kind == "rinex":
            with path.open("rb") as f:
                head = f.readline().decode("ascii", "replace")
            if head[:9].strip().startswith(("2", "3")) and head[20:21] == "N":
                from landnav.io.rinex_nav import read_rinex_nav
                nav = read_rinex_nav(path)
                e = nav.ephemerides
                systems, n = np.unique(e.system, return_counts=True)
                records = {str(s): int(k) for s, k in zip(systems, n)}
                glo = nav.glonass.sat.astype(str) if nav.glonass is not None else np.zeros(0, dtype=str)
                if len(glo):
                    records["R"] = len(glo)
                info |= {"rinex": "navigation (broadcast ephemerides)", "records": records,
                         "satellites": int(len(np.unique(e.sat))) + len(set(glo)), "skipped_systems": nav.skipped,
                         "ionosphere": sorted(nav.klobuchar), "leap_seconds": nav.leap_seconds,
                         "toe_span_gps_s": [float(np.min(np.r_[e.toe_s, nav.glonass.toe_s if len(glo) else []])),
                                            float(np.max(np.r_[e.toe_s, nav.glonass.toe_s if len(glo) else []]))]}
            elif head[:9].strip().startswith(("2", "3")) and head[20:21] == "O":
                from landnav.io.raw_gnss import read_rinex_observations
                info |= {"rinex": "observations", "time_scale": "GPS seconds since 1980-01-06"} | _observations(
                    read_rinex_observations(path))
            else:
                info["note"] = ("a RINEX file landnav does not read (it reads RINEX 2 and 3 observation and navigation "
                                "files)")
        elif kind == "nex":
            from landnav.io.nex import read_nex
            info |= _raw_log(read_nex(path), "the phone's raw GNSS log (.nex)") | {
                "time_scale": "GPS seconds since 1980-01-06"}
        elif kind in ("csv", "parquet"):
            from landnav.io.columns import Table
            t = Table(path)
            info |= {"columns": t.columns, "rows": t.rows,
                     "note": "map its columns in [imu_columns] or [gnss_columns] to read it as a run's input"}
        else:
            raise InputError(f"unknown format {kind!r}", source=path)
    info["warnings"] = [str(w.message) for w in caught]
    info["warning_count"] = len(caught)
    return info


def _raw_log(log, what: str) -> dict:
    """A raw GNSS log's description: observations per system and code, epochs, the ephemerides
    and ionosphere it decoded, the reader's counts."""
    e, glo = log.navigation.ephemerides, log.navigation.glonass
    sats = set(e.sat.astype(str)) | (set(glo.sat.astype(str)) if glo is not None else set())
    return {"raw_gnss": what, "counts": log.counts} | _observations(log.observations) | {
        "ephemerides": sorted(sats), "ionosphere": sorted(log.navigation.klobuchar),
        "leap_seconds": log.navigation.leap_seconds}


def _observations(obs) -> dict:
    """Raw observations described: satellite records per system, epochs, satellites, values per code."""
    systems, n = np.unique([s[0] for s in obs.sat], return_counts=True)
    return {"records": {str(s): int(k) for s, k in zip(systems, n)}, "epochs": _timing(obs.epochs()),
            "satellites": int(len(np.unique(obs.sat))),
            "codes": {c: int(np.isfinite(v).sum()) for c, v in obs.values.items()}}


def count_lines(info: dict) -> Counter:
    """Records per kind for the console table."""
    return Counter(info.get("sentences") or {k: v for k, v in (info.get("messages") or {}).items() if v})
