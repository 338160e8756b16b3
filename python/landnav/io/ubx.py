"""u-blox UBX logs. The framing and checksums are checked in the Rust core
(``landnav_core::ubx_frames``, on the file's bytes) so that damage is counted, not silently
skipped; ESF-MEAS and NAV-PVT, nearly every message of a log, are decoded by numpy from their
fixed layouts (the scaling pyubx2 applies, tested equal to its decoding); pyubx2 decodes the
rest (ESF-RAW, the receiver's own solution, ...).

- NAV-PVT: position (1e-7 deg, mm), NED velocity (mm/s), accuracies; kept when
  ``fixType >= ubx.min_fix_type`` (2 = 2-D, the default; 3 = 3-D) and ``gnssFixOK``; a 2-D
  fix has no height (NaN: the GNSS noise model's rule for 2-D fixes). Its iTOW is GPS time of week
  (ms); the GPS week comes from its UTC date plus the leap seconds (``time.leap_seconds``).
  std north = east = hAcc / sqrt(2) (hAcc is a horizontal radius), down = vAcc, velocity
  std sAcc on each axis (velocities with sAcc >= 1000 m/s in every epoch are left out: not
  measured).
- NAV-SOL, in a log without NAV-PVT (u-blox 5 to 8): ECEF position and velocity (cm, cm/s)
  with its own week, kept on the same rule; its 3-D pAcc is split equally, pAcc / sqrt(3)
  on each axis.
- ESF-MEAS and ESF-RAW: gyro (data types 14, 13, 5 = x, y, z; deg/s * 2^-12) and accelerometer
  (16, 17, 18; m/s^2 * 2^-10) samples, rates times the sample interval, in the sensor's axes
  (``imu_columns.axes``, as for every format; forward-right-down by default); speed (11; m/s * 1e-3) and a single wheel
  tick (10, with ``ubx.wheel_tick_m``) as odometer speed. Their time tags are the receiver's
  sensor time: GPS time of week = tag * tick + ``ubx.sensor_time_offset_s``, the tick 1 ms for
  ESF-MEAS; ESF-RAW's tick is receiver-specific and not guessed (``ubx.esf_raw_tick_s``; unset,
  its samples are counted and not used).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from landnav import _core
from landnav.errors import InputError, warn_counted
from landnav.gpstime import LEAP_SECONDS, utc_from_gps
from landnav.types import GnssPositions, ImuIncrements
from landnav.units import DEG
from landnav.io.columns import axes_matrix
from landnav.io.ubx_decode import (  # the layouts, shared with the writer below
    ACCEL_LSB_M_S2, ACCEL_TYPES, GYRO_LSB_DEG_S, GYRO_TYPES, SPEED_LSB_M_S, esf_meas, esf_raw, nav_pvt, nav_sol,
)
from landnav.io.ubx_reference import MESSAGES as REFERENCE_MESSAGES, reference

# a speed accuracy this poor marks a NAV-PVT velocity as not measured (the writer uses it for
# data without velocities; the reader leaves such velocities out)
NO_VELOCITY_SACC_M_S = 1000.0


class NoUbxData(InputError):
    """A UBX log with neither fixes nor sensor samples (it may hold NMEA fixes instead)."""


@dataclass
class UbxLog:
    gnss: GnssPositions | None
    imu: ImuIncrements | None
    odometer: object | None
    week: int | None
    counts: dict = field(default_factory=dict)
    reference: object | None = None      # the receiver's own fused solution (ubx_reference.py)


def read_ubx(path: str | Path, settings: dict | None = None, leap_s: int = -1) -> UbxLog:
    """NAV-PVT fixes, ESF IMU samples and speeds of a UBX file (``settings``: the ``[ubx]``
    section)."""
    s = {"sensor_time_offset_s": 0.0, "axes": "forward,right,down", "min_fix_type": 2, "wheel_tick_m": 0.0,
         "esf_raw_tick_s": 0.0} | (settings or {})
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise InputError("file not found", source=path) from None
    counts = {"messages": 0, "nav_pvt": 0, "no_fix": 0, "esf": 0, "other_bytes": 0, "bad_checksum": 0, "truncated": 0,
              "undecoded": 0, "ticks_unused": 0, "esf_raw_unused": 0}
    fr = _core.ubx_frames(data)
    counts.update(other_bytes=int(fr["other_bytes"]), bad_checksum=int(fr["bad_checksum"]), truncated=int(fr["truncated"]))
    where = [f"byte {b}" for b in fr["damaged_at"]]
    starts, lengths = fr["start"].astype(np.int64), fr["length"].astype(np.int64)
    counts["messages"] = len(starts)
    meas = (fr["class"] == 0x10) & (fr["id"] == 0x02)
    # ESF-MEAS (hundreds a second) decoded by numpy; the rest, a few a second, by pyubx2
    esf = esf_meas(data, starts[meas], lengths[meas], s["sensor_time_offset_s"])
    counts["esf"] = int(meas.sum())
    for name in ("gyro", "accel"):
        if esf[f"{name}_partial"]:
            counts[f"{name}_incomplete"] = esf[f"{name}_partial"]
    any_pvt = (fr["class"] == 0x01) & (fr["id"] == 0x07)
    pvt = any_pvt & (lengths == 92)
    counts["nav_pvt_other_length"] = int((any_pvt & ~pvt).sum())
    fixes, weeks, fix_at = nav_pvt(data, starts[pvt], s["min_fix_type"], leap_s, counts)
    sol = (fr["class"] == 0x01) & (fr["id"] == 0x06) & (lengths == 52)
    if not any_pvt.any() and sol.any():        # an older receiver's solution (u-blox 5-8)
        fixes, weeks, fix_at = nav_sol(data, starts[sol], s["min_fix_type"], counts)
    fix_name = "NAV-SOL" if counts.get("nav_sol") else "NAV-PVT"
    # NAV-PVT objects only for a reference built from NAV-PVT and NAV-ATT / HNR-ATT
    att = ((fr["class"] == 0x01) & (fr["id"] == 0x05)) | ((fr["class"] == 0x28) & (fr["id"] == 0x01))
    decode = ~meas & ~(any_pvt & ~pvt) & (~pvt | att.any())
    speeds, ticks = list(esf["speeds"]), list(esf["ticks"])
    raw_rows: dict[str, list] = {"gyro": [], "accel": []}     # ESF-RAW: (offset, t, x, y, z)
    raw_tags: list[tuple[int, float]] = []
    ref_msgs: dict[str, list] = {}
    if decode.any():
        from pyubx2 import UBXReader    # only for the few messages numpy does not decode
    for k in np.flatnonzero(decode):
        at = int(starts[k])
        try:
            msg = UBXReader.parse(data[at:at + 8 + int(lengths[k])])
        except Exception:  # pyubx2 raises several kinds for payloads it cannot decode
            counts["undecoded"] += 1
            continue
        ident = msg.identity
        if ident == "NAV-PVT" and not (msg.fixType >= s["min_fix_type"] and msg.gnssFixOk):
            continue                       # counted by nav_pvt
        if ident == "ESF-RAW" and not s["esf_raw_tick_s"]:
            counts["esf_raw_unused"] += 1
        elif ident == "ESF-RAW":
            counts["esf"] += 1
            esf_raw(msg, at, s, raw_rows, raw_tags, speeds, ticks, counts)
        if ident in REFERENCE_MESSAGES or ident == "ESF-INS":
            if ident != "NAV-PVT":
                counts[ident] = counts.get(ident, 0) + 1
            ref_msgs.setdefault(ident, []).append(msg)
        # other messages (NAV-SAT, MON-*, ...) are not needed and not counted as damage
    streams = {name: _in_file_order(esf[name], raw_rows[name]) for name in ("gyro", "accel")}
    # GPS time of each fix minus the ESF time tag sent last before it: how the receiver's
    # sensor time relates to GPS time, to within its output latency (tens of ms)
    tag_at = np.concatenate([esf["start"], np.array([o for o, _t in raw_tags], dtype=np.int64)])
    tags = np.concatenate([esf["tag"], np.array([t for _o, t in raw_tags])])
    order = np.argsort(tag_at, kind="stable")
    tag_at, tags = tag_at[order], tags[order]
    before = np.searchsorted(tag_at, fix_at) - 1
    lags = fixes[before >= 0, 0] - tags[before[before >= 0]]
    if counts["bad_checksum"] or counts["truncated"]:
        warn_counted(f"damaged UBX messages skipped ({counts['bad_checksum']} bad checksums, {counts['truncated']} "
                     "truncated)", where, source=path)
    if counts["undecoded"]:
        warn_counted("UBX messages pyubx2 could not decode, skipped", ["?"] * counts["undecoded"], source=path)
    if counts["no_fix"]:
        warn_counted(f"{fix_name} epochs without a fix of type >= {s['min_fix_type']} (or gnssFixOK unset), left out",
                     [f"{counts['no_fix']} epochs"], source=path)
    if counts.get("two_d"):
        warn_counted(f"2-D fixes ({fix_name} fix type 2): no height", [f"{counts['two_d']} epochs"], source=path)
    if counts["nav_pvt_other_length"]:
        warn_counted("NAV-PVT messages not of protocol 15's 92 bytes, not used", [f"{counts['nav_pvt_other_length']} messages"],
                     source=path)
    if counts["esf_raw_unused"]:
        warn_counted("ESF-RAW messages not used: set ubx.esf_raw_tick_s (its time-tag unit) to use them",
                     [f"{counts['esf_raw_unused']} messages"], source=path)
    if not counts["messages"]:
        raise InputError(f"no UBX message in {len(data)} bytes (expected the sync bytes B5 62): is it a UBX log?",
                         source=path)
    week = weeks[0] if weeks else None
    if weeks and len(set(weeks)) > 1:
        raise InputError(f"the log crosses from GPS week {weeks[0]} to {weeks[-1]}: one week per run", source=path)
    gnss = None
    if len(fixes):
        f = fixes
        hs = f[:, 4] / np.sqrt(2)
        std = np.stack([hs, hs, f[:, 5]], -1)
        vs = np.repeat(f[:, 9:10], 3, axis=1)
        vel = f[:, 6:9] if (f[:, 9] < NO_VELOCITY_SACC_M_S).any() else None
        # hAcc, vAcc and sAcc are whole mm (mm/s): a 0 says "below 1 mm", read as that resolution
        gnss = GnssPositions(f[:, 0], f[:, 1] * DEG, f[:, 2] * DEG, f[:, 3], np.maximum(std, 1e-3), vel,
                             None if vel is None else np.maximum(vs, 1e-3), source=str(path))
    imu = _imu(streams, counts, s["axes"], path) if len(streams["gyro"]) or len(streams["accel"]) else None
    if imu is not None and len(lags):
        est = float(np.median(lags))
        counts["gps_minus_sensor_time_s"] = est
        if abs(est - s["sensor_time_offset_s"]) > 1.0:
            warn_counted("ESF time tags are not GPS time here: set ubx.sensor_time_offset_s", [
                f"GPS time minus the tag before each fix is {est:.3f} s (median of {len(lags)} fixes, within the "
                f"receiver's output latency), the offset set is {s['sensor_time_offset_s']:g} s"], source=path)
    odo = None
    if speeds:
        from landnav.types import Odometer
        sp = np.array(sorted(speeds))
        odo = Odometer(sp[:, 0], sp[:, 1], str(path))
    elif ticks:
        if s["wheel_tick_m"] > 0:
            from landnav.types import Odometer
            tk = np.array(sorted(ticks))
            count = np.unwrap(tk[:, 1], period=1 << 23)
            v = np.diff(count) * s["wheel_tick_m"] / np.diff(tk[:, 0]) * tk[1:, 2]
            odo = Odometer(tk[1:, 0], v, str(path))
        else:
            counts["ticks_unused"] = len(ticks)
            warn_counted("wheel ticks without ubx.wheel_tick_m (metres per tick), not used", [f"{len(ticks)} samples"],
                         source=path)
    if gnss is None and imu is None:
        raise NoUbxData(f"no NAV-PVT or NAV-SOL fix and no ESF sample among {counts['messages']} UBX messages",
                        source=path)
    ref = reference(ref_msgs, str(path), week) if set(ref_msgs) - {"NAV-PVT", "ESF-INS"} else None
    return UbxLog(gnss, imu, odo, week, counts, ref)


def _in_file_order(meas: np.ndarray, raw: list) -> np.ndarray:
    """(t, x, y, z) rows of ESF-MEAS and ESF-RAW together, in the order the file holds them."""
    if not raw:
        return meas[:, 1:]             # decoded in file order already
    a = np.concatenate([meas, np.array(raw, dtype=float).reshape(-1, 5)])
    return a[np.argsort(a[:, 0], kind="stable"), 1:]


def _captures(rows: list) -> list[np.ndarray]:
    """A stream's samples split where its time tags jump back (captures concatenated)."""
    a = np.array(rows, dtype=float)
    cuts = np.flatnonzero(np.diff(a[:, 0]) <= 0) + 1
    return np.split(a, cuts)


