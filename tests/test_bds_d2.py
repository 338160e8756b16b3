"""BeiDou D2 (GEO) ephemerides from subframe 1's pages: pages written here from a GEO's broadcast
elements by the ICD's layout, decoded back to the elements (to their scale factors), to the
same satellite position, and as cssrlib's decoder reads the same pages; a damaged page is
counted and a cycle with a page missing gives no record."""

import numpy as np
import pytest

from landnav.ephemeris import Ephemerides
from landnav.gnss import orbits
from landnav.gpstime import BDT_BEHIND_GPS_S, BDT_WEEK0_GPS_WEEK, WEEK_S
from landnav.io import bds_d2
from landnav.io.bds_d1 import D1Collector
from landnav.io.bds_words import parity
from rinex_nav_text import BDS_GEO
from test_orbits import require_cssrlib

SC = np.pi
# (page, [(start, length), ...] most significant part first, scale, signed) as in bds_d2.decode
FIELDS = {
    "health": (1, [(46, 1)], 1, False), "aodc": (1, [(47, 5)], 1, False), "urai": (1, [(60, 4)], 1, False),
    "week": (1, [(64, 13)], 1, False), "toc": (1, [(77, 5), (90, 12)], 8.0, False),
    "tgd1": (1, [(102, 10)], 1e-10, True), "tgd2": (1, [(120, 10)], 1e-10, True),
    "af0": (3, [(100, 12), (120, 12)], 2.0 ** -33, True), "af2": (4, [(72, 10), (90, 1)], 2.0 ** -66, True),
    "aode": (4, [(91, 5)], 1, False), "delta_n": (4, [(96, 16)], 2.0 ** -43 * SC, True),
    "m0": (5, [(50, 2), (60, 22), (90, 8)], 2.0 ** -31 * SC, True), "cus": (5, [(98, 14), (120, 4)], 2.0 ** -31, True),
    "sqrt_a": (6, [(76, 6), (90, 22), (120, 4)], 2.0 ** -19, False), "cis": (7, [(62, 18)], 2.0 ** -31, True),
    "toe": (7, [(80, 2), (90, 15)], 8.0, False), "crc": (8, [(65, 17), (90, 1)], 2.0 ** -6, True),
    "crs": (8, [(91, 18)], 2.0 ** -6, True), "omega0": (9, [(51, 1), (60, 22), (90, 9)], 2.0 ** -31 * SC, True),
    "idot": (10, [(51, 1), (60, 13)], 2.0 ** -43 * SC, True)}
# fields split over two pages: (total bits, scale, [(page, [(start, length), ...]), ...] upper part first)
SPLIT = {
    "af1": (22, 2.0 ** -50, [(3, [(132, 4)]), (4, [(46, 6), (60, 12)])]),
    "cuc": (18, 2.0 ** -31, [(4, [(120, 14)]), (5, [(46, 4)])]),
    "e": (32, 2.0 ** -33, [(5, [(124, 10)]), (6, [(46, 6), (60, 16)])]),
    "cic": (18, 2.0 ** -31, [(6, [(124, 10)]), (7, [(46, 6), (60, 2)])]),
    "i0": (32, 2.0 ** -31 * SC, [(7, [(105, 7), (120, 14)]), (8, [(46, 6), (60, 5)])]),
    "omega_dot": (24, 2.0 ** -43 * SC, [(8, [(109, 3), (120, 16)]), (9, [(46, 5)])]),
    "omega": (32, 2.0 ** -31 * SC, [(9, [(99, 13), (120, 14)]), (10, [(46, 5)])])}
SOW1 = 558000.0 - 600.0 + 30.0    # BDT seconds of week of page 1: ten minutes before toe


def _put(bits: list[int], parts, value: int) -> None:
    n = sum(p[1] for p in parts)
    value &= (1 << n) - 1
    for start, length in parts:
        n -= length
        for b in range(length):
            bits[start + b] = (value >> (n + length - 1 - b)) & 1


def _words(bits: list[int]) -> list[int]:
    """Ten words with their BCH nibbles, as a receiver hands them over."""
    out = []
    for k in range(10):
        w = int("".join(map(str, bits[30 * k:30 * k + 30])), 2)
        if k == 0:
            w = (w & ~0xF) | parity((w >> 4) & 0x7FF)
        else:
            w = (w & ~0xFF) | parity((w >> 19) & 0x7FF) << 4 | parity((w >> 8) & 0x7FF)
        out.append(w)
    return out


def _elements():
    """The test GEO's elements in D2's units and the integers each is sent as (toe 11:00 BDT)."""
    el = dict(BDS_GEO, health=0, aodc=1, urai=2, week=694, toe=BDS_GEO["toe_sow_s"], toc=BDS_GEO["toe_sow_s"],
              tgd1=1.4e-08, tgd2=-3.0e-09, aode=1, af1=-8.5e-12, af2=0.0)
    ints = {k: int(round(el[k] / scale)) for k, (_p, _parts, scale, _signed) in FIELDS.items()}
    ints |= {k: int(round(el[k] / scale)) for k, (_n, scale, _parts) in SPLIT.items()}
    return el, ints


