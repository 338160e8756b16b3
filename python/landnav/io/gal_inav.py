"""Galileo I/NAV pages (Galileo OS SIS ICD 2.0, 4.3.2 and 4.3.5): the ephemeris, clock, group
delays and health of word types 1-5, from a nominal page as Android hands it over in 29 bytes:
the even page part (114 bits) and its 6 tail bits, then the odd part's 112 bits (its last 2
bits and tail left out).

Each page's CRC-24Q (over the even part and the odd part's first 82 bits) is checked; a page
that fails is not used (counted). An ephemeris is kept where words 1-4 of one issue of
navigation data (IODnav) and a word 5 arrived. Times are GST: its week 0 is GPS week 1024, its
seconds those of GPS time (the few ns between them are not modelled).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from landnav.ephemeris import Ephemerides, NavigationData
from landnav.gpstime import WEEK_S

SC = np.pi
GST_WEEK0_GPS_WEEK = 1024
PAGE_BITS = 228
CRC24Q = 0x1864CFB


def _crc_byte(b: int) -> int:
    crc = b << 16
    for _ in range(8):
        crc = ((crc << 1) ^ CRC24Q) & 0xFFFFFF if crc & 0x800000 else (crc << 1) & 0xFFFFFF
    return crc


_CRC_TABLE = tuple(_crc_byte(b) for b in range(256))


def _crc24q(bits: int, n: int) -> int:
    """CRC-24Q (initial value 0, MSB first) of the n-bit number ``bits``, a byte at a time: the
    leading zero bits that pad n to whole bytes leave a CRC of initial value 0 unchanged."""
    crc = 0
    for b in bits.to_bytes((n + 7) // 8, "big"):
        crc = ((crc << 8) & 0xFFFFFF) ^ _CRC_TABLE[(crc >> 16) ^ b]
    return crc


def word(page: bytes) -> int | None:
    """The 128-bit data word of a nominal page (the even part's 112 bits, the odd part's 16), or
    None if its CRC fails or it is an alert page."""
    bits = int.from_bytes(page[:29], "big")                 # 232 bits
    even = bits >> (232 - 114)                               # even/odd, page type, 112 data bits
    odd = (bits >> (232 - 120 - 106)) & ((1 << 106) - 1)     # after the even part's tail: to the CRC's end
    if (even >> 113) & 1 or (even >> 112) & 1 or not (odd >> 105) & 1 or (odd >> 104) & 1:
        return None                                          # not even then odd, or an alert page
    covered = (even << 82) | (odd >> 24)                     # 114 + 82 bits
    if _crc24q(covered, 196) != odd & 0xFFFFFF:
        return None
    return ((even & ((1 << 112) - 1)) << 16) | ((odd >> 88) & 0xFFFF)


def _u(w: int, start: int, n: int) -> int:
    return (w >> (128 - start - n)) & ((1 << n) - 1)


def _s(w: int, start: int, n: int) -> int:
    v = _u(w, start, n)
    return v - (1 << n) if v >> (n - 1) else v


def decode(w: int) -> dict[str, Any]:
    t = _u(w, 0, 6)
    f: dict[str, Any] = {"type": t}
    if t == 1:
        f |= {"iodnav": _u(w, 6, 10), "toe": _u(w, 16, 14) * 60.0, "m0": _s(w, 30, 32) * 2.0 ** -31 * SC,
              "e": _u(w, 62, 32) * 2.0 ** -33, "sqrt_a": _u(w, 94, 32) * 2.0 ** -19}
    elif t == 2:
        f |= {"iodnav": _u(w, 6, 10), "omega0": _s(w, 16, 32) * 2.0 ** -31 * SC, "i0": _s(w, 48, 32) * 2.0 ** -31 * SC,
              "omega": _s(w, 80, 32) * 2.0 ** -31 * SC, "idot": _s(w, 112, 14) * 2.0 ** -43 * SC}
    elif t == 3:
        f |= {"iodnav": _u(w, 6, 10), "omega_dot": _s(w, 16, 24) * 2.0 ** -43 * SC,
              "delta_n": _s(w, 40, 16) * 2.0 ** -43 * SC, "cuc": _s(w, 56, 16) * 2.0 ** -29,
              "cus": _s(w, 72, 16) * 2.0 ** -29, "crc": _s(w, 88, 16) * 2.0 ** -5, "crs": _s(w, 104, 16) * 2.0 ** -5,
              "sisa": _u(w, 120, 8)}
    elif t == 4:
        f |= {"iodnav": _u(w, 6, 10), "svid": _u(w, 16, 6), "cic": _s(w, 22, 16) * 2.0 ** -29,
              "cis": _s(w, 38, 16) * 2.0 ** -29, "toc": _u(w, 54, 14) * 60.0, "af0": _s(w, 68, 31) * 2.0 ** -34,
              "af1": _s(w, 99, 21) * 2.0 ** -46, "af2": _s(w, 120, 6) * 2.0 ** -59}
    elif t == 5:
        f |= {"bgd_e5a": _s(w, 47, 10) * 2.0 ** -32, "bgd_e5b": _s(w, 57, 10) * 2.0 ** -32,
              "e5b_hs": _u(w, 67, 2), "e1b_hs": _u(w, 69, 2), "e5b_dvs": _u(w, 71, 1), "e1b_dvs": _u(w, 72, 1),
              "wn": _u(w, 73, 12), "tow": float(_u(w, 85, 20))}
    return f


def sisa_m(index: int) -> float:
    """The signal-in-space accuracy of a SISA index (ICD table 89); NaN for no accuracy prediction."""
    if index < 50:
        return index * 0.01
    if index < 75:
        return 0.5 + (index - 50) * 0.02
    if index < 100:
        return 1.0 + (index - 75) * 0.04
    if index < 126:
        return 2.0 + (index - 100) * 0.16
    return float("nan")


@dataclass
class InavCollector:
    records: list[dict[str, Any]] = field(default_factory=list)
    bad_crc: int = 0
    _words: dict[tuple[int, int], dict[str, Any]] = field(default_factory=dict)
    _seen: set[tuple[Any, ...]] = field(default_factory=set)

    def add(self, prn: int, page: bytes) -> None:
        w = word(page)
        if w is None:
            self.bad_crc += 1
            return
        f = decode(w)
        t = int(f["type"])
        if t not in (1, 2, 3, 4, 5):
            return
        self._words[(prn, t)] = f
        got = [self._words.get((prn, k)) for k in (1, 2, 3, 4, 5)]
        if any(g is None for g in got):
            return
        w1, w2, w3, w4, w5 = got
        assert w1 is not None and w2 is not None and w3 is not None and w4 is not None and w5 is not None
        if not w1["iodnav"] == w2["iodnav"] == w3["iodnav"] == w4["iodnav"]:
            return
        week = int(w5["wn"]) + GST_WEEK0_GPS_WEEK
        toe_week = week + int(round((w5["tow"] - w1["toe"]) / WEEK_S))
        toc_week = week + int(round((w5["tow"] - w4["toc"]) / WEEK_S))
        key = (prn, toe_week, w1["toe"], w1["iodnav"])
        if key in self._seen:
            return
        self._seen.add(key)
        health = (w5["e5b_hs"] << 7) | (w5["e5b_dvs"] << 6) | (w5["e1b_hs"] << 1) | w5["e1b_dvs"]
        self.records.append({
            "sat": f"E{prn:02d}", "toe_s": toe_week * WEEK_S + w1["toe"], "toc_s": toc_week * WEEK_S + w4["toc"],
            "toe_sow_s": w1["toe"], "week": float(toe_week), "iode": float(w1["iodnav"]), "iodc": np.nan,
            "accuracy_m": sisa_m(int(w3["sisa"])), "health": float(health), "tgd_s": w5["bgd_e5b"],
            "tgd2_s": w5["bgd_e5a"], "transmit_sow_s": w5["tow"],
            **{k: float(w1[k]) for k in ("m0", "e", "sqrt_a")},
            **{k: float(w2[k]) for k in ("omega0", "i0", "omega", "idot")},
            **{k: float(w3[k]) for k in ("omega_dot", "delta_n", "cuc", "cus", "crc", "crs")},
            **{k: float(w4[k]) for k in ("cic", "cis", "af0", "af1", "af2")}})

    def navigation(self, source: str) -> NavigationData:
        eph = Ephemerides.from_records(self.records, source)
        return NavigationData(eph, {}, None, {})
