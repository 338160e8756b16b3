"""The UBX messages a log is made of, decoded from their fixed layouts (with the scaling
pyubx2 applies; tests compare the two): ESF-MEAS by the core (``landnav_core::ubx_frames``),
NAV-PVT by numpy, and ESF-RAW one message at a time through pyubx2 (rare, and its time-tag
unit is receiver-specific)."""

from __future__ import annotations

import datetime as dt

import numpy as np

from landnav import _core
from landnav.gpstime import gps_seconds_of_week, leap_seconds_on
from landnav.units import DEG

GYRO_TYPES = {14: 0, 13: 1, 5: 2}          # ESF data type -> axis (x, y, z)
ACCEL_TYPES = {16: 0, 17: 1, 18: 2}
GYRO_LSB_DEG_S = 2.0 ** -12
ACCEL_LSB_M_S2 = 2.0 ** -10
SPEED_LSB_M_S = 1e-3


def signed24(v: int) -> int:
    return v - (1 << 24) if v & 0x800000 else v


def esf_meas(data: bytes, starts: np.ndarray, lengths: np.ndarray, offset_s: float) -> dict:
    """ESF-MEAS messages decoded together (the core reads the words: ``landnav_core::
    ubx_frames::esf_meas``): per message its offset and time tag (s); the gyro and
    accelerometer triads of the messages that hold all three axes as (offset, t, x, y, z) rows
    (rad/s, m/s^2; a repeated type: its last word); the counts of messages with only some
    axes; speeds (type 11) as (t, m/s) and wheel ticks (type 10) as (t, count, direction)."""
    e = _core.esf_meas(data, np.ascontiguousarray(starts, dtype=np.uint64), np.ascontiguousarray(lengths, dtype=np.uint32))
    tag = e["tag_ms"] * 1e-3
    t = tag + offset_s
    out: dict = {"start": starts, "tag": tag}
    for name, lsb in (("gyro", GYRO_LSB_DEG_S * DEG), ("accel", ACCEL_LSB_M_S2)):
        k = e[f"{name}_message"]
        out[f"{name}_partial"] = int(e[f"{name}_partial"])
        rows = np.empty((len(k), 5))
        rows[:, 0], rows[:, 1] = starts[k], t[k]
        np.multiply(e[name], lsb, out=rows[:, 2:])
        out[name] = rows
    sp, tk = e["speed"], e["tick"]
    out["speeds"] = list(zip(t[sp[:, 0]].tolist(), (sp[:, 1] * SPEED_LSB_M_S).tolist()))
    out["ticks"] = list(zip(t[tk[:, 0]].tolist(), (tk[:, 1] & 0x7FFFFF).tolist(),
                            np.where(tk[:, 1] & 0x800000, -1, 1).tolist()))
    return out


# UBX-NAV-PVT's 92-byte payload (protocol 15 and later)
PVT_DTYPE = np.dtype([("iTOW", "<u4"), ("year", "<u2"), ("month", "u1"), ("day", "u1"), ("hour", "u1"), ("min", "u1"),
                      ("sec", "u1"), ("valid", "u1"), ("tAcc", "<u4"), ("nano", "<i4"), ("fixType", "u1"),
                      ("flags", "u1"), ("flags2", "u1"), ("numSV", "u1"), ("lon", "<i4"), ("lat", "<i4"),
                      ("height", "<i4"), ("hMSL", "<i4"), ("hAcc", "<u4"), ("vAcc", "<u4"), ("velN", "<i4"),
                      ("velE", "<i4"), ("velD", "<i4"), ("gSpeed", "<i4"), ("headMot", "<i4"), ("sAcc", "<u4"),
                      ("headAcc", "<u4"), ("pDOP", "<u2"), ("rest", "V14")])


def nav_pvt(data: bytes, starts: np.ndarray, min_fix_type: int, leap_s: int, counts: dict):
    """NAV-PVT messages decoded together (1e-7 deg, mm, mm/s): the fixes as an array of (t, lat,
    lon, h, hAcc, vAcc, vN, vE, vD, sAcc) rows, the GPS week of each fix with a valid date, and
    the offset of each fix's message."""
    buf = np.frombuffer(data, dtype=np.uint8)
    rec = np.ascontiguousarray(buf[(starts + 6)[:, None] + np.arange(92)]).view(PVT_DTYPE).reshape(-1)
    counts["nav_pvt"] = len(rec)
    ok = (rec["fixType"] >= min_fix_type) & (rec["flags"] & 1 == 1)
    counts["no_fix"] = int((~ok).sum())
    r = rec[ok]
    t = r["iTOW"] * 1e-3
    fixes = np.column_stack([t, r["lat"] * 1e-7, r["lon"] * 1e-7, r["height"] * 1e-3, r["hAcc"] * 1e-3, r["vAcc"] * 1e-3,
                             r["velN"] * 1e-3, r["velE"] * 1e-3, r["velD"] * 1e-3, r["sAcc"] * 1e-3])
    _two_d(fixes, r["fixType"], counts)
    weeks = []
    for k in np.flatnonzero(r["valid"] & 3 == 3):
        when = dt.datetime(int(r["year"][k]), int(r["month"][k]), int(r["day"][k]), int(r["hour"][k]), int(r["min"][k]),
                           int(r["sec"][k]), tzinfo=dt.timezone.utc)
        week, sow = gps_seconds_of_week(when, leap_s if leap_s >= 0 else leap_seconds_on(when.date()))
        # the UTC date fixes the week; the whole seconds of iTOW and the date agree
        weeks.append(week - (1 if sow - t[k] > 302400 else 0) + (1 if t[k] - sow > 302400 else 0))
    return fixes, weeks, starts[ok]


