"""The phone's ``.nex`` raw GNSS log ("Navigation Sensor Data Exchange", open-aided-navigation's
Android logger): per epoch every signal's pseudorange, range rate and C/N0, and the satellites'
navigation messages, from which the GPS, Galileo and BeiDou (MEO, IGSO) ephemerides and the
Klobuchar parameters are decoded (``gps_lnav``, ``gal_inav``, ``bds_d1``).

A message is ``NE``, group (u8), type (u8), CRC type (u8), payload length (u32 LE) and the
payload; only CRC type 0 (none) exists. Group 2 type 0 is one raw epoch: byte 0 the number of
measurements, bytes 1-8 the time tag (u64, ns), byte 17 flags (bit 0 the tag is valid, bit 2
the receiver set its clock here), then 44-byte measurements (constellation as Android numbers
it, satellite id, pseudorange f64 m, range rate f64 m/s, carrier phase f64, their stds f32,
C/N0 u8 dB-Hz, carrier frequency f32 Hz, flags u8: bit 0 pseudorange valid, bit 1 range rate
valid, bit 3 frequency given). Group 2 type 1 is one navigation message: satellite id (i32),
its kind (u8; 1 a GPS L1 C/A subframe, 4 a BeiDou D1/D2 subframe, each ten 32-bit big-endian
words; 3 a Galileo I/NAV page of 29 bytes; 2 a GLONASS string, counted, not decoded yet) and
the data.

Time: before the receiver first sets its clock (the flag) the tags count its own time since it
started; those epochs are skipped and counted. From there on a tag is the GPS time of week,
dated by the week of the file's own ephemerides. BeiDou's pseudoranges are the reception time
in GPS time less the transmission time in BDT: 14 s (4197 km) more than the range with the
clocks; that is taken off (counted in ``beidou_pseudoranges_less_14_s``), so that every
pseudorange is c times a travel time with the receiver's clock. Stray bytes between messages, a
cut last message and unusable measurements are counted warnings.
"""

from __future__ import annotations

import datetime as dt
import struct
from pathlib import Path

import numpy as np

from landnav.ephemeris import Ephemerides
from landnav.errors import InputError, warn_counted, warn_data
from landnav.gpstime import WEEK_S, gps_seconds_of_week
from landnav.io.bds_d1 import D1Collector
from landnav.io.glo_strings import GloCollector
from landnav.io.gal_inav import InavCollector
from landnav.io.gps_lnav import UNRECEIVED_WORD, LnavCollector
from landnav.io.raw_log import RawLog, navigation_of, observations_from_rows, with_glonass
from landnav.observations import Observations

SYNC = b"NE"
BDT_PR_OFFSET_M = 299792458.0 * 14.0       # BDT is 14 s behind GPS time
HEADER = 9
MEASUREMENT = np.dtype({"names": ["constellation", "svid", "pr", "rr", "cp", "pr_std", "rr_std", "cp_std", "cn0",
                                  "freq", "flags"],
                        "formats": ["u1", "u1", "<f8", "<f8", "<f8", "<f4", "<f4", "<f4", "u1", "<f4", "u1"],
                        "offsets": [0, 1, 2, 10, 18, 26, 30, 34, 38, 39, 43], "itemsize": 44})
# Android's constellation numbers to RINEX system letters
SYSTEM = {1: "G", 2: "S", 3: "R", 4: "J", 5: "C", 6: "E", 7: "I"}
# the RINEX code of a signal by system and carrier (MHz, rounded): pseudorange code; Doppler and
# C/N0 take its band and attribute
CODES = {("G", 1575): "C1C", ("G", 1176): "C5Q", ("E", 1575): "C1C", ("E", 1176): "C5Q", ("C", 1561): "C2I",
         ("C", 1176): "C5P", ("J", 1575): "C1C", ("J", 1176): "C5Q", ("S", 1575): "C1C", ("I", 1176): "C5A"}


def _frames(data: bytes, path: Path) -> tuple[list[tuple[int, int, int, int]], list[str]]:
    """(group, type, payload start, payload length) of every message, and the damage found."""
    out, damage = [], []
    i, n = 0, len(data)
    while i < n:
        if data[i:i + 2] != SYNC:
            j = data.find(SYNC, i + 1)
            j = n if j < 0 else j
            damage.append(f"{j - i} stray bytes at byte {i}")
            i = j
            continue
        if i + HEADER > n:
            damage.append(f"a cut message header at byte {i}")
            break
        group, kind, crc = data[i + 2], data[i + 3], data[i + 4]
        length = struct.unpack_from("<I", data, i + 5)[0]
        if crc != 0:
            raise InputError(f"a message with CRC type {crc} at byte {i}: landnav knows only type 0", source=path)
        if i + HEADER + length > n:
            damage.append(f"a message cut at byte {i}")
            break
        out.append((group, kind, i + HEADER, length))
        i += HEADER + length
    return out, damage


