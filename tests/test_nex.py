"""The phone's raw GNSS log (.nex): its framing, time tags and measurements, the GPS subframes
decoded into ephemerides (against cssrlib's decoder, a test-only oracle), the parity check in
both of the ways receivers hand words over, and the single-point fixes it gives against the
phone's own fixes. The log is the first 120 s of a real drive (tests/data/nex, MIT)."""

import json
import struct
import warnings
from pathlib import Path

import numpy as np
import pymap3d
import pytest
from typer.testing import CliRunner

from landnav.cli import app
from landnav.ephemeris import merged
from landnav.errors import DataWarning, InputError
from landnav.io import gps_lnav, read_gnss
from landnav.io.formats import content_format
from landnav.io.nex import _frames, read_nex
from oracles import assert_same_record, kepler_fields, require_cssrlib

DATA = Path(__file__).parent / "data" / "nex"
NEX = DATA / "city-start.nex"
C_M_S = 299792458.0


@pytest.fixture(scope="module")
def log():
    with pytest.warns(DataWarning):
        return read_nex(NEX)


def nav_messages(kind: int, path=NEX) -> list[tuple[int, bytes]]:
    """(satellite id, data) of every navigation message of ``kind`` in the log (1 GPS subframes,
    3 Galileo pages, 4 BeiDou subframes)."""
    data = path.read_bytes()
    frames, _ = _frames(data, path)
    return [(struct.unpack_from("<i", data, s)[0], data[s + 5:s + n])
            for g, k, s, n in frames if (g, k) == (2, 1) and data[s + 4] == kind]


def _subframes(path=NEX):
    """(prn, the ten words) of every GPS subframe message in the log."""
    return [(prn, list(struct.unpack_from(">10I", d))) for prn, d in nav_messages(1, path)]


