"""GLONASS FDMA navigation strings (ICD GLONASS 5.1, 4.4-4.5): the immediate data of strings 1-4
as a broadcast ephemeris, dated by string 4's day (NT) and string 5's four-year interval (N4).

A string is 85 bits, bit 85 (an idle 0) first, as the phone's .nex and u-blox's SFRBX hand
them over (11 bytes, MSB first; three padding bits last). Its last 8 bits are a Hamming code:
a string whose check fails is counted and not used (no single-bit correction: a corrected
string is still a guess). Strings 1-4 make a record where they follow each other in the log;
the time of ephemeris tb (Moscow time, 15-minute units) becomes GPS time on the date of NT and
N4 with that date's leap seconds. Numbers are sign and magnitude; km become m."""

from __future__ import annotations

import datetime as dt
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from landnav.ephemeris import GlonassEphemerides
from landnav.gpstime import gps_seconds, leap_seconds_on

MOSCOW_S = 10800.0                 # UTC(SU) + 3 h
P2_11, P2_20, P2_30, P2_40 = 2.0 ** -11, 2.0 ** -20, 2.0 ** -30, 2.0 ** -40


# the data bits each check bit beta_1..beta_7 covers (ICD 4.7, table 4.13): bit positions k of
# b_k whose Hamming index (its position among 9..85 counted with the check positions) has bit j set
_DATA = list(range(9, 86))
_INDEX = [i for i in range(1, 86) if i & (i - 1)][:len(_DATA)]      # 3, 5, 6, 7, 9, ...: not a power of two
_CHECKS = [sum(1 << (b - 1) for b, i in zip(_DATA, _INDEX) if (i >> j) & 1) for j in range(7)]


def hamming_ok(s: int) -> bool:
    """Whether the 85-bit string ``s`` passes its Hamming check: each of the seven checksums is
    zero and the parity of the whole string even."""
    for j, mask in enumerate(_CHECKS):
        if ((s & mask).bit_count() + ((s >> j) & 1)) & 1:
            return False
    return (s.bit_count() & 1) == 0


def _u(s: int, hi: int, n: int) -> int:
    """The n bits of ``s`` whose most significant is bit number ``hi`` (1-85)."""
    return (s >> (hi - n)) & ((1 << n) - 1)


def _sm(s: int, hi: int, n: int) -> int:
    """A sign-and-magnitude field."""
    v = _u(s, hi, n)
    return -(v & ((1 << (n - 1)) - 1)) if v >> (n - 1) else v


def string_bits(raw: bytes) -> int:
    """The 85-bit string of 11 bytes (MSB first)."""
    return int.from_bytes(raw[:11], "big") >> 3


def decode(s: int) -> dict[str, Any]:
    """The fields of string 1-5 (others: only their number)."""
    m = _u(s, 84, 4)
    f: dict[str, Any] = {"m": m}
    if m in (1, 2, 3):
        f |= {"vel": _sm(s, 64, 24) * P2_20 * 1e3, "acc": _sm(s, 40, 5) * P2_30 * 1e3, "pos": _sm(s, 35, 27) * P2_11 * 1e3}
    if m == 1:
        f |= {"tk_s": _u(s, 76, 5) * 3600 + _u(s, 71, 6) * 60 + _u(s, 65, 1) * 30}
    elif m == 2:
        f |= {"bn": _u(s, 80, 3), "tb": _u(s, 76, 7)}
    elif m == 3:
        f |= {"gamma_n": _sm(s, 79, 11) * P2_40, "ln": _u(s, 65, 1)}
    elif m == 4:
        f |= {"tau_n_s": _sm(s, 80, 22) * P2_30, "nt": _u(s, 26, 11), "slot": _u(s, 15, 5)}
    elif m == 5:
        f |= {"n4": _u(s, 36, 5)}
    return f


@dataclass
class GloCollector:
    """Strings in, ephemerides out: strings 1-4 in a row from one satellite make a record once
    a string 5 has given the four-year interval."""

    bad_hamming: int = 0
    records: list[dict[str, Any]] = field(default_factory=list)
    _frame: dict[int, dict[int, dict[str, Any]]] = field(default_factory=dict)
    _n4: int | None = None
    _pending: list[tuple[int, dict[int, dict[str, Any]], int | None]] = field(default_factory=list)
    _seen: set[tuple[Any, ...]] = field(default_factory=set)

    def add(self, slot: int, raw: bytes, channel: int | None = None) -> None:
        s = string_bits(raw)
        if not hamming_ok(s):
            self.bad_hamming += 1
            return
        f = decode(s)
        m = f["m"]
        if m == 5:
            self._n4 = f["n4"]
            pending, self._pending = self._pending, []
            for args in pending:
                self._record(*args)
            return
        if not 1 <= m <= 4:
            return
        frame = self._frame.setdefault(slot, {})
        if m == 1:
            frame.clear()
        elif m - 1 not in frame:          # not right after the string before it: a frame broken
            frame.clear()
            return
        frame[m] = f
        if m == 4:
            done = dict(frame)
            frame.clear()
            if self._n4 is None:
                self._pending.append((slot, done, channel))
            else:
                self._record(slot, done, channel)

    def _record(self, slot: int, f: dict[int, dict[str, Any]], channel: int | None) -> None:
        if not 1 <= slot <= 24 or self._n4 is None or not 1 <= f[4]["nt"] <= 1461:
            return
        day = dt.date(1996 + 4 * (self._n4 - 1), 1, 1) + dt.timedelta(days=f[4]["nt"] - 1)
        utc = dt.datetime.combine(day, dt.time(), dt.timezone.utc) + dt.timedelta(seconds=f[2]["tb"] * 900.0 - MOSCOW_S)
        toe = gps_seconds(utc) + leap_seconds_on(utc.date())
        key = (slot, toe)
        if key in self._seen:
            return
        self._seen.add(key)
        self.records.append({"sat": f"R{slot:02d}", "toe_s": toe, "pos_m": [f[k]["pos"] for k in (1, 2, 3)],
                             "vel_m_s": [f[k]["vel"] for k in (1, 2, 3)], "acc_m_s2": [f[k]["acc"] for k in (1, 2, 3)],
                             "tau_n_s": f[4]["tau_n_s"], "gamma_n": f[3]["gamma_n"],
                             "channel": -99 if channel is None else channel,
                             "health": float((f[2]["bn"] >> 2) & 1 or f[3]["ln"])})

    def ephemerides(self, source: str, channels: dict[str, int] | None = None) -> GlonassEphemerides:
        """The records (by satellite, time), each record's channel from ``channels`` (by
        satellite) where the strings did not carry one; records of no known channel left out."""
        recs = sorted(self.records, key=lambda r: (r["sat"], r["toe_s"]))
        for r in recs:
            if r["channel"] == -99 and channels and r["sat"] in channels:
                r["channel"] = channels[r["sat"]]
        recs = [r for r in recs if r["channel"] != -99]
        if not recs:
            return GlonassEphemerides.empty(source)
        col = {k: np.array([r[k] for r in recs], dtype=float) for k in
               ("toe_s", "pos_m", "vel_m_s", "acc_m_s2", "tau_n_s", "gamma_n", "health")}
        return GlonassEphemerides(np.array([r["sat"] for r in recs]), col["toe_s"], col["pos_m"], col["vel_m_s"],
                                  col["acc_m_s2"], col["tau_n_s"], col["gamma_n"],
                                  np.array([r["channel"] for r in recs], dtype=int), col["health"], source)
