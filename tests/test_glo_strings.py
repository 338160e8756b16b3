"""GLONASS navigation strings as the phone's .nex and a u-blox ZED-F9P's SFRBX give them: every
string passes its Hamming check and one flipped bit fails it; the ephemerides equal cssrlib's
decoding of the same strings; two records of one satellite half an hour apart, integrated to
a common time, agree as broadcast orbits do; the channels are the satellites' own."""

import struct
import warnings
from pathlib import Path

import numpy as np
import pytest

from landnav import _core
from landnav.gnss import glonass
from landnav.io import glo_strings, ubx_raw
from landnav.io.nex import read_nex
from oracles import require_cssrlib

NEX = Path(__file__).parents[2] / "shared" / "data" / "nsr-phone-drives" / "20201121_152755_city" / \
    "20201121_152755_GNSS_raw.nex"
F9P = Path(__file__).parent / "data" / "receivers" / "ublox-zedf9p-sfrbx.ubx.log"


def _nex_strings():
    if not NEX.exists():
        pytest.skip("the phone drives are not here (../shared/data)")
    data = NEX.read_bytes()
    i, out = 0, []
    while i + 9 <= len(data):
        n = int.from_bytes(data[i + 5:i + 9], "little")
        s = i + 9
        if data[i + 2] == 2 and data[i + 3] == 1 and data[s + 4] == 2:
            out.append((struct.unpack_from("<i", data, s)[0], data[s + 5:s + 16]))
        i = s + n
    return out


def _f9p_strings():
    data = F9P.read_bytes()
    fr = _core.ubx_frames(data)
    out = []
    for at in fr["start"][(fr["class"] == 0x02) & (fr["id"] == 0x13)].tolist():
        g, sv, _s, f, n = struct.unpack_from("<BBBBB", data, at + 6)
        if g == 6:
            out.append((sv, struct.pack(">3I", *struct.unpack_from("<3I", data, at + 14)), f - 7))
    return out


def test_every_string_passes_its_hamming_code_and_one_flipped_bit_fails():
    strings = [raw for _sv, raw in _nex_strings()] + [raw for _sv, raw, _k in _f9p_strings()]
    assert len(strings) == 3385 + 10
    for raw in strings:
        s = glo_strings.string_bits(raw)
        assert glo_strings.hamming_ok(s)
    for raw in strings[:200]:
        s = glo_strings.string_bits(raw)
        for b in (1, 8, 9, 40, 85):
            assert not glo_strings.hamming_ok(s ^ (1 << (b - 1)))


@pytest.mark.parametrize("source", ["nex", "f9p"])
def test_ephemerides_equal_cssrlibs_decoding(source):
    require_cssrlib()
    from cssrlib.gnss import gpst2time, prn2sat, time2gpst, uGNSS
    from cssrlib.rawnav import RawNav
    if source == "nex":
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            geph = read_nex(NEX).navigation.glonass
        strings = [(sv, raw) for sv, raw in _nex_strings()]
    else:
        data = F9P.read_bytes()
        fr = _core.ubx_frames(data)
        k = (fr["class"] == 0x02) & (fr["id"] == 0x13)
        geph = ubx_raw.sfrbx_navigation(data, fr["start"][k].astype(np.int64), fr["length"][k].astype(np.int64),
                                        2109, "f9p", {}).glonass
        strings = [(sv, raw) for sv, raw, _k in _f9p_strings()]
    assert geph is not None and len(geph) == (16 if source == "nex" else 1)
    rn, theirs = RawNav(), {}
    week, _ = time2gpst(gpst2time(0, float(geph.toe_s[0])))
    seen: dict[int, int] = {}
    for sv, raw in strings:
        seen[sv] = seen.get(sv, 0) + 1       # cssrlib asks a satellite's strings 2 s apart: their order
        tow = float(geph.toe_s[0] % 604800) + 2.0 * seen[sv]
        e = rn.decode_glo_fdma(week, tow, prn2sat(uGNSS.GLO, sv), raw + b"\x00")
        if e is not None:      # copied now: cssrlib's Geph arrays are shared between its records
            theirs.setdefault((f"R{sv:02d}", round(e.toes % 86400)),
                              {"pos": np.array(e.pos), "vel": np.array(e.vel), "acc": np.array(e.acc),
                               "taun": e.taun, "gamn": e.gamn})
    for i, sat in enumerate(geph.sat.astype(str)):
        e = theirs[(sat, round((geph.toe_s[i] - 18.0) % 86400))]
        np.testing.assert_allclose(geph.pos_m[i], e["pos"], rtol=0, atol=1e-6)
        np.testing.assert_allclose(geph.vel_m_s[i], e["vel"], rtol=0, atol=1e-9)
        np.testing.assert_allclose(geph.acc_m_s2[i], e["acc"], rtol=0, atol=1e-15)
        assert geph.tau_n_s[i] == pytest.approx(e["taun"], abs=1e-15)
        assert geph.gamma_n[i] == pytest.approx(e["gamn"], abs=1e-20)


def test_consecutive_records_agree_and_the_channels_are_the_satellites():
    """Each satellite's two records, 30 min apart, integrated to the midpoint agree within
    metres (broadcast orbits fit to about 10 m over their interval); the FDMA channels are the
    ones the carriers give (R01 +1, R06 -4, ..., R24 +2: the published slot table of 2020)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        geph = read_nex(NEX).navigation.glonass
    sats = geph.sat.astype(str)
    assert dict(zip(sats, geph.channel.tolist())) == {"R01": 1, "R06": -4, "R07": 5, "R08": 6, "R09": -2,
                                                       "R10": -7, "R16": -1, "R17": 4, "R24": 2}
    pairs = [(i, i + 1) for i in range(len(sats) - 1) if sats[i] == sats[i + 1]]
    assert len(pairs) == 7
    for a, b in pairs:
        assert geph.toe_s[b] - geph.toe_s[a] == 1800.0
        mid = np.array([0.5 * (geph.toe_s[a] + geph.toe_s[b])] * 2)
        pos, _vel, clock, _ = glonass.states(geph.select(np.array([a, b])), mid)
        assert np.linalg.norm(pos[0] - pos[1]) < 15.0
        assert abs(clock[0] - clock[1]) * 299792458.0 < 15.0
