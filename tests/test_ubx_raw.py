"""u-blox raw GNSS (RXM-RAWX, RXM-SFRBX): our numpy decoding against pyubx2's (an independent
decoder), a simulated drive's log read back, the GPS subframe encoder against the real phone
log's subframes, damage counted, and landnav spp on a log that carries its own ephemerides."""

import struct
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from landnav import sim
from landnav.cli import app
from landnav.errors import InputError
from landnav.gnss import orbits
from landnav.io import gps_lnav
from landnav.io.nex import read_nex
from landnav.io.ubx_raw import SIGNAL, SYSTEM, read_ubx_raw, write_ubx_raw
from landnav.sim import raw_gnss as rg
from landnav.sim.constellation import walker
from oracles import assert_same_record, kepler_fields, require_cssrlib
from test_nex import nav_messages

DATA_RECEIVERS = Path(__file__).parent / "data" / "receivers"

NEX = Path(__file__).parent / "data" / "nex" / "city-start.nex"


@pytest.fixture(scope="module")
def log(tmp_path_factory):
    s = sim.simulate("straight", "tactical", seed=1, rate_hz=50)
    t0 = s.truth.week * 604800.0 + s.truth.time_s[0]
    eph = walker("GEC", t0, t0 + s.truth.time_s[-1] - s.truth.time_s[0], np.random.default_rng(2))
    r = rg.simulate_raw(s.truth, eph, seed=3)
    path = tmp_path_factory.mktemp("ubx") / "raw.ubx"
    write_ubx_raw(path, r.observations, eph, rg.KLOBUCHAR, 18)
    return path, r, eph


def test_rawx_decodes_as_pyubx2_decodes_it(log):
    from pyubx2 import UBXReader
    path, _r, _eph = log
    ours = read_ubx_raw(path).observations
    rows = []
    with path.open("rb") as f:
        for _raw, m in UBXReader(f):
            if m.identity != "RXM-RAWX":
                continue
            for k in range(1, m.numMeas + 1):
                g, sig_id = getattr(m, f"gnssId_{k:02d}"), getattr(m, f"sigId_{k:02d}")
                assert isinstance(g, int) and isinstance(sig_id, int)       # pyubx2 gives the numbers
                sig = SIGNAL[(g, sig_id)]
                rows.append((m.week * 604800.0 + m.rcvTow, f"{SYSTEM[g]}{getattr(m, f'svId_{k:02d}'):02d}", sig,
                             getattr(m, f"prMes_{k:02d}"), getattr(m, f"doMes_{k:02d}"), getattr(m, f"cno_{k:02d}")))
    assert len(rows) == sum(int(np.isfinite(v).sum()) for c, v in ours.values.items() if c[0] == "C")
    for t, sat, sig, pr, do, cno in rows:
        i = int(np.flatnonzero((ours.sat == sat) & (np.abs(ours.time_s - t) < 1e-6))[0])
        assert ours.values["C" + sig][i] == pr
        assert ours.values["D" + sig][i] == pytest.approx(do, abs=1e-9)
        assert ours.values["S" + sig][i] == cno