def _imu(streams: dict, counts: dict, axes: str, path: Path) -> ImuIncrements:
    """Gyro and accelerometer samples on one time grid: the gyro's time tags, the
    accelerometer's rates interpolated linearly onto them (F9R and M8U send them in separate
    messages a few ms apart; rates, not increments, so linear interpolation is a first-order
    hold of the rate). A log of several captures keeps the one with the most gyro samples
    (counted warning naming the others); samples outside the other stream's span are left out
    (counted)."""
    for name in ("gyro", "accel"):
        if counts.get(f"{name}_incomplete"):
            warn_counted(f"ESF messages with only some {name} axes, left out", [f"{counts[f'{name}_incomplete']} messages"],
                         source=path)
        if not len(streams[name]):
            raise InputError(f"ESF messages hold {'no gyro' if name == 'gyro' else 'no accelerometer'} samples: an IMU "
                             "needs both (data types 14, 13, 5 and 16, 17, 18)", source=path)
    gyro_caps, accel_caps = _captures(streams["gyro"]), _captures(streams["accel"])
    g = max(gyro_caps, key=len)
    if len(gyro_caps) > 1:
        counts["captures"] = len(gyro_caps)
        warn_counted("captures in the log (time tags jump back), the longest kept",
                     [f"{c[0, 0]:.3f}..{c[-1, 0]:.3f} s ({len(c)} samples)" for c in gyro_caps], source=path)
    overlap = [min(g[-1, 0], c[-1, 0]) - max(g[0, 0], c[0, 0]) for c in accel_caps]
    acc = accel_caps[int(np.argmax(overlap))]
    inside = (g[:, 0] >= acc[0, 0]) & (g[:, 0] <= acc[-1, 0])
    if (~inside).any():
        counts["gyro_outside_accel"] = int((~inside).sum())
        warn_counted("gyro samples outside the accelerometer's span, left out",
                     [f"t={v:.3f} s" for v in g[~inside, 0]], source=path)
    g = g[inside]
    if len(g) < 2:
        raise InputError("fewer than two gyro samples within the accelerometer's span", source=path)
    t = g[:, 0]
    f = np.stack([np.interp(t, acc[:, 0], acc[:, k]) for k in (1, 2, 3)], -1)
    c_bs = axes_matrix(axes, f"{path} (ubx.axes)")
    dt = np.diff(t, prepend=t[0] - np.median(np.diff(t)))
    return ImuIncrements(t, (g[:, 1:] * dt[:, None]) @ c_bs.T, (f * dt[:, None]) @ c_bs.T, source=str(path),
                         first_dt_s=float(dt[0]))


