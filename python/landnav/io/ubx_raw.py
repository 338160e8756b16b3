"""A u-blox log's raw GNSS: UBX-RXM-RAWX (every signal's pseudorange, carrier phase, Doppler and
C/N0 per epoch) and UBX-RXM-SFRBX (the navigation message words: GPS L1 C/A subframes decoded
into ephemerides and Klobuchar parameters by ``gps_lnav``, Galileo I/NAV pages by ``gal_inav``,
BeiDou D1 subframes by ``bds_d1`` and the GEOs' D2 pages by ``bds_d2``, GLONASS strings by
``glo_strings``), as the u-blox M8 and F9 interface descriptions lay them out.

SFRBX words: GPS and BeiDou ten 30-bit words, right-aligned in 32 bits; Galileo (E1-B or E5b-I)
the even page part in words 1-4 and the odd one in words 5-8, each 120 bits from the first
word's most significant bit (an F9 adds a ninth word, not used); GLONASS the 85-bit string
from words 1-3's most significant bit, the channel freqId - 7. Every page, subframe and string
passes its check (CRC-24Q, parity, Hamming code) before it is used.

RAWX: rcvTow (R8, s), week (U2), leapS (I1), numMeas (U1), recStat (bit 1: the clock was
reset), then 32 bytes a measurement: prMes (R8, m), cpMes (R8, cycles), doMes (R4, Hz), gnssId,
svId, sigId, freqId, locktime (U2, ms), cno (dB-Hz), the std codes, trkStat (bit 0 pseudorange
valid, bit 1 carrier valid, bit 2 half cycle resolved). An epoch's time is the receiver's
week and rcvTow: its clock, as the pseudoranges' (which carry its offset). A carrier phase
without a valid bit is left out; one whose lock time fell is marked with a loss of lock.

The framing and checksums are the UBX reader's (``_core.ubx_frames``); RAWX and SFRBX payloads
are decoded here by numpy; pyubx2 decodes them the same (tested).
"""

from __future__ import annotations

import struct
from pathlib import Path
from typing import Any

import numpy as np

from landnav import _core
from landnav.ephemeris import Ephemerides, Klobuchar, NavigationData
from landnav.errors import InputError, warn_counted
from landnav.gpstime import WEEK_S
from landnav.io.bds_d1 import D1Collector
from landnav.io.gal_inav import InavCollector
from landnav.io.glo_strings import GloCollector
from landnav.io.gps_lnav import LnavCollector
from landnav.io.raw_log import RawLog, navigation_of, observations_from_rows, with_glonass
from landnav.observations import Observations

MEASUREMENT = np.dtype({"names": ["pr", "cp", "do", "gnss", "sv", "sig", "freq", "lock", "cno", "pr_std", "cp_std",
                                  "do_std", "trk"],
                        "formats": ["<f8", "<f8", "<f4", "u1", "u1", "u1", "u1", "<u2", "u1", "u1", "u1", "u1", "u1"],
                        "offsets": [0, 8, 16, 20, 21, 22, 23, 24, 26, 27, 28, 29, 30], "itemsize": 32})
# u-blox gnssId to the RINEX system letter
SYSTEM = {0: "G", 1: "S", 2: "E", 3: "C", 5: "J", 6: "R", 7: "I"}
# (gnssId, sigId) to the RINEX signal (band and attribute), as the interface description lists
SIGNAL = {(0, 0): "1C", (0, 3): "2L", (0, 4): "2S", (0, 6): "5I", (0, 7): "5Q", (1, 0): "1C",
          (2, 0): "1C", (2, 1): "1B", (2, 3): "5I", (2, 4): "5Q", (2, 5): "7I", (2, 6): "7Q",
          (3, 0): "2I", (3, 1): "2I", (3, 2): "7I", (3, 3): "7I", (3, 5): "1P", (3, 6): "1D", (3, 7): "5P", (3, 8): "5D",
          (5, 0): "1C", (5, 1): "1Z", (5, 4): "2S", (5, 5): "2L", (5, 8): "5I", (5, 9): "5Q",
          (6, 0): "1C", (6, 2): "2C", (7, 0): "5A"}


