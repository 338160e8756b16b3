"""BeiDou D1 navigation message subframes (BeiDou B1I ICD 3.0, 5.2): the ephemeris, clock and
Klobuchar parameters of subframes 1-3 of a MEO or IGSO satellite, from ten 30-bit words (each in
the low 30 bits of a 32-bit word, de-interleaved: 22 information bits, then the two BCH(15,11)
parity nibbles; word 1 15 plain bits and one codeword), as Android hands them over.

Each codeword's parity is checked (generator x^4 + x + 1); a subframe with a failed word is not
used (counted), nor one with a word the receiver marked as not received (counted apart). An
ephemeris is kept where subframes 1, 2 and 3 of one frame arrived (their seconds of week 6 s
apart). Times are BDT: 14 s behind GPS time, week 0 at GPS week 1356. GEO satellites (PRN 1-5,
59-63) send D2, whose subframes go to ``bds_d2`` once their parity holds.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from landnav.ephemeris import Ephemerides, Klobuchar, NavigationData
from landnav.io.bds_d2 import D2Collector
from landnav.io.bds_words import PREAMBLE, SC, frame_bits, record
from landnav.io.bds_words import field_s as _s
from landnav.io.bds_words import field_u as _u
from landnav.io.gps_lnav import unreceived


def decode(bits: int) -> dict[str, Any]:
    """The fields of D1 subframe 1, 2 or 3 (SI units, radians) with ``"id"`` and ``"sow"``."""
    sid = _u(bits, (15, 3))
    f: dict[str, Any] = {"id": sid, "sow": float(_u(bits, (18, 8), (30, 12)))}
    if sid == 1:
        f |= {"health": _u(bits, (42, 1)), "aodc": _u(bits, (43, 5)), "urai": _u(bits, (48, 4)),
              "week": _u(bits, (60, 13)), "toc": _u(bits, (73, 9), (90, 8)) * 8.0,
              "tgd1": _s(bits, (98, 10)) * 1e-10, "tgd2": _s(bits, (108, 4), (120, 6)) * 1e-10,
              "alpha": (_s(bits, (126, 8)) * 2.0 ** -30, _s(bits, (134, 8)) * 2.0 ** -27,
                        _s(bits, (150, 8)) * 2.0 ** -24, _s(bits, (158, 8)) * 2.0 ** -24),
              "beta": (_s(bits, (166, 6), (180, 2)) * 2.0 ** 11, _s(bits, (182, 8)) * 2.0 ** 14,
                       _s(bits, (190, 8)) * 2.0 ** 16, _s(bits, (198, 4), (210, 4)) * 2.0 ** 16),
              "af2": _s(bits, (214, 11)) * 2.0 ** -66, "af0": _s(bits, (225, 7), (240, 17)) * 2.0 ** -33,
              "af1": _s(bits, (257, 5), (270, 17)) * 2.0 ** -50, "aode": _u(bits, (287, 5))}
    elif sid == 2:
        f |= {"delta_n": _s(bits, (42, 10), (60, 6)) * 2.0 ** -43 * SC, "cuc": _s(bits, (66, 16), (90, 2)) * 2.0 ** -31,
              "m0": _s(bits, (92, 20), (120, 12)) * 2.0 ** -31 * SC, "e": _u(bits, (132, 10), (150, 22)) * 2.0 ** -33,
              "cus": _s(bits, (180, 18)) * 2.0 ** -31, "crc": _s(bits, (198, 4), (210, 14)) * 2.0 ** -6,
              "crs": _s(bits, (224, 8), (240, 10)) * 2.0 ** -6, "sqrt_a": _u(bits, (250, 12), (270, 20)) * 2.0 ** -19,
              "toe_msb": _u(bits, (290, 2))}
    elif sid == 3:
        f |= {"toe_lsb": _u(bits, (42, 10), (60, 5)), "i0": _s(bits, (65, 17), (90, 15)) * 2.0 ** -31 * SC,
              "cic": _s(bits, (105, 7), (120, 11)) * 2.0 ** -31,
              "omega_dot": _s(bits, (131, 11), (150, 13)) * 2.0 ** -43 * SC,
              "cis": _s(bits, (163, 9), (180, 9)) * 2.0 ** -31, "idot": _s(bits, (189, 13), (210, 1)) * 2.0 ** -43 * SC,
              "omega0": _s(bits, (211, 21), (240, 11)) * 2.0 ** -31 * SC,
              "omega": _s(bits, (251, 11), (270, 21)) * 2.0 ** -31 * SC}
    return f


@dataclass
class D1Collector:
    """Subframes in, ephemerides out: subframes 1-3 of one frame of one satellite make a record."""

    records: list[dict[str, Any]] = field(default_factory=list)
    klobuchar: tuple[tuple[float, ...], tuple[float, ...]] | None = None
    bad_parity: int = 0
    unreceived: int = 0
    geo: D2Collector = field(default_factory=D2Collector)
    _last: dict[tuple[int, int], dict[str, Any]] = field(default_factory=dict)
    _seen: set[tuple[Any, ...]] = field(default_factory=set)

    def add(self, prn: int, words: list[int]) -> None:
        if unreceived(words):
            self.unreceived += 1
            return
        bits = frame_bits(words)
        if prn <= 5 or prn >= 59:              # a GEO satellite: D2
            if bits is None or not self.geo.add(prn, bits):
                self.bad_parity += 1
            return
        if bits is None or _u(bits, (0, 11)) != PREAMBLE:
            self.bad_parity += 1
            return
        f = decode(bits)
        sid = int(f["id"])
        if sid not in (1, 2, 3):
            return
        self._last[(prn, sid)] = f
        s1, s2, s3 = (self._last.get((prn, k)) for k in (1, 2, 3))
        if s1 is None or s2 is None or s3 is None or not (s2["sow"] - s1["sow"] == 6.0 == s3["sow"] - s2["sow"]):
            return
        self.klobuchar = (s1["alpha"], s1["beta"])
        toe = ((int(s2["toe_msb"]) << 15) | int(s3["toe_lsb"])) * 8.0
        rec = record(prn, {**s2, **s3, **s1, "toe": toe})          # subframe 1's sow and week
        key = (prn, rec["week"], toe, s1["aode"])
        if key in self._seen:
            return
        self._seen.add(key)
        self.records.append(rec)

    def navigation(self, source: str) -> NavigationData:
        eph = Ephemerides.from_records(self.records + self.geo.records, source)
        klob = {"BDS": Klobuchar(*self.klobuchar)} if self.klobuchar is not None else {}  # type: ignore[arg-type]
        return NavigationData(eph, klob, None, {})