def _pages(ints, sow1=SOW1, tgd2_top=None):
    """Subframe 1's pages 1 and 3-10 of one cycle, as words."""
    pages = {}
    for page in bds_d2.PAGES:
        bits = [0] * 300
        _put(bits, [(0, 11)], 0x712)
        _put(bits, [(15, 3)], 1)
        sow = int(sow1 + (0 if page == 1 else 6 + 3 * (page - 3)))
        _put(bits, [(18, 8), (30, 12)], sow)
        _put(bits, [(42, 4)], page)
        for k, (p, parts, _scale, _signed) in FIELDS.items():
            if p == page:
                _put(bits, parts, ints[k])
        for k, (n, _scale, parts) in SPLIT.items():
            v = ints[k] & ((1 << n) - 1)
            rest = n
            for p, pp in parts:
                m = sum(x[1] for x in pp)
                rest -= m
                if p == page:
                    _put(bits, pp, v >> rest)
        pages[page] = _words(bits)
    return pages


def test_pages_decode_to_the_elements_and_the_same_orbit():
    el, ints = _elements()
    c = D1Collector()
    for page, words in _pages(ints).items():
        c.add(1, words)
    nav = c.navigation("test")
    assert c.bad_parity == 0 and list(nav.ephemerides.sat) == ["C01"]
    got = nav.ephemerides
    for k in ("sqrt_a", "e", "i0", "omega0", "omega", "m0", "delta_n", "omega_dot", "idot", "cuc", "cus", "crc", "crs",
              "cic", "cis", "af0", "af1", "tgd_s"):
        name = "tgd1" if k == "tgd_s" else k
        scale = FIELDS[name][2] if name in FIELDS else SPLIT[name][1]
        assert got.elements[k][0] == pytest.approx(el[name], abs=scale / 2), k
    gps0 = BDT_WEEK0_GPS_WEEK * WEEK_S + BDT_BEHIND_GPS_S
    assert got.toe_s[0] == gps0 + 694 * WEEK_S + el["toe"] and got.toc_s[0] == got.toe_s[0]
    # the orbit from the decoded record against the one from the elements sent: the scale factors'
    # rounding moves a GEO (42 000 km out) by centimetres at most
    sent = Ephemerides.from_records([{"sat": "C01", "toe_s": got.toe_s[0], "toc_s": got.toc_s[0],
                                      "toe_sow_s": el["toe"], **{k: float(el[k]) for k in (
                                          "sqrt_a", "e", "i0", "omega0", "omega", "m0", "delta_n", "omega_dot", "idot",
                                          "cuc", "cus", "crc", "crs", "cic", "cis", "af0", "af1", "af2")}}], "sent")
    t = got.toe_s[0] + np.array([-1800.0, 0.0, 3600.0])
    p_got, clk_got = orbits.positions(got, t)
    p_sent, clk_sent = orbits.positions(sent, t)
    assert np.abs(p_got - p_sent).max() < 0.05 and np.linalg.norm(p_got[0]) > 4.0e7
    assert np.abs(clk_got - clk_sent).max() < 2.0 ** -33        # af0's scale factor


def test_pages_decode_as_cssrlib_decodes_them():
    """cssrlib 1.2.1's D2 decoder differs from the ICD's layout, as RTKLIB's decode_bds_d2 reads
    it, in two fields: sqrt(A)'s last four bits it takes at bit 120 of page 1, not of page 6
    (tgd2's first four bits carry the same ones here, so its sqrt(A) is comparable), and M0 it
    reads as 22 bits, not 32 (not compared; the round trip above holds it)."""
    require_cssrlib()
    from cssrlib.gnss import prn2sat, uGNSS
    from cssrlib.rawnav import RawNav
    _el, ints = _elements()
    low4 = ints["sqrt_a"] & 0xF
    ints["tgd2"] = (low4 << 6) - (1 << 10) if low4 >= 8 else low4 << 6
    pages = _pages(ints)
    ours = D1Collector()
    rn = RawNav()
    theirs = None
    for _page, words in pages.items():
        ours.add(1, words)
        stream = 0
        for w in words:
            stream = (stream << 30) | (w & 0x3FFFFFFF)
        theirs = rn.decode_bds_d2(694, None, prn2sat(uGNSS.BDS, 1), (stream << 20).to_bytes(40, "big")) or theirs
    assert theirs is not None
    e = ours.navigation("test").ephemerides
    pairs = {"sqrt_a": np.sqrt(theirs.A), "e": theirs.e, "i0": theirs.i0, "omega0": theirs.OMG0,
             "omega": theirs.omg, "delta_n": theirs.deln, "omega_dot": theirs.OMGd,
             "idot": theirs.idot, "cuc": theirs.cuc, "cus": theirs.cus, "crc": theirs.crc, "crs": theirs.crs,
             "cic": theirs.cic, "cis": theirs.cis, "af0": theirs.af0, "af1": theirs.af1, "af2": theirs.af2,
             "tgd_s": theirs.tgd, "tgd2_s": theirs.tgd_b, "iode": theirs.iode, "iodc": theirs.iodc,
             "health": theirs.svh, "toe_sow_s": theirs.toes}
    for k, v in pairs.items():
        assert e.elements[k][0] == pytest.approx(v, rel=1e-12, abs=1e-30), k


def test_a_damaged_or_missing_page_gives_no_record():
    _el, ints = _elements()
    pages = _pages(ints)
    c = D1Collector()
    for page, words in pages.items():
        if page == 6:
            words = list(words)
            words[4] ^= 1 << 20
        c.add(1, words)
    assert c.bad_parity == 1 and len(c.navigation("test").ephemerides) == 0
    # the next cycle, whole, gives it
    for words in _pages(ints, SOW1 + 30.0).values():
        c.add(1, words)
    assert len(c.navigation("test").ephemerides) == 1