def test_a_simulated_log_reads_back(log):
    path, r, eph = log
    got = read_ubx_raw(path)
    o = got.observations
    assert (o.sat == r.observations.sat).all() and np.array_equal(o.time_s, r.observations.time_s)
    for c, v in r.observations.values.items():
        if c[0] == "C":
            assert np.array_equal(o.values[c], v, equal_nan=True), c           # R8: exact
        elif c[0] == "D":
            assert np.nanmax(np.abs(o.values[c] - v)) < 1e-3                     # R4 Hz
        elif c[0] == "L":
            assert np.array_equal(o.values[c], v, equal_nan=True), c           # R8: exact
        else:
            assert np.nanmax(np.abs(o.values[c] - v)) <= 0.5                     # whole dB-Hz
    # the GPS ephemerides from the subframes place each satellite where its record does, to the
    # broadcast resolution (af0 in 2^-31 s: 0.14 m of range)
    e = got.navigation.ephemerides
    assert len(e) == len(set(e.sat)) >= 6 and set(s[0] for s in e.sat) == {"G"}
    for k in range(len(e)):
        j = np.flatnonzero((eph.sat == e.sat[k]) & (eph.toe_s == e.toe_s[k]))[0]
        t = e.toe_s[k] + np.linspace(-7200, 7200, 9)
        p1, c1 = orbits.positions(e.select(np.full(9, k)), t)
        p2, c2 = orbits.positions(eph.select(np.full(9, j)), t)
        assert np.abs(p1 - p2).max() < 0.1 and np.abs(c1 - c2).max() * 299792458.0 < 0.3
    assert got.navigation.leap_seconds == 18
    assert got.navigation.klobuchar["GPS"].beta == rg.KLOBUCHAR.beta


def test_the_encoder_writes_the_real_subframes_fields():
    """Subframes 1-3 of the phone's log decoded and encoded again: every field bit equal to what
    the satellite sent (not the TLM message, the HOW, reserved bits or t bits, which the record
    does not hold)."""
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        nav = read_nex(NEX).navigation.ephemerides
    checked = 0
    for prn, d in nav_messages(1):
        bits = gps_lnav.data_bits(list(struct.unpack_from(">10I", d)))
        if bits is None or gps_lnav.subframe_id(bits) not in (1, 2, 3):
            continue
        f = gps_lnav.decode(bits)
        iode = f.get("iode", int(f.get("iodc", -1)) & 0xFF)
        j = np.flatnonzero((nav.sat == f"G{prn:02d}") & (nav.iode == iode))
        if not len(j):
            continue
        rec = {x: float(nav.elements[x][j[0]]) for x in nav.elements} | {"toc_sow_s": float(nav.toc_s[j[0]] % 604800)}
        sid = gps_lnav.subframe_id(bits)
        mine = gps_lnav.data_bits(gps_lnav.encode(rec, 0.0)[sid - 1])
        mask = gps_lnav.field_mask(sid)
        assert (mine & mask) == (bits & mask), (prn, sid)
        checked += 1
    assert checked > 50


def test_damage_is_counted_and_a_log_without_rawx_is_one_error(log, tmp_path):
    import warnings
    path, _r, _eph = log
    data = path.read_bytes()
    bad = bytearray(data)
    bad[200] ^= 0xFF                       # inside an early message: its checksum fails
    p = tmp_path / "bad.ubx"
    p.write_bytes(bytes(bad[:-10]))        # and the last message cut
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        got = read_ubx_raw(p)
    assert got.counts["bad_checksum"] == 1 and got.counts["truncated"] == 1
    assert any("damaged UBX messages skipped (1 bad checksums, 1 cut)" in str(w.message) for w in caught)
    whole = read_ubx_raw(path).counts
    assert got.counts["rawx"] + got.counts["sfrbx"] == whole["rawx"] + whole["sfrbx"] - 2
    none = tmp_path / "none.ubx"
    none.write_bytes(data[:0] + b"\xb5\x62\x01\x07\x00\x00\x08\x19")
    with pytest.raises(InputError, match="without RXM-RAWX"):
        read_ubx_raw(none)


def test_a_loss_of_lock_reads_back(tmp_path):
    """Through a tunnel every track is taken up again with its loss-of-lock flag: written as a
    lock time reset, read back as the flag (a track's first epoch in a log has no earlier lock
    time to fall from, so it is compared from each satellite's second appearance on)."""
    s = sim.simulate("straight", "tactical", seed=1, rate_hz=50)
    t0 = s.truth.week * 604800.0 + s.truth.time_s[0]
    eph = walker("GEC", t0, t0 + s.truth.time_s[-1] - s.truth.time_s[0], np.random.default_rng(2))
    r = rg.simulate_raw(s.truth, eph, seed=3, scenes=[rg.tunnel(20.0, 30.0)], carrier=True)
    write_ubx_raw(tmp_path / "raw.ubx", r.observations, eph)
    o = read_ubx_raw(tmp_path / "raw.ubx").observations
    sat = r.observations.sat
    later = np.array([s in set(sat[:i]) for i, s in enumerate(sat)])
    for c, flags in r.observations.lli.items():
        assert np.array_equal(o.values[c], r.observations.values[c], equal_nan=True)
        assert (flags[later] & 1).sum() >= 6                     # the tracks after the tunnel
        assert np.array_equal(o.lli[c][later] & 1, flags[later] & 1), c