def read_ubx_raw(path: str | Path) -> RawLog:
    """The RAWX observations and the SFRBX navigation data of a UBX log (see the module
    docstring); the broadcast ten-bit GPS week is dated by RAWX's own week."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise InputError("file not found", source=path) from None
    fr = _core.ubx_frames(data)
    starts, lengths = fr["start"].astype(np.int64), fr["length"].astype(np.int64)
    cls, ids = fr["class"], fr["id"]
    rawx = np.flatnonzero((cls == 0x02) & (ids == 0x15))
    sfrbx = np.flatnonzero((cls == 0x02) & (ids == 0x13))
    if not len(rawx):
        raise InputError("a UBX log without RXM-RAWX messages: no raw measurements (enable RXM-RAWX on the receiver)",
                         source=path)
    counts = {"rawx": len(rawx), "sfrbx": len(sfrbx), "bad_checksum": int(fr["bad_checksum"]),
              "truncated": int(fr["truncated"]), "clock_resets": 0, "measurements": 0, "measurements_not_read": 0}
    if counts["bad_checksum"] or counts["truncated"]:
        warn_counted(f"damaged UBX messages skipped ({counts['bad_checksum']} bad checksums, {counts['truncated']} "
                     "cut)", [f"byte {b}" for b in fr["damaged_at"]], source=path)
    rows: dict[str, list[Any]] = {k: [] for k in ("t", "sat", "sig", "pr", "cp", "do", "cno", "lli")}
    not_read: list[str] = []
    short: list[str] = []
    weeks: list[int] = []
    last_lock: dict[tuple[str, str], int] = {}
    for k in rawx:
        p = int(starts[k]) + 6              # the payload, after sync, class, id and length
        n_bytes = int(lengths[k])
        if n_bytes < 16:
            short.append(f"byte {starts[k]}")
            continue
        tow, week, _leap, n, stat = struct.unpack_from("<dHbBB", data, p)
        if n_bytes < 16 + 32 * n:
            short.append(f"byte {starts[k]}")
            continue
        weeks.append(week)
        counts["clock_resets"] += (stat >> 1) & 1
        t = week * WEEK_S + tow
        m = np.frombuffer(data, MEASUREMENT, n, p + 16)
        counts["measurements"] += n
        for r in m:
            g, sig = int(r["gnss"]), int(r["sig"])
            sysl, band = SYSTEM.get(g), SIGNAL.get((g, sig))
            sv = int(r["sv"])
            if sysl == "S":
                sv -= 100
            elif sysl == "J" and sv > 192:
                sv -= 192
            if sysl is None or band is None or not 0 < sv < 100 or (sysl == "R" and sv > 32):
                not_read.append(f"byte {starts[k]}: gnssId {g} svId {int(r['sv'])} sigId {sig}")
                continue
            sat = f"{sysl}{sv:02d}"
            trk = int(r["trk"])
            lock = int(r["lock"])
            # loss of lock where the lock time fell (RINEX LLI bit 0); a half cycle not resolved: bit 1
            lli = (1 if lock < last_lock.get((sat, band), -1) else 0) | (2 if trk & 2 and not trk & 4 else 0)
            last_lock[(sat, band)] = lock
            rows["t"].append(t)
            rows["sat"].append(sat)
            rows["sig"].append(band)
            rows["pr"].append(float(r["pr"]) if trk & 1 else np.nan)
            rows["cp"].append(float(r["cp"]) if trk & 2 else np.nan)
            rows["do"].append(float(r["do"]))
            rows["cno"].append(float(r["cno"]))
            rows["lli"].append(lli)
    if short:
        warn_counted("RXM-RAWX messages shorter than their measurements (skipped)", short, source=path)
    counts["measurements_not_read"] = len(not_read)
    if not_read:
        warn_counted("measurements of a signal landnav does not name (skipped)", not_read, source=path)
    nav = sfrbx_navigation(data, starts[sfrbx], lengths[sfrbx], int(np.median(weeks)) if weeks else 0, str(path),
                           counts)
    obs = observations_from_rows(rows["t"], rows["sat"], ["C" + s for s in rows["sig"]], rows["pr"], rows["do"],
                                 rows["cno"], str(path), phase=rows["cp"], lli=rows["lli"])
    return RawLog(obs, nav, counts)


def sfrbx_navigation(data: bytes, starts: np.ndarray, lengths: np.ndarray, week: int, source: str,
                     counts: dict[str, Any]) -> NavigationData:
    """The navigation data of a log's RXM-SFRBX messages (their frames' starts and payload
    lengths); ``week`` dates GPS's ten-bit broadcast week. What failed or was not decoded is
    added to ``counts``."""
    lnav = LnavCollector(week)
    d1, inav, glo = D1Collector(), InavCollector(), GloCollector()
    other: dict[str, int] = {}
    for at, length in zip(starts.tolist(), lengths.tolist()):
        p = at + 6
        if length < 8:
            continue
        g, sv, _s, freq_id, n_words = struct.unpack_from("<BBBBB", data, p)
        fits = length >= 8 + 4 * n_words
        if g in (0, 3) and n_words == 10 and fits:
            (lnav if g == 0 else d1).add(sv, list(struct.unpack_from("<10I", data, p + 8)))
        elif g == 2 and n_words >= 8 and fits:
            inav.add(sv, _inav_page(struct.unpack_from("<8I", data, p + 8)))
        elif g == 6 and n_words == 4 and fits:      # the string in words 1-3, MSB first
            glo.add(sv, struct.pack(">3I", *struct.unpack_from("<3I", data, p + 8)), freq_id - 7)
        else:
            name = SYSTEM.get(g, str(g))
            other[name] = other.get(name, 0) + 1
    nav, decoded = navigation_of(source, lnav, d1, inav)
    nav, glonass = with_glonass(nav, glo, source)
    counts |= decoded | glonass | {f"navigation_words_not_decoded_{s}": n for s, n in sorted(other.items())}
    return nav


def _inav_page(words: tuple[int, ...]) -> bytes:
    """An I/NAV page as ``gal_inav.word`` takes it (the phone's layout: the even part's 120 bits,
    then the odd part's, 232 bits in 29 bytes) from SFRBX's two 128-bit halves."""
    even = int.from_bytes(struct.pack(">4I", *words[:4]), "big")
    odd = int.from_bytes(struct.pack(">4I", *words[4:8]), "big")
    return (((even >> 8) << 112) | (odd >> 16)).to_bytes(29, "big")


def _frame(msg_id: int, payload: bytes) -> bytes:
    """A UBX-RXM frame: sync, class 0x02, id, length, payload and the 8-bit Fletcher checksum."""
    from pyubx2.ubxhelpers import calc_checksum
    body = bytes([0x02, msg_id]) + struct.pack("<H", len(payload)) + payload
    return b"\xb5\x62" + body + bytes(calc_checksum(body))


def write_ubx_raw(path: str | Path, obs: Observations, eph: Ephemerides, klobuchar: Klobuchar | None = None,
                  leap_s: int = 18) -> None:
    """``obs`` as RXM-RAWX per epoch (pseudorange, carrier phase where ``obs`` has it, Doppler,
    C/N0; the lock time counted from each track's start, which a loss of lock, LLI bit 0, resets)
    and the GPS records of ``eph`` as RXM-SFRBX subframes 1-3 (words as transmitted), each sent
    at the first epoch it is the nearest issue for, with the Klobuchar parameters in a subframe 4
    page 18: a log as a u-blox receiver writes it with RAWX and SFRBX enabled."""
    from landnav.io.gps_lnav import encode, encode_klobuchar
    from landnav.io.table import atomic_write_bytes
    back = {(SYSTEM[g], sig_name): (g, sig) for (g, sig), sig_name in SIGNAL.items()}
    out = bytearray()
    t = obs.time_s
    bounds = np.flatnonzero(np.r_[True, np.diff(t) > 0, True])
    sent: set[int] = set()
    codes = [c for c in obs.values if c[0] == "C"]
    track_start: dict[tuple[str, str], float] = {}
    for a, b in zip(bounds[:-1], bounds[1:]):
        week = int(t[a] // WEEK_S)
        tow = float(t[a] - week * WEEK_S)
        frame_tow = 30.0 * (tow // 30.0)
        if a == 0 and klobuchar is not None:
            out += _sfrbx(1, encode_klobuchar(klobuchar.alpha, klobuchar.beta, leap_s, frame_tow))
        meas = bytearray()
        n = 0
        for r in range(a, b):
            s = str(obs.sat[r])
            if s[0] == "G":
                k = _nearest(eph, s, float(t[a]))
                if k is not None and k not in sent:
                    sent.add(k)
                    rec = {x: float(eph.elements[x][k]) for x in eph.elements} | {"toc_sow_s": float(eph.toc_s[k] % WEEK_S)}
                    for words in encode(rec, frame_tow):
                        out += _sfrbx(int(s[1:]), words)
            for c in codes:
                v = obs.values[c][r]
                if not np.isfinite(v) or (s[0], c[1:]) not in back:
                    continue
                g, sig = back[(s[0], c[1:])]
                sv = int(s[1:]) + (100 if s[0] == "S" else 192 if s[0] == "J" else 0)
                dop = obs.values.get("D" + c[1:])
                cno = obs.values.get("S" + c[1:])
                d = float(dop[r]) if dop is not None and np.isfinite(dop[r]) else 0.0
                q = int(round(float(cno[r]))) if cno is not None and np.isfinite(cno[r]) else 0
                cp_all, lli = obs.values.get("L" + c[1:]), obs.lli.get("L" + c[1:])
                cp = float(cp_all[r]) if cp_all is not None and np.isfinite(cp_all[r]) else 0.0
                key = (s, c)
                if key not in track_start or (lli is not None and lli[r] & 1):
                    track_start[key] = float(t[a])
                lock = min(65535, int(round((float(t[a]) - track_start[key]) * 1000.0)))
                trk = 1 | (6 if cp else 0)          # pseudorange valid; carrier valid, half cycle resolved
                meas += struct.pack("<ddfBBBBHBBBBBx", float(v), cp, d, g, sv, sig, 0, lock, q, 5, 15, 5, trk)
                n += 1
        out += _frame(0x15, struct.pack("<dHbBBB2x", tow, week, leap_s, n, 1, 1) + bytes(meas))
    atomic_write_bytes(Path(path), bytes(out))


def _nearest(eph: Ephemerides, sat: str, t_s: float) -> int | None:
    """The record of ``sat`` whose toe is nearest ``t_s`` (the issue a satellite is sending)."""
    k = np.flatnonzero(eph.sat == sat)
    return int(k[np.argmin(np.abs(eph.toe_s[k] - t_s))]) if len(k) else None


def _sfrbx(sv: int, words: list[int]) -> bytes:
    return _frame(0x13, struct.pack("<BBBBBBBx10I", 0, sv, 0, 0, 10, 0, 2, *words))