def read_nex(path: str | Path, pivot_week: int | None = None) -> RawLog:
    """The observations and navigation data of a .nex file (see the module docstring).
    ``pivot_week``: a GPS week near the recording, to resolve the broadcast ten-bit week
    (default: this week; right for recordings of the last ten years)."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise InputError("file not found", source=path) from None
    if not data.startswith(SYNC):
        raise InputError("not a .nex log: it does not start with a message's sync bytes 'NE'", source=path)
    frames, damage = _frames(data, path)
    lnav = LnavCollector(gps_seconds_of_week(dt.datetime.now(dt.timezone.utc))[0] if pivot_week is None else pivot_week)
    d1 = D1Collector()
    glo = GloCollector()
    inav = InavCollector()
    other_nav: dict[int, int] = {}
    epochs: list[tuple[int, int, int]] = []            # (payload start, count, flags)
    tags: list[int] = []
    for group, kind, start, length in frames:
        if group == 2 and kind == 0:
            if length < 18:
                damage.append(f"a raw epoch of {length} bytes at byte {start - HEADER}")
                continue
            count = data[start]
            if length < 18 + 44 * count:
                damage.append(f"a raw epoch shorter than its {count} measurements at byte {start - HEADER}")
                continue
            epochs.append((start, count, data[start + 17]))
            tags.append(struct.unpack_from("<Q", data, start + 1)[0])
        elif group == 2 and kind == 1 and length >= 5:
            svid, nav_kind = struct.unpack_from("<iB", data, start)
            if nav_kind == 1 and length >= 45:
                lnav.add(svid, list(struct.unpack_from(">10I", data, start + 5)))
            elif nav_kind == 4 and length >= 45:
                d1.add(svid, list(struct.unpack_from(">10I", data, start + 5)))
            elif nav_kind == 3 and length >= 34:
                inav.add(svid, data[start + 5:start + 34])
            elif nav_kind == 2 and length >= 16:
                glo.add(svid, data[start + 5:start + 16])
            else:
                other_nav[nav_kind] = other_nav.get(nav_kind, 0) + 1
    if damage:
        warn_counted("damaged places (skipped)", damage, source=path)
    nav, decoded = navigation_of(str(path), lnav, d1, inav)
    obs, counts, channels = _observations(data, epochs, tags, nav.ephemerides, path)
    nav, glonass = with_glonass(nav, glo, str(path), channels)
    counts |= {"messages": len(frames)} | decoded | glonass
    counts |= {f"navigation_messages_of_kind_{k}_not_decoded": v for k, v in sorted(other_nav.items())}
    if lnav.bad_parity or d1.bad_parity:
        warn_data(f"{lnav.bad_parity} GPS and {d1.bad_parity} BeiDou subframes failed their parity check (not used)",
                  source=path)
    if lnav.unreceived or d1.unreceived:
        warn_data(f"{lnav.unreceived} GPS and {d1.unreceived} BeiDou subframes are incomplete: the phone marked "
                  f"words it did not receive (0x{UNRECEIVED_WORD:08X}; not used)", source=path)
    return RawLog(obs, nav, counts)


def _observations(data: bytes, epochs: list[tuple[int, int, int]], tags: list[int], eph: Ephemerides,
                  path: Path) -> tuple[Observations, dict[str, int], dict[str, int]]:
    counts = {"epochs": len(epochs), "epochs_before_gps_time": 0, "epochs_tag_invalid": 0, "measurements": 0,
              "measurements_not_read": 0}
    set_at = [k for k, (_s, _c, f) in enumerate(epochs) if f & 4]
    first = set_at[0] if set_at else 0
    counts["epochs_before_gps_time"] = first
    if len(eph) == 0 and len(epochs) > first:
        raise InputError("no complete GPS ephemeris (subframes 1-3) in the log to date its epochs by", source=path)
    # the week of the epochs from the ephemerides' own (GPS-scale) times of ephemeris, hours from them
    ref_week = int(eph.toe_s[0] // WEEK_S) if len(eph) else 0
    ref_sow = float(eph.toe_s[0] - ref_week * WEEK_S) if len(eph) else 0.0
    blocks, times, starts = [], [], []
    for k in range(first, len(epochs)):
        start, count, flags = epochs[k]
        if not flags & 1:
            counts["epochs_tag_invalid"] += 1
            continue
        sow = tags[k] * 1e-9
        if sow >= WEEK_S:
            counts["epochs_tag_invalid"] += 1
            continue
        week = ref_week + int(round((ref_sow - sow) / WEEK_S))
        blocks.append(np.frombuffer(data, MEASUREMENT, count, start + 18))
        times.append(np.full(count, week * WEEK_S + sow))
        starts.append(np.full(count, start - HEADER))
        counts["measurements"] += count
    m = np.concatenate(blocks) if blocks else np.zeros(0, MEASUREMENT)
    t_all = np.concatenate(times) if times else np.zeros(0)
    at = np.concatenate(starts) if starts else np.zeros(0, dtype=int)
    # each distinct (constellation, band, valid) and (constellation, svid) named once
    freq = m["freq"].astype(float)
    keys, back = np.unique(np.column_stack([m["constellation"].astype(np.int64), np.round(freq / 1e5).astype(np.int64),
                                            (m["flags"] & 8).astype(np.int64)]), axis=0, return_inverse=True)
    firsts = np.unique(back.reshape(-1), return_index=True)[1]
    system = np.array([SYSTEM.get(int(c), "") for c in keys[:, 0]], dtype="<U1")[back.reshape(-1)]
    code = np.array([_code(SYSTEM.get(int(c), ""), float(freq[j])) or "" if SYSTEM.get(int(c)) and fl else ""
                     for (c, _f, fl), j in zip(keys, firsts)], dtype="<U3")[back.reshape(-1)]
    sats, at_sat = np.unique(np.column_stack([m["constellation"].astype(np.int64), m["svid"].astype(np.int64)]), axis=0,
                             return_inverse=True)
    name = np.array([_sat_name(SYSTEM.get(int(c), ""), int(v)) or "" for c, v in sats], dtype="<U3")[at_sat.reshape(-1)]
    name = np.where(code != "", name, "")
    ok = (code != "") & (name != "")
    # GLONASS's FDMA channel of each satellite named, from its carrier (1602 MHz + k 0.5625 MHz)
    glo = ok & (system == "R")
    channels = {str(s): int(round((f - 1602.0e6) / 562.5e3)) for s, f in zip(name[glo], freq[glo])}
    not_read = [f"byte {b}: constellation {c} satellite {v}"
                for b, c, v in zip(at[~ok], m["constellation"][~ok], m["svid"][~ok])]
    m, t_all, system, code, name, freq = m[ok], t_all[ok], system[ok], code[ok], name[ok], freq[ok]
    pr = np.where(m["flags"] & 1, m["pr"], np.nan)
    # BeiDou: received in GPS time, sent in BDT (see the module docstring)
    bdt = (system == "C") & (pr > BDT_PR_OFFSET_M / 2)
    pr = np.where(bdt, pr - BDT_PR_OFFSET_M, pr)
    if bdt.any():
        counts["beidou_pseudoranges_less_14_s"] = int(bdt.sum())
    lam = 299792458.0 / freq
    dop = np.where(m["flags"] & 2, -m["rr"] / lam, np.nan)
    counts["measurements_not_read"] = len(not_read)
    if not_read:
        warn_counted("measurements of a system, satellite or band landnav does not name (skipped)", not_read,
                     source=path)
    return observations_from_rows(t_all.tolist(), name.tolist(), code.tolist(), pr.tolist(), dop.tolist(),
                                  m["cn0"].astype(float).tolist(), str(path)), counts, channels


def _code(system: str, freq_hz: float) -> str | None:
    """The RINEX pseudorange code of a signal; GLONASS's G1 band by its FDMA channels
    (1598.0625-1605.375 MHz)."""
    if system == "R":
        return "C1C" if 1597.5e6 < freq_hz < 1606.0e6 else None
    return CODES.get((system, int(round(freq_hz / 1e6))))


def _sat_name(system: str | None, svid: int) -> str | None:
    """The RINEX name of Android's (constellation, svid); None where it names no satellite
    (a GLONASS signal known only by its frequency channel)."""
    if system == "J":
        svid -= 192
    elif system == "S":
        svid -= 100
    elif system == "R" and svid > 24:
        return None
    return f"{system}{svid:02d}" if 0 < svid < 100 else None
