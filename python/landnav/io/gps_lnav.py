"""GPS L1 C/A navigation message subframes (IS-GPS-200, 20.3.2-20.3.3): the ephemeris and clock of
subframes 1-3 and the ionosphere (Klobuchar) and leap-second words of subframe 4 page 18, as a
receiver hands them over: ten 30-bit words, each in the low 30 bits of a 32-bit word (Android's
GnssNavigationMessage and the phone's .nex; u-blox RXM-SFRBX is the same).

Each word's parity (table 20-XIV) is checked with the previous word's last two bits; a subframe
with a failed parity is not used (counted), nor one with a word the receiver marked as not
received (counted apart). An ephemeris is kept where subframes 1, 2 and 3 of one satellite
agree on their issue (IODC's low byte = IODE of 2 = IODE of 3).

The week of subframe 1 is ten bits (it rolls over every 1024 weeks); it is resolved to the most
the week with those bits nearest ``pivot_week`` (within 512 weeks, about ten years), the pivot
being the week of a date the caller knows (a log's own time, or today).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from landnav.ephemeris import Ephemerides, Klobuchar, NavigationData

PREAMBLE = 0x8B
SC = np.pi          # semicircles to radians, as IS-GPS-200 defines pi for this
# URA index to the accuracy in metres (IS-GPS-200 20.3.3.3.1.3: the upper bound of each range)
URA_M = (2.4, 3.4, 4.85, 6.85, 9.65, 13.65, 24.0, 48.0, 96.0, 192.0, 384.0, 768.0, 1536.0, 3072.0, 6144.0, np.nan)

# which data bits d1..d24 (1-based) enter parity bits D25..D30 (table 20-XIV), and whether D29* or D30*
_PARITY = ((29, (1, 2, 3, 5, 6, 10, 11, 12, 13, 14, 17, 18, 20, 23)),
           (30, (2, 3, 4, 6, 7, 11, 12, 13, 14, 15, 18, 19, 21, 24)),
           (29, (1, 3, 4, 5, 7, 8, 12, 13, 14, 15, 16, 19, 20, 22)),
           (30, (2, 4, 5, 6, 8, 9, 13, 14, 15, 16, 17, 20, 21, 23)),
           (30, (1, 3, 5, 6, 7, 9, 10, 14, 15, 16, 17, 18, 21, 22, 24)),
           (29, (3, 5, 6, 8, 9, 10, 11, 13, 15, 19, 22, 23, 24)))
_MASKS = tuple((star, sum(1 << (24 - b) for b in bits)) for star, bits in _PARITY)


def _parity(d: int, d29: int, d30: int) -> int:
    p = 0
    for star, mask in _MASKS:
        p = (p << 1) | ((d30 if star == 30 else d29) ^ ((d & mask).bit_count() & 1))
    return p


def data_bits(words: list[int]) -> int | None:
    """The 240 data bits of a subframe (ten 30-bit words, word 1 first) as one integer; None if
    a word's parity fails. Receivers hand words over in one of two ways, both accepted: as
    transmitted (data bits inverted where the previous word's D30 was 1: undone here), or with
    that inversion already undone on the whole word, parity bits included (Android phones)."""
    for removed in (False, True):
        d29, d30 = 0, 0          # word 10 of the subframe before ends in 00 by design
        out = 0
        for w in words:
            w &= 0x3FFFFFFF
            if removed and d30:
                w ^= 0x3FFFFFFF          # back to the transmitted word
            d = (w >> 6) ^ 0xFFFFFF if d30 else w >> 6
            if _parity(d, d29, d30) != (w & 0x3F):
                break
            out = (out << 24) | d
            d29, d30 = (w >> 1) & 1, w & 1
        else:
            return out
    return None


def _u(bits: int, start: int, n: int) -> int:
    """Bits ``start`` .. ``start + n - 1`` (0-based from the first data bit of word 1)."""
    return (bits >> (240 - start - n)) & ((1 << n) - 1)


def _s(bits: int, start: int, n: int) -> int:
    v = _u(bits, start, n)
    return v - (1 << n) if v >> (n - 1) else v


def subframe_id(bits: int) -> int:
    return _u(bits, 43, 3)


def tow_s(bits: int) -> float:
    """The HOW's time of week (s) of the start of the next subframe."""
    return _u(bits, 24, 17) * 6.0


def decode(bits: int) -> dict[str, Any]:
    """The fields of one subframe (1, 2, 3, or 4 page 18) in SI units and radians, with
    ``"id"`` and ``"tow_s"`` (the subframe's own start); a subframe 4/5 of another page gives
    only these two and ``"page_sv"``."""
    sid = subframe_id(bits)
    f: dict[str, Any] = {"id": sid, "tow_s": tow_s(bits) - 6.0}
    if sid == 1:
        f |= {"week10": _u(bits, 48, 10), "ura": _u(bits, 60, 4), "health": _u(bits, 64, 6),
              "iodc": (_u(bits, 70, 2) << 8) | _u(bits, 168, 8), "tgd_s": _s(bits, 160, 8) * 2.0 ** -31,
              "toc_sow_s": _u(bits, 176, 16) * 16.0, "af2": _s(bits, 192, 8) * 2.0 ** -55,
              "af1": _s(bits, 200, 16) * 2.0 ** -43, "af0": _s(bits, 216, 22) * 2.0 ** -31}
    elif sid == 2:
        f |= {"iode": _u(bits, 48, 8), "crs": _s(bits, 56, 16) * 2.0 ** -5,
              "delta_n": _s(bits, 72, 16) * 2.0 ** -43 * SC, "m0": _s(bits, 88, 32) * 2.0 ** -31 * SC,
              "cuc": _s(bits, 120, 16) * 2.0 ** -29, "e": _u(bits, 136, 32) * 2.0 ** -33,
              "cus": _s(bits, 168, 16) * 2.0 ** -29, "sqrt_a": _u(bits, 184, 32) * 2.0 ** -19,
              "toe_sow_s": _u(bits, 216, 16) * 16.0, "fit": _u(bits, 232, 1)}
    elif sid == 3:
        f |= {"cic": _s(bits, 48, 16) * 2.0 ** -29, "omega0": _s(bits, 64, 32) * 2.0 ** -31 * SC,
              "cis": _s(bits, 96, 16) * 2.0 ** -29, "i0": _s(bits, 112, 32) * 2.0 ** -31 * SC,
              "crc": _s(bits, 144, 16) * 2.0 ** -5, "omega": _s(bits, 160, 32) * 2.0 ** -31 * SC,
              "omega_dot": _s(bits, 192, 24) * 2.0 ** -43 * SC, "iode": _u(bits, 216, 8),
              "idot": _s(bits, 224, 14) * 2.0 ** -43 * SC}
    elif sid in (4, 5):
        f["page_sv"] = _u(bits, 50, 6)
        if sid == 4 and f["page_sv"] == 56:          # page 18: ionosphere and UTC
            f |= {"alpha": (_s(bits, 56, 8) * 2.0 ** -30, _s(bits, 64, 8) * 2.0 ** -27,
                            _s(bits, 72, 8) * 2.0 ** -24, _s(bits, 80, 8) * 2.0 ** -24),
                  "beta": (_s(bits, 88, 8) * 2.0 ** 11, _s(bits, 96, 8) * 2.0 ** 14,
                           _s(bits, 104, 8) * 2.0 ** 16, _s(bits, 112, 8) * 2.0 ** 16),
                  "delta_t_ls": _s(bits, 192, 8)}
    return f


def resolve_week(week10: int, pivot_week: int) -> int:
    """The full GPS week with these ten bits nearest ``pivot_week`` (within 512 weeks)."""
    return int(pivot_week + ((week10 - pivot_week + 512) % 1024) - 512)


# what a phone's chipset puts in a word it did not receive ("bad code"): such a subframe is
# incomplete, not damaged (a quarter of the BeiDou subframes of the city drive's .nex)
UNRECEIVED_WORD = 0x4BADC0DE


def unreceived(words: list[int]) -> bool:
    """Whether a subframe's words include one the receiver marked as not received."""
    return any(w & 0xFFFFFFFF == UNRECEIVED_WORD for w in words)


@dataclass
class LnavCollector:
    """Subframes of many satellites in, ephemerides out: keeps each satellite's latest subframes
    1-3 and emits a record when all three share an issue."""

    pivot_week: int
    records: list[dict[str, Any]] = field(default_factory=list)
    klobuchar: tuple[tuple[float, float, float, float], tuple[float, float, float, float]] | None = None
    leap_seconds: int | None = None
    bad_parity: int = 0
    unreceived: int = 0
    _last: dict[tuple[int, int], dict[str, Any]] = field(default_factory=dict)
    _seen: set[tuple[Any, ...]] = field(default_factory=set)

    def navigation(self, source: str) -> NavigationData:
        """The ephemerides collected (in satellite, toe order), the Klobuchar parameters and
        leap seconds of subframe 4 page 18 where one came."""
        eph = Ephemerides.from_records(self.records, source)
        klob = {"GPS": Klobuchar(*self.klobuchar)} if self.klobuchar is not None else {}
        return NavigationData(eph, klob, self.leap_seconds, {})

    def add(self, prn: int, words: list[int]) -> None:
        if unreceived(words):
            self.unreceived += 1
            return
        bits = data_bits(words)
        if bits is None or _u(bits, 0, 8) != PREAMBLE:
            self.bad_parity += 1
            return
        f = decode(bits)
        sid = int(f["id"])
        if sid == 4 and "alpha" in f:
            self.klobuchar = (f["alpha"], f["beta"])
            self.leap_seconds = int(f["delta_t_ls"])
        if sid not in (1, 2, 3):
            return
        self._last[(prn, sid)] = f
        parts = [self._last.get((prn, k)) for k in (1, 2, 3)]
        if any(p is None for p in parts):
            return
        s1, s2, s3 = parts
        assert s1 is not None and s2 is not None and s3 is not None
        if not (int(s1["iodc"]) & 0xFF) == int(s2["iode"]) == int(s3["iode"]):
            return
        week = resolve_week(int(s1["week10"]), self.pivot_week)
        # toe may lie in the next week of the week number (a record issued near its end)
        toe_week = week + int(round((s1["tow_s"] - s2["toe_sow_s"]) / 604800.0))
        key = (prn, toe_week, s2["toe_sow_s"], s2["iode"])
        if key in self._seen:
            return
        self._seen.add(key)
        toc_week = week + int(round((s1["tow_s"] - s1["toc_sow_s"]) / 604800.0))
        self.records.append({
            "sat": f"G{prn:02d}", "toe_s": toe_week * 604800.0 + s2["toe_sow_s"],
            "toc_s": toc_week * 604800.0 + s1["toc_sow_s"], "week": float(toe_week),
            "accuracy_m": URA_M[int(s1["ura"])], "transmit_sow_s": s1["tow_s"], "tgd2_s": np.nan,
            **{k: float(s1[k]) for k in ("af0", "af1", "af2", "health", "tgd_s", "iodc")},
            **{k: float(s2[k]) for k in ("iode", "crs", "delta_n", "m0", "cuc", "e", "cus", "sqrt_a", "toe_sow_s")},
            **{k: float(s3[k]) for k in ("cic", "omega0", "cis", "i0", "crc", "omega", "omega_dot", "idot")}})


# the fields of subframes 1-3 by (start, bits, scale, signed) as decode reads them; split fields
# (M0, e, sqrt A, omega0, i0, omega) are single 32-bit fields in the 24-bit packed layout
_LAYOUT = {
    1: {"week10": (48, 10, 1.0, False), "ura": (60, 4, 1.0, False), "health": (64, 6, 1.0, False),
        "iodc_msb": (70, 2, 1.0, False), "tgd_s": (160, 8, 2.0 ** -31, True), "iodc_lsb": (168, 8, 1.0, False),
        "toc_sow_s": (176, 16, 16.0, False), "af2": (192, 8, 2.0 ** -55, True), "af1": (200, 16, 2.0 ** -43, True),
        "af0": (216, 22, 2.0 ** -31, True)},
    2: {"iode": (48, 8, 1.0, False), "crs": (56, 16, 2.0 ** -5, True), "delta_n": (72, 16, 2.0 ** -43 * SC, True),
        "m0": (88, 32, 2.0 ** -31 * SC, True), "cuc": (120, 16, 2.0 ** -29, True), "e": (136, 32, 2.0 ** -33, False),
        "cus": (168, 16, 2.0 ** -29, True), "sqrt_a": (184, 32, 2.0 ** -19, False), "toe_sow_s": (216, 16, 16.0, False)},
    3: {"cic": (48, 16, 2.0 ** -29, True), "omega0": (64, 32, 2.0 ** -31 * SC, True), "cis": (96, 16, 2.0 ** -29, True),
        "i0": (112, 32, 2.0 ** -31 * SC, True), "crc": (144, 16, 2.0 ** -5, True), "omega": (160, 32, 2.0 ** -31 * SC, True),
        "omega_dot": (192, 24, 2.0 ** -43 * SC, True), "iode": (216, 8, 1.0, False),
        "idot": (224, 14, 2.0 ** -43 * SC, True)}}


def _put(bits: int, start: int, n: int, value: int) -> int:
    mask = (1 << n) - 1
    return bits | ((value & mask) << (240 - start - n))


def _words(bits: int) -> list[int]:
    """Ten transmitted 30-bit words (each in the low 30 bits of a 32-bit word) of 240 data
    bits, with their parity and the D30* inversion, and the last word's t bits solved so that
    it ends in 00 as the ICD requires."""
    out, d29, d30 = [], 0, 0
    for k in range(10):
        d = (bits >> (24 * (9 - k))) & 0xFFFFFF
        if k in (1, 9):          # the HOW and word 10: bits 23-24 are chosen for D29 = D30 = 0
            for t in range(4):
                dd = (d & ~0x3) | t
                if _parity(dd, d29, d30) & 0x3 == 0:
                    d = dd
                    break
        p = _parity(d, d29, d30)
        w = ((d ^ 0xFFFFFF if d30 else d) << 6) | p
        out.append(w)
        d29, d30 = (p >> 1) & 1, p & 1
    return out


def field_mask(sid: int) -> int:
    """The data bits of subframe ``sid`` that :func:`encode` sets from a record (preamble,
    subframe ID and the fields; not the TLM message, the HOW's time, reserved bits or t bits)."""
    m = _put(_put(0, 0, 8, 0xFF), 43, 3, 7)
    for start, n, _scale, _signed in _LAYOUT[sid].values():
        m = _put(m, start, n, (1 << n) - 1)
    return m


def encode(record: dict[str, float], tow_s: float) -> list[list[int]]:
    """Subframes 1, 2 and 3 of an ephemeris record (``Ephemerides`` field names, toe and toc as
    seconds of the GPS week; ``week`` the full GPS week) sent from ``tow_s`` (a multiple of
    30 s: the frame's start), as ten transmitted words each. The inverse of :func:`decode` to
    the broadcast resolution (tested)."""
    ura = int(np.searchsorted(np.asarray(URA_M[:15]), float(record.get("accuracy_m", 2.4)) - 1e-9))
    values = dict(record) | {"week10": int(record["week"]) % 1024, "ura": min(ura, 15),
                             "iodc_msb": int(record["iodc"]) >> 8, "iodc_lsb": int(record["iodc"]) & 0xFF,
                             "toc_sow_s": record["toc_sow_s"]}
    frames = []
    for sid in (1, 2, 3):
        bits = _put(0, 0, 8, PREAMBLE)
        how_tow = int(round((tow_s + 6.0 * sid) / 6.0))
        bits = _put(bits, 24, 17, how_tow)
        bits = _put(bits, 43, 3, sid)
        for name, (start, n, scale, _signed) in _LAYOUT[sid].items():
            bits = _put(bits, start, n, int(round(float(values[name]) / scale)))
        frames.append(_words(bits))
    return frames


def encode_klobuchar(alpha: tuple[float, ...], beta: tuple[float, ...], leap_s: int, tow_s: float) -> list[int]:
    """Subframe 4 page 18 (SV ID 56): the Klobuchar parameters and the leap seconds."""
    bits = _put(0, 0, 8, PREAMBLE)
    bits = _put(bits, 24, 17, int(round((tow_s + 24.0) / 6.0)))
    bits = _put(bits, 43, 3, 4)
    bits = _put(bits, 48, 2, 1)
    bits = _put(bits, 50, 6, 56)
    for k, (scale, start) in enumerate(((2.0 ** -30, 56), (2.0 ** -27, 64), (2.0 ** -24, 72), (2.0 ** -24, 80))):
        bits = _put(bits, start, 8, int(round(alpha[k] / scale)))
    for k, (scale, start) in enumerate(((2.0 ** 11, 88), (2.0 ** 14, 96), (2.0 ** 16, 104), (2.0 ** 16, 112))):
        bits = _put(bits, start, 8, int(round(beta[k] / scale)))
    bits = _put(bits, 192, 8, leap_s)
    return _words(bits)