def _e7(deg: float) -> float:
    """A degree value that pyubx2's scaling (it truncates value / 1e-7 towards zero) turns
    into the nearest 1e-7 deg, not the next one down."""
    n = round(float(deg) * 1e7)
    return (n + (0.25 if n >= 0 else -0.25)) * 1e-7


def _esf_meas(t_s: float, data: list[tuple[int, int]]) -> bytes:
    from pyubx2 import GET, UBXMessage
    payload = struct.pack("<IHH", int(round(t_s * 1000)), len(data) << 11, 0)
    payload += b"".join(struct.pack("<I", (f & 0xFFFFFF) | (c << 24)) for f, c in data)
    return UBXMessage(b"\x10", b"\x02", GET, payload=payload).serialize()


def write_ubx(path: str | Path, gnss: GnssPositions | None, week: int, imu: ImuIncrements | None = None,
              leap_s: int = LEAP_SECONDS, odometer=None, accel_lag_s: float | None = None, nmea: bool = False,
              reference=None, sensor_time_offset_s: float = 0.0) -> None:
    """A UBX log through pyubx2's generator: NAV-PVT per fix, ESF-MEAS per IMU sample (the
    mean rates of each increment, time tag = GPS time of week in ms) and per odometer speed
    (data type 11), in time order. With ``accel_lag_s`` the log is written as an F9R or M8U
    writes it: the gyro (with a temperature, type 12) and the accelerometer in separate
    messages, the accelerometer's time tag that much later (its rates interpolated to that
    time); with ``nmea`` the fixes' RMC, GGA and GST lines are interleaved, as on a receiver's
    port carrying both protocols; with ``reference`` (a trajectory) a NAV-PVAT per record, as an
    F9R logs its own fused solution. ESF time tags are GPS time minus ``sensor_time_offset_s``
    (a receiver's sensor clock), the messages in GPS-time order as a receiver sends them."""
    from pyubx2 import GET, UBXMessage
    items = []
    if gnss is not None:
        for k in range(len(gnss)):
            t = float(gnss.time_s[k])
            utc = utc_from_gps(week, t, leap_s)
            v = gnss.v_n[k] if gnss.v_n is not None else np.zeros(3)
            sacc = float(gnss.v_std_ned[k, 0]) if gnss.v_std_ned is not None else NO_VELOCITY_SACC_M_S
            m = UBXMessage("NAV", "NAV-PVT", GET, iTOW=int(round(t * 1000)), year=utc.year, month=utc.month, day=utc.day,
                           hour=utc.hour, min=utc.minute, second=utc.second, validDate=1, validTime=1, fullyResolved=1,
                           fixType=3, gnssFixOk=1, numSV=12, lat=_e7(gnss.lat_rad[k] / DEG),
                           lon=_e7(gnss.lon_rad[k] / DEG), height=int(round(gnss.height_m[k] * 1000)),
                           hMSL=int(round(gnss.height_m[k] * 1000)),
                           hAcc=int(round(float(np.hypot(*gnss.std_ned_m[k, :2])) * 1000)),
                           vAcc=int(round(float(gnss.std_ned_m[k, 2]) * 1000)),
                           velN=int(round(v[0] * 1000)), velE=int(round(v[1] * 1000)), velD=int(round(v[2] * 1000)),
                           gSpeed=int(round(float(np.hypot(v[0], v[1])) * 1000)), sAcc=int(round(sacc * 1000)))
            items.append((t, 0, m.serialize()))
    if imu is not None:
        dt = imu.dt_s
        w = imu.dtheta_b / dt[:, None] / DEG / GYRO_LSB_DEG_S
        a = imu.dv_b / dt[:, None] / ACCEL_LSB_M_S2
        t_imu = imu.time_s
        if accel_lag_s:
            a = np.stack([np.interp(t_imu + accel_lag_s, t_imu, a[:, i]) for i in range(3)], -1)
        for k in range(len(imu)):
            t = float(t_imu[k])
            data = [(int(round(w[k, i])), code) for code, i in GYRO_TYPES.items()]
            acc = [(int(round(a[k, i])), code) for code, i in ACCEL_TYPES.items()]
            tag = t - sensor_time_offset_s
            if accel_lag_s:
                items.append((t, 1, _esf_meas(tag, data + [(2825, 12)])))   # 2825: 28.25 degC, as a real F9R sends
                items.append((t + accel_lag_s, 1, _esf_meas(tag + accel_lag_s, acc)))
            else:
                items.append((t, 1, _esf_meas(tag, data + acc)))
    if odometer is not None:
        for t, v in zip(odometer.time_s, odometer.speed_m_s):
            items.append((float(t), 2, _esf_meas(float(t) - sensor_time_offset_s, [(int(round(v / SPEED_LSB_M_S)), 11)])))
    if reference is not None:
        from landnav.io.ubx_reference import pvat_message
        for k in range(len(reference)):
            t = float(reference.time_s[k])
            items.append((t, 0, pvat_message(t, utc_from_gps(week, t, leap_s), reference.lat_rad[k] / DEG,
                                             reference.lon_rad[k] / DEG, reference.height_m[k], reference.v_n[k],
                                             reference.rpy_rad[k] / DEG)))
    if nmea and gnss is not None:
        from landnav.io.nmea import nmea_sentences
        for t, lines in zip(gnss.time_s, nmea_sentences(gnss, week, leap_s)):
            items.append((float(t) + 1e-4, 3, "".join(x + "\r\n" for x in lines).encode()))
    items.sort(key=lambda x: (x[0], x[1]))
    from landnav.io.table import atomic_write_bytes
    atomic_write_bytes(path, b"".join(b for _t, _o, b in items))


def quantized(imu: ImuIncrements) -> ImuIncrements:
    """The increments as an ESF-MEAS log carries them (rates rounded to their LSBs, time tags to
    the ms): the reference a UBX round trip must equal."""
    t = np.round(imu.time_s * 1000) * 1e-3
    dt = np.diff(t, prepend=t[0] - imu.dt_s[0])
    w = np.round(imu.dtheta_b / imu.dt_s[:, None] / DEG / GYRO_LSB_DEG_S) * GYRO_LSB_DEG_S * DEG
    a = np.round(imu.dv_b / imu.dt_s[:, None] / ACCEL_LSB_M_S2) * ACCEL_LSB_M_S2
    return ImuIncrements(t, w * dt[:, None], a * dt[:, None], source=imu.source, first_dt_s=float(dt[0]))