def test_spp_solves_a_log_with_its_own_ephemerides(log, tmp_path):
    path, r, _eph = log
    out = tmp_path / "spp"
    res = CliRunner().invoke(app, ["spp", str(path), "--out", str(out)])
    assert res.exit_code == 0, res.output
    g = np.loadtxt(out / "gnss.txt")
    assert len(g) == len(r.epoch_gps_s)


def test_galileo_and_beidou_from_a_real_zed_f9ps_sfrbx_against_cssrlib():
    """GPSD's ZED-F9P log of RXM-SFRBX (tests/data/receivers, BSD-2): its 29 Galileo I/NAV pages
    (E1-B and E5b-I) all pass their CRC-24Q and its 11 BeiDou D1 subframes their parity as
    laid out here, and the ephemerides of E21 and C29 equal cssrlib's decoding of the same bits
    (its GLONASS strings: tests/test_glo_strings.py)."""
    require_cssrlib()
    from cssrlib.gnss import prn2sat, uGNSS
    from cssrlib.rawnav import RawNav
    from landnav import _core
    from landnav.io import ubx_raw
    data = (DATA_RECEIVERS / "ublox-zedf9p-sfrbx.ubx.log").read_bytes()
    fr = _core.ubx_frames(data)
    k = (fr["class"] == 0x02) & (fr["id"] == 0x13)
    starts, lengths = fr["start"][k].astype(np.int64), fr["length"][k].astype(np.int64)
    counts: dict = {}
    nav = ubx_raw.sfrbx_navigation(data, starts, lengths, 2109, "f9p", counts)
    assert counts["galileo_pages_failed_crc"] == counts["beidou_subframes_failed_parity"] == 0
    assert counts["glonass_strings_failed_hamming"] == 0 and not any("not_decoded_" in k for k in counts)
    assert nav.glonass is not None and nav.glonass.sat.tolist() == ["R16"] and nav.glonass.channel.tolist() == [-1]
    ours = nav.ephemerides
    assert sorted(ours.sat.astype(str)) == ["C29", "E21"]
    rn, theirs = RawNav(), {}
    for at in starts.tolist():
        g, sv, _s, _f, n = struct.unpack_from("<BBBBB", data, at + 6)
        words = struct.unpack_from(f"<{n}I", data, at + 14)
        if g == 2:
            page = ubx_raw._inav_page(words)
            e = rn.decode_gal_inav(2109, None, prn2sat(uGNSS.GAL, sv), 0, page + b"\x00")
        elif g == 3:
            stream = 0
            for w in words:
                stream = (stream << 30) | (w & 0x3FFFFFFF)
            e = rn.decode_bds_d1(2109 - 1356, None, prn2sat(uGNSS.BDS, sv), (stream << 20).to_bytes(40, "big"))
        else:
            continue
        if e is not None:
            theirs[("E" if g == 2 else "C") + f"{sv:02d}"] = e
    for j, sat in enumerate(ours.sat.astype(str)):
        e = theirs[sat]
        extra = {"tgd_s": e.tgd_b, "tgd2_s": e.tgd} if sat[0] == "E" else {"tgd_s": e.tgd, "tgd2_s": e.tgd_b}
        assert_same_record(ours, j, kepler_fields(e) | extra | {"health": e.svh})
    assert "BDS" in nav.klobuchar