def test_the_log_is_found_by_its_content_and_its_epochs_are_gps_time(log, tmp_path):
    renamed = tmp_path / "whatever.bin"
    renamed.write_bytes(NEX.read_bytes())
    assert content_format(renamed) == "nex"
    c = log.counts
    # SOURCE.md: 13 epochs on the receiver's own clock, then 1 s steps of GPS time, week 2132
    assert c["epochs"] == 133 and c["epochs_before_gps_time"] == 13
    t = log.observations.epochs()
    assert len(t) == 120 and np.allclose(np.diff(t), 1.0, atol=1e-9)
    assert int(t[0] // 604800) == 2132 and t[0] % 604800 == pytest.approx(570505.926289524, abs=1e-6)
    assert set(s[0] for s in log.observations.sat) == {"G", "E", "C", "R"}


def test_doppler_is_the_pseudorange_rate(log):
    """Independent of any model: over 1 s a satellite's pseudorange changes by its range rate,
    and the range rate is -lambda D. The receiver clock drifts the same for all, so compare the
    differences between satellites."""
    o = log.observations
    lam = C_M_S / 1575.42e6
    gps = np.flatnonzero(np.char.startswith(o.sat.astype(str), "G") & np.isfinite(o.values["C1C"]))
    rate, dpr = [], []
    by = {(round(o.time_s[i], 3), o.sat[i]): i for i in gps}
    for (t, s), i in by.items():
        j = by.get((round(t + 1.0, 3), s))
        if j is not None:
            dpr.append(o.values["C1C"][j] - o.values["C1C"][i])
            rate.append(-lam * 0.5 * (o.values["D1C"][i] + o.values["D1C"][j]))
    diff = np.asarray(dpr) - np.asarray(rate)
    assert len(diff) > 300
    # the common clock drift removed, the rest is code noise over 1 s: metres, not the hundreds
    # of m/s a sign or wavelength error leaves
    assert np.median(np.abs(diff - np.median(diff))) < 2.0
    assert np.median(np.abs(np.asarray(rate))) > 100.0


def test_ephemerides_decode_as_cssrlib_decodes_them(log):
    """Every record from subframes 1-3 equals cssrlib's decode_gps_lnav of the same messages."""
    require_cssrlib()
    from cssrlib.gnss import prn2sat, uGNSS
    from cssrlib.rawnav import RawNav
    rn = RawNav()
    theirs = {}
    for prn, words in _subframes():
        e = rn.decode_gps_lnav(2132, None, prn2sat(uGNSS.GPS, prn), b"".join(struct.pack(">I", w) for w in words))
        if e is not None:
            theirs[(f"G{prn:02d}", e.toes, e.iode)] = e
    every = log.navigation.ephemerides
    ours = every.select(np.char.startswith(every.sat.astype(str), "G"))
    assert len(ours) == len(theirs) == 7
    for k in range(len(ours)):
        e = theirs[(str(ours.sat[k]), ours.toe_sow_s[k], ours.iode[k])]
        assert_same_record(ours, k, kepler_fields(e) | {"tgd_s": e.tgd, "iodc": e.iodc, "health": e.svh})
    assert log.navigation.leap_seconds == 18       # subframe 4 page 18 in November 2020


def test_beidou_ephemerides_decode_as_cssrlib_decodes_them(log):
    """BeiDou D1 subframes 1-3 (kind 4 messages) against cssrlib's decode_bds_d1 of the same
    words; the BeiDou pseudoranges without the 14 s of BDT against GPS time are ranges."""
    require_cssrlib()
    from cssrlib.gnss import prn2sat, uGNSS
    from cssrlib.rawnav import RawNav
    data = NEX.read_bytes()
    frames, _ = _frames(data, NEX)
    rn = RawNav()
    theirs = {}
    for g, k, s, _n in frames:
        if (g, k) != (2, 1) or data[s + 4] != 4:
            continue
        prn = struct.unpack_from("<i", data, s)[0]
        words = [w & 0x3FFFFFFF for w in struct.unpack_from(">10I", data, s + 5)]
        stream = 0
        for w in words:
            stream = (stream << 30) | w
        e = rn.decode_bds_d1(2132 - 1356, None, prn2sat(uGNSS.BDS, prn), (stream << 20).to_bytes(40, "big"))
        if e is not None:      # cssrlib checks no parity: a damaged subframe 1 decodes too, keyed apart by its AODE
            theirs[(f"C{prn:02d}", e.toes, e.iode)] = e
    ours = log.navigation.ephemerides
    bds = np.flatnonzero(np.char.startswith(ours.sat.astype(str), "C"))
    assert len(bds) == 6
    for k in bds:
        e = theirs[(str(ours.sat[k]), ours.toe_sow_s[k], ours.iode[k])]
        assert_same_record(ours, k, kepler_fields(e) | {"tgd_s": e.tgd, "tgd2_s": e.tgd_b, "iode": e.iode,
                                                      "health": e.svh})
    assert "BDS" in log.navigation.klobuchar
    c = log.observations.values["C2I"]
    assert np.nanmax(c) < 2.5e7 and log.counts["beidou_pseudoranges_less_14_s"] == np.isfinite(c).sum()


def test_parity_holds_either_way_words_are_handed_over_and_catches_one_bit():
    """The phone gives words with the D30* inversion undone (parity bits too); a receiver that
    gives them as transmitted has the data of words after a D30 = 1 inverted. Both decode to the
    same bits; one flipped bit fails."""
    checked = 0
    for _prn, words in _subframes():
        bits = gps_lnav.data_bits(words)
        if bits is None:
            continue
        transmitted, d30 = [], 0
        for w in words:
            w &= 0x3FFFFFFF
            t = w ^ 0x3FFFFFFF if d30 else w
            transmitted.append(t)
            d30 = t & 1
        assert gps_lnav.data_bits(transmitted) == bits
        for k in (0, 4, 9):
            for b in (6, 17, 29):
                bad = list(words)
                bad[k] ^= 1 << b
                assert gps_lnav.data_bits(bad) is None
        checked += 1
    assert checked > 100


def test_galileo_ephemerides_decode_as_cssrlib_decodes_them(log):
    """Galileo I/NAV pages (kind 3, 29 bytes: cssrlib's 240-bit page less its last byte) against
    cssrlib's decode_gal_inav; every page's CRC-24Q passes, and one flipped bit fails it."""
    require_cssrlib()
    from cssrlib.gnss import prn2sat, uGNSS
    from cssrlib.rawnav import RawNav
    from landnav.io import gal_inav
    data = NEX.read_bytes()
    frames, _ = _frames(data, NEX)
    rn = RawNav()
    theirs = {}
    pages = 0
    for g, k, s, _n in frames:
        if (g, k) != (2, 1) or data[s + 4] != 3:
            continue
        prn = struct.unpack_from("<i", data, s)[0]
        page = data[s + 5:s + 34]
        assert gal_inav.word(page) is not None
        flipped = bytearray(page)
        flipped[7] ^= 0x10
        assert gal_inav.word(bytes(flipped)) is None
        pages += 1
        e = rn.decode_gal_inav(2132, None, prn2sat(uGNSS.GAL, prn), 0, page + b"\x00")
        if e is not None:
            theirs[(f"E{prn:02d}", e.toes, e.iode)] = e
    assert pages == 312
    ours = log.navigation.ephemerides
    gal = np.flatnonzero(np.char.startswith(ours.sat.astype(str), "E"))
    assert len(gal) == 6
    for k in gal:
        e = theirs[(str(ours.sat[k]), ours.toe_sow_s[k], ours.iode[k])]
        assert_same_record(ours, k, kepler_fields(e) | {"tgd_s": e.tgd_b, "tgd2_s": e.tgd, "health": e.svh})


def test_beidou_parity_catches_one_bit():
    from landnav.io import bds_d1
    checked = 0
    for _prn, d in nav_messages(4):
        words = list(struct.unpack_from(">10I", d))
        if bds_d1.frame_bits(words) is None:
            continue
        for j in (0, 3, 9):
            for b in (0, 13, 29):
                bad = list(words)
                bad[j] ^= 1 << b
                assert bds_d1.frame_bits(bad) is None or (j == 0 and b >= 15)   # word 1's first 15 bits are uncoded
        checked += 1
    assert checked > 50


def test_subframes_with_words_not_received_are_counted_apart(log):
    """The phone fills a word it did not receive with 0x4BADC0DE: such a subframe is counted as
    incomplete, and only the others as failing their parity."""
    from landnav.io import bds_d1
    marked = failed = 0
    for prn, d in nav_messages(4):
        words = list(struct.unpack_from(">10I", d))
        if 0x4BADC0DE in words:
            marked += 1
        elif 5 < prn < 59:
            bits = bds_d1.frame_bits(words)
            failed += bits is None or bds_d1._u(bits, (0, 11)) != bds_d1.PREAMBLE
    assert marked > 10
    assert log.counts["beidou_subframes_incomplete"] == marked
    assert log.counts["beidou_subframes_failed_parity"] == failed


def test_the_ten_bit_week_resolves_near_its_pivot():
    assert gps_lnav.resolve_week(2132 % 1024, 2400) == 2132
    assert gps_lnav.resolve_week(2132 % 1024, 1700) == 2132
    assert gps_lnav.resolve_week(1000, 2050) == 2024
    assert gps_lnav.resolve_week(2132 % 1024, 1400) == 1108


def test_damage_is_counted_and_a_wrong_file_is_one_error(tmp_path):
    data = NEX.read_bytes()
    cut = tmp_path / "cut.nex"
    cut.write_bytes(data[:-100])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        log = read_nex(cut)
    assert any("1 damaged places (skipped): a message cut at byte" in str(w.message) for w in caught)
    assert log.counts["epochs"] == 132
    stray = tmp_path / "stray.nex"
    frames, _ = _frames(data, NEX)
    at = frames[500][2] - 9
    stray.write_bytes(data[:at] + b"\x00\x01\x02" + data[at:])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert len(read_nex(stray).observations) == len(read_nex(NEX).observations)
    assert any(f"1 damaged places (skipped): 3 stray bytes at byte {at}" in str(w.message) for w in caught)
    other = tmp_path / "other.nex"
    other.write_bytes(b"hello")
    with pytest.raises(InputError, match="not a .nex log"):
        read_nex(other)
    crc = tmp_path / "crc.nex"
    crc.write_bytes(data[:4] + b"\x01" + data[5:])
    with pytest.raises(InputError, match="CRC type 1"):
        read_nex(crc)


def test_merged_navigation_keeps_each_record_once(log):
    nav = log.navigation
    both = merged(nav, nav)
    assert len(both.ephemerides) == len(nav.ephemerides)
    assert both.klobuchar == nav.klobuchar and both.leap_seconds == 18


def assert_near_the_phone_at_rest(g) -> None:
    """Fixes of city-start.nex against the phone's own: on the phone's whole seconds (the clock
    offset taken out), their median distance within five times the phone's stated median
    accuracy, and a velocity whose std is not smaller than its error at rest (RMS of v / std
    at most 1 plus its chi-square sampling band)."""
    phone = np.genfromtxt(DATA / "city-start_GNSS.csv", delimiter=";", skip_header=1)[:, :11]
    sow = (phone[:, 1] / 1e3 + 18 - 315964800) % 604800
    j = np.array([np.argmin(np.abs(sow - t)) for t in g.time_s])
    assert np.abs(g.time_s - sow[j]).max() < 1e-3
    n, e, _d = pymap3d.geodetic2ned(np.degrees(g.lat_rad), np.degrees(g.lon_rad), g.height_m, phone[j, 2],
                                    phone[j, 3], phone[j, 4])
    assert np.median(np.hypot(n, e)) < 5 * np.median(phone[j, 7])
    z = g.v_n[:, :2] / g.v_std_ned[:, :2]
    assert np.sqrt(np.mean(z ** 2)) < 1.0 + 3.0 / np.sqrt(2 * z.size)


def test_spp_command_gives_fixes_near_the_phones_own(tmp_path):
    """The fixes from the log's own measurements and ephemerides against the phone's fixes over
    the same 120 s (the car stands still). A wrong decode, time base or sign moves a fix by
    hundreds of metres (the tag taken as true time: 78 m); 15 m is five times the phone's own
    stated median accuracy. The velocity is zero: the solution's stds must not be smaller than
    its errors there (RMS of v / std at most 1 plus its chi-square sampling band)."""
    out = tmp_path / "spp"
    r = CliRunner().invoke(app, ["spp", str(NEX), "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert "120 of 120 epochs solved" in r.output
    g = read_gnss(out / "gnss.txt")
    assert len(g) == 120 and g.v_n is not None
    assert_near_the_phone_at_rest(g)
    s = json.loads((out / "summary.json").read_text())
    assert s["counts"]["solved"] == 120 and s["gps_week"] == 2132
    used = s["satellites_used_by_system"]
    assert set(used) == {"G", "C"} and used["G"] + used["C"] == s["counts"]["satellites_used"]
    assert s["inputs"]["reader_counts"]["city-start.nex"]["ephemerides"] == 19
    assert (out / "epochs.csv").read_text().splitlines()[0] == "gps_s,used,excluded,excluded_satellites,variance_factor,std_scale"
    # only the fixes whose own horizontal std is at most 3 m
    r = CliRunner().invoke(app, ["spp", str(NEX), "--out", str(tmp_path / "kept"), "--max-horizontal-std", "3"])
    assert r.exit_code == 0, r.output
    kept = read_gnss(tmp_path / "kept" / "gnss.txt")
    left = json.loads((tmp_path / "kept" / "summary.json").read_text())["counts"]["above_max_horizontal_std"]
    assert np.all(np.hypot(kept.std_ned_m[:, 0], kept.std_ned_m[:, 1]) <= 3.0 + 1e-6) and len(kept) + left == 120
    assert left == int(np.sum(np.hypot(g.std_ned_m[:, 0], g.std_ned_m[:, 1]) > 3.0))


def test_a_run_given_raw_gnss_says_to_make_fixes_first(tmp_path):
    from landnav.config import defaults
    from landnav.io.formats import file_readers
    _imu, gnss, _kinds, _notes = file_readers(defaults(readers_only=True))
    with pytest.raises(InputError, match="landnav spp"):
        gnss(NEX)


def test_inspect_describes_the_log():
    r = CliRunner().invoke(app, ["inspect", str(NEX)])
    assert r.exit_code == 0, r.output
    assert ("ephemerides decoded: C10, C14, C24, C25, C26, C33, E03, E05, E09, E24, E25, E31, G05, G07, G13, G15, "
            "G18, G28, G30") in r.output
    assert "GLONASS" in r.output


def test_spp_input_errors_are_one_line(tmp_path):
    """A RINEX navigation file as the observations, observations without navigation data, or a
    file that is no raw GNSS: each one error line naming the file (exit 2), no traceback."""
    nav = tmp_path / "brdc.nav"
    nav.write_text(f"{'     3.04           N: GNSS NAV DATA    M: MIXED':60}RINEX VERSION / TYPE\n{'':60}END OF HEADER\n")
    obs = tmp_path / "site.obs"
    obs.write_text(f"{'     3.04           OBSERVATION DATA    M: Mixed':60}RINEX VERSION / TYPE\n"
                   f"{'G    1 C1C':60}SYS / # / OBS TYPES\n{'':60}END OF HEADER\n"
                   "> 2020 11 21 14 30  0.0000000  0  1\nG05  21000000.000\n")
    text = tmp_path / "fixes.txt"
    text.write_text("345600.0 45.0 10.0 100.0 1 1 2\n")
    for args, said in (([str(nav)], "a RINEX navigation file: give it as --nav"),
                       ([str(obs)], "no navigation data"),
                       ([str(text)], "not a raw GNSS observation file")):
        r = CliRunner().invoke(app, ["spp", *args, "--out", str(tmp_path / "o")])
        assert r.exit_code == 2 and said in r.output and "Traceback" not in r.output, r.output
        assert r.output.count("error:") == 1
