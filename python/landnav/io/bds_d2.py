"""BeiDou D2 navigation message (BeiDou B1I ICD 3.0, 5.3): the ephemeris and clock of a GEO
satellite (PRN 1-5, 59-63) from pages 1 and 3-10 of its subframe 1, each a 300-bit subframe
coded as D1's (``bds_words``). D2 runs at 500 bit/s and spreads the ephemeris over ten
pages sent 3 s apart, so a field may begin on one page and end on the next; the page number is
4 bits after the seconds of week, which moves every field 4 bits on from where D1 has it.

A record is kept where pages 1 and 3-10 of one cycle arrived (their seconds of week 6 s, then
3 s, apart) and their reference times agree (toc = toe, as the ICD sends them). Page 2 (the
ionosphere's grid of D2, not Klobuchar's) and subframes 2-5 (integrity and almanac) are not
used. Bit positions below count from 0 at the subframe's first bit, parity bits in place.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from landnav.io.bds_words import PREAMBLE, SC, record
from landnav.io.bds_words import field_s as _s
from landnav.io.bds_words import field_u as _u

PAGES = (1, 3, 4, 5, 6, 7, 8, 9, 10)


def page_of(bits: int) -> tuple[int, int, float]:
    """(subframe id, page number, seconds of week) of a D2 subframe."""
    return _u(bits, (15, 3)), _u(bits, (42, 4)), float(_u(bits, (18, 8), (30, 12)))


def _merge(hi: int, lo: int, n: int) -> int:
    """A signed field whose upper part ``hi`` (signed) came on one page, ``lo`` (n bits) on the next."""
    return hi * (1 << n) + lo


def decode(pages: dict[int, int]) -> dict[str, Any]:
    """The ephemeris fields (SI units, radians) of pages 1 and 3-10 (``{page: bits}``)."""
    p1, p3, p4, p5, p6, p7, p8, p9, p10 = (pages[k] for k in PAGES)
    return {
        "sow": float(_u(p1, (18, 8), (30, 12))),
        "health": _u(p1, (46, 1)), "aodc": _u(p1, (47, 5)), "urai": _u(p1, (60, 4)), "week": _u(p1, (64, 13)),
        "toc": _u(p1, (77, 5), (90, 12)) * 8.0, "tgd1": _s(p1, (102, 10)) * 1e-10, "tgd2": _s(p1, (120, 10)) * 1e-10,
        "af0": _s(p3, (100, 12), (120, 12)) * 2.0 ** -33,
        "af1": _merge(_s(p3, (132, 4)), _u(p4, (46, 6), (60, 12)), 18) * 2.0 ** -50,
        "af2": _s(p4, (72, 10), (90, 1)) * 2.0 ** -66, "aode": _u(p4, (91, 5)),
        "delta_n": _s(p4, (96, 16)) * 2.0 ** -43 * SC,
        "cuc": _merge(_s(p4, (120, 14)), _u(p5, (46, 4)), 4) * 2.0 ** -31,
        "m0": _s(p5, (50, 2), (60, 22), (90, 8)) * 2.0 ** -31 * SC,
        "cus": _s(p5, (98, 14), (120, 4)) * 2.0 ** -31,
        "e": _merge(_s(p5, (124, 10)), _u(p6, (46, 6), (60, 16)), 22) * 2.0 ** -33,
        "sqrt_a": _u(p6, (76, 6), (90, 22), (120, 4)) * 2.0 ** -19,
        "cic": _merge(_s(p6, (124, 10)), _u(p7, (46, 6), (60, 2)), 8) * 2.0 ** -31,
        "cis": _s(p7, (62, 18)) * 2.0 ** -31, "toe": _u(p7, (80, 2), (90, 15)) * 8.0,
        "i0": _merge(_s(p7, (105, 7), (120, 14)), _u(p8, (46, 6), (60, 5)), 11) * 2.0 ** -31 * SC,
        "crc": _s(p8, (65, 17), (90, 1)) * 2.0 ** -6, "crs": _s(p8, (91, 18)) * 2.0 ** -6,
        "omega_dot": _merge(_s(p8, (109, 3), (120, 16)), _u(p9, (46, 5)), 5) * 2.0 ** -43 * SC,
        "omega0": _s(p9, (51, 1), (60, 22), (90, 9)) * 2.0 ** -31 * SC,
        "omega": _merge(_s(p9, (99, 13), (120, 14)), _u(p10, (46, 5)), 5) * 2.0 ** -31 * SC,
        "idot": _s(p10, (51, 1), (60, 13)) * 2.0 ** -43 * SC}


@dataclass
class D2Collector:
    """GEO subframes in, ephemerides out (records as D1's, ``bds_d1``)."""

    records: list[dict[str, Any]] = field(default_factory=list)
    _pages: dict[int, dict[int, tuple[float, int]]] = field(default_factory=dict)
    _seen: set[tuple[Any, ...]] = field(default_factory=set)

    def add(self, prn: int, bits: int) -> bool:
        """Take one subframe whose parity passed; False if it is no D2 subframe (its preamble)."""
        if _u(bits, (0, 11)) != PREAMBLE:
            return False
        sid, page, sow = page_of(bits)
        if sid != 1 or page not in PAGES:
            return True
        got = self._pages.setdefault(prn, {})
        got[page] = (sow, bits)
        if page != 10 or any(k not in got for k in PAGES):
            return True
        times = [got[k][0] for k in PAGES]
        steps = [b - a for a, b in zip(times, times[1:])]
        if steps != [6.0] + [3.0] * 7:            # pages of one 30 s cycle
            return True
        f = decode({k: got[k][1] for k in PAGES})
        if f["toc"] != f["toe"]:
            return True
        key = (prn, f["week"], f["toe"], f["aode"])
        if key in self._seen:
            return True
        self._seen.add(key)
        self.records.append(record(prn, f))
        return True