# UBX-NAV-SOL's 52-byte payload (u-blox 5 to 8; replaced by NAV-PVT)
SOL_DTYPE = np.dtype([("iTOW", "<u4"), ("fTOW", "<i4"), ("week", "<i2"), ("gpsFix", "u1"), ("flags", "u1"),
                      ("ecefX", "<i4"), ("ecefY", "<i4"), ("ecefZ", "<i4"), ("pAcc", "<u4"), ("ecefVX", "<i4"),
                      ("ecefVY", "<i4"), ("ecefVZ", "<i4"), ("sAcc", "<u4"), ("pDOP", "<u2"), ("rest", "V6")])


def nav_sol(data: bytes, starts: np.ndarray, min_fix_type: int, counts: dict):
    """NAV-SOL messages (ECEF cm, cm/s) as :func:`nav_pvt`'s rows, for the receivers that send no
    NAV-PVT. Its pAcc is a 3-D accuracy: each axis gets pAcc / sqrt(3) (so the rows' hAcc, a
    horizontal radius, is pAcc sqrt(2/3)); its week is its own (flags bit 2: week valid)."""
    import pymap3d
    buf = np.frombuffer(data, dtype=np.uint8)
    rec = np.ascontiguousarray(buf[(starts + 6)[:, None] + np.arange(52)]).view(SOL_DTYPE).reshape(-1)
    counts["nav_sol"] = len(rec)
    ok = (rec["gpsFix"] >= min_fix_type) & (rec["flags"] & 1 == 1) & (rec["flags"] & 12 == 12)
    counts["no_fix"] = int((~ok).sum())
    r = rec[ok]
    x, y, z = (r[k] * 1e-2 for k in ("ecefX", "ecefY", "ecefZ"))
    lat, lon, h = pymap3d.ecef2geodetic(x, y, z)
    v_n = np.array(pymap3d.ecef2nedv(r["ecefVX"] * 1e-2, r["ecefVY"] * 1e-2, r["ecefVZ"] * 1e-2, lat, lon)).reshape(3, -1).T
    sigma = r["pAcc"] * 1e-2 / np.sqrt(3.0)
    t = r["iTOW"] * 1e-3 + r["fTOW"] * 1e-9
    fixes = np.column_stack([t, lat, lon, h, sigma * np.sqrt(2.0), sigma, v_n, r["sAcc"] * 1e-2]).reshape(-1, 10)
    _two_d(fixes, r["gpsFix"], counts)
    return fixes, [int(w) for w in r["week"]], starts[ok]


def _two_d(fixes: np.ndarray, fix_type: np.ndarray, counts: dict) -> None:
    """A 2-D fix (type 2) holds a height the receiver did not measure: no height, no vertical
    std (the GNSS noise model's rule for 2-D fixes), counted."""
    flat = fix_type == 2
    fixes[flat, 3] = fixes[flat, 5] = np.nan
    counts["two_d"] = int(flat.sum())


def esf_raw(msg, at: int, s: dict, rows: dict, tags: list, speeds: list, ticks: list, counts: dict) -> None:
    """One ESF-RAW message (through pyubx2): its samples into ``rows`` with the message's offset."""
    got: dict[str, dict] = {"gyro": {}, "accel": {}}
    for k in range(1, 64):
        if not hasattr(msg, f"data_{k:02d}"):
            break
        word = int.from_bytes(getattr(msg, f"data_{k:02d}"), "little")
        kind, value = (word >> 24) & 0xFF, word & 0xFFFFFF
        tag = int.from_bytes(getattr(msg, f"sTag_{k:02d}"), "little") * s["esf_raw_tick_s"]
        tags.append((at, tag))
        t = tag + s["sensor_time_offset_s"]
        if kind in GYRO_TYPES:
            got["gyro"][GYRO_TYPES[kind]] = (t, signed24(value) * GYRO_LSB_DEG_S * DEG)
        elif kind in ACCEL_TYPES:
            got["accel"][ACCEL_TYPES[kind]] = (t, signed24(value) * ACCEL_LSB_M_S2)
        elif kind == 11:
            speeds.append((t, signed24(value) * SPEED_LSB_M_S))
        elif kind == 10:
            ticks.append((t, value & 0x7FFFFF, -1 if value & 0x800000 else 1))
    for name, axes in got.items():
        if len(axes) == 3:
            rows[name].append((at, axes[0][0], axes[0][1], axes[1][1], axes[2][1]))
        elif axes:
            counts[f"{name}_incomplete"] = counts.get(f"{name}_incomplete", 0) + 1
