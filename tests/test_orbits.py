"""Broadcast ephemerides read from RINEX 3 and turned into satellite positions and clocks:
against closed-form orbits, against cssrlib (an independent implementation; a test-only
oracle), and on a real station's navigation files."""

from pathlib import Path

import numpy as np
import pytest

from landnav.errors import DataWarning, InputError
from landnav.gnss import orbits
from landnav.io.rinex_nav import read_rinex_nav
from oracles import require_cssrlib
from rinex_nav_text import BDS_GEO, BDS_MEO, GAL, GPS, header, record

HK = Path(__file__).parents[2] / "shared" / "data" / "urbannav-tst-dev"
HK_NAV = [HK / "hksc1180.19n", HK / "hksc1180.19b"]
WHEN = {"G01": (2019, 4, 27, 12, 0, 0), "E11": (2019, 4, 27, 11, 50, 0), "C20": (2019, 4, 27, 11, 0, 0),
        "C01": (2019, 4, 27, 11, 0, 0)}
ELEMENTS = {"G01": GPS, "E11": GAL, "C20": BDS_MEO, "C01": BDS_GEO}


@pytest.fixture
def synthetic(tmp_path):
    p = tmp_path / "mixed.rnx"
    p.write_text(header() + "".join(record(s, WHEN[s], ELEMENTS[s]) for s in WHEN))
    return p


def _circular(**over):
    """One GPS record of a circular, unperturbed orbit (plus ``over``)."""
    el = {k: 0.0 for k in GPS} | {"sqrt_a": 5153.7, "i0": 0.96, "omega0": 1.0, "omega": 0.5, "m0": 0.3,
                                  "toe_sow_s": 7200.0, "week": 2050.0, "iode": 1.0} | over
    return el


def test_a_circular_orbit_is_the_closed_form(tmp_path):
    """e = 0 and no harmonic terms: radius A, argument of latitude M0 + omega + n tk, the node
    moving with the Earth's rate (IS-GPS-200 table 20-IV with every correction zero)."""
    el = _circular()
    p = tmp_path / "c.rnx"
    p.write_text(header("G") + record("G07", (2019, 4, 21, 2, 0, 0), el))
    eph = read_rinex_nav(p).ephemerides
    tk = np.array([-1800.0, 0.0, 2500.0])
    pos, clk = orbits.positions(eph.select(np.zeros(3, int)), eph.toe_s[0] + tk)
    a = el["sqrt_a"] ** 2
    u = el["m0"] + el["omega"] + np.sqrt(orbits.MU["G"] / a ** 3) * tk
    node = el["omega0"] - orbits.OMEGA_E["G"] * (tk + el["toe_sow_s"])
    i = el["i0"]
    want = np.column_stack([a * (np.cos(u) * np.cos(node) - np.sin(u) * np.cos(i) * np.sin(node)),
                            a * (np.cos(u) * np.sin(node) + np.sin(u) * np.cos(i) * np.cos(node)),
                            a * np.sin(u) * np.sin(i)])
    np.testing.assert_allclose(pos, want, atol=1e-6, rtol=0)
    np.testing.assert_array_equal(clk, 0.0)


def test_the_relativistic_clock_term_and_the_velocity():
    """F e sqrt(A) sin E at E = 90 deg (M = pi/2 - e), and velocities the derivative of the
    positions (a 1 s central difference of the same orbit: its truncation is below 1e-6 m/s)."""
    from landnav.ephemeris import ELEMENTS as NAMES, Ephemerides
    e = 0.02
    el = _circular(e=e, m0=np.pi / 2 - e)
    eph = Ephemerides(np.array(["G07"]), np.array([0.0]), np.array([0.0]),
                      {k: np.array([float(el.get(k, 0.0))]) for k in NAMES})
    _p, clk = orbits.positions(eph, np.array([0.0]))
    assert clk[0] == pytest.approx(-2 * np.sqrt(orbits.MU["G"]) * e * el["sqrt_a"] / orbits.C_M_S ** 2, rel=1e-12)
    t = np.array([100.0])
    _p, v, _c, _d = orbits.states(eph, t)
    p1, _ = orbits.positions(eph, t, 0.5)
    p0, _ = orbits.positions(eph, t, -0.5)
    np.testing.assert_allclose(v, p1 - p0, atol=1e-5, rtol=0)


def test_a_beidou_geo_stays_over_the_equator():
    """A geostationary BeiDou satellite (C01): broadcast in a frame inclined 5 deg, an orbit of
    inclination 5 deg about that frame's x axis turned back (BeiDou ICD 5.2.4.12) is equatorial
    and, with a period of a sidereal day, fixed in ECEF; the same elements as a MEO's move at
    hundreds of m/s."""
    from landnav.ephemeris import ELEMENTS as NAMES, Ephemerides
    el = BDS_GEO | {"omega_dot": 0.0, "e": 0.0, "crs": 0.0, "crc": 0.0, "cus": 0.0, "cuc": 0.0, "cis": 0.0, "cic": 0.0}
    el["i0"] = np.radians(5.0)
    el["sqrt_a"] = (orbits.MU["C"] / orbits.OMEGA_E["C"] ** 2) ** (1 / 6)   # a period of one sidereal day
    el["delta_n"] = 0.0
    # the node on the turn's axis, opposite x at toe, as the broadcast GEO elements put it (C01-C05
    # of Hong Kong's 2019-04-28 file: Omega0 - omega_e toe within 0.3 rad of pi, i0 5.7-6.5 deg)
    el["omega0"] = float(np.remainder(orbits.OMEGA_E["C"] * el["toe_sow_s"] + np.pi, 2 * np.pi))
    eph = Ephemerides(np.array(["C01"] * 5), np.zeros(5), np.zeros(5), {k: np.full(5, float(el.get(k, 0.0))) for k in NAMES})
    p, v, _c, _d = orbits.states(eph, np.linspace(-7200.0, 7200.0, 5))
    lat = np.degrees(np.arcsin(p[:, 2] / np.linalg.norm(p, axis=1)))
    assert np.abs(lat).max() < 0.01 and np.linalg.norm(v, axis=1).max() < 0.5
    meo = Ephemerides(np.array(["C20"] * 5), np.zeros(5), np.zeros(5), {k: np.full(5, float(el.get(k, 0.0))) for k in NAMES})
    pm, vm, _c, _d = orbits.states(meo, np.linspace(-7200.0, 7200.0, 5))
    assert np.linalg.norm(vm, axis=1).max() > 100


def test_the_reader_takes_what_the_file_says(synthetic):
    nav = read_rinex_nav(synthetic)
    e = nav.ephemerides
    assert sorted(e.sat) == sorted(WHEN) and nav.leap_seconds == 18
    assert nav.klobuchar["GPS"].alpha == (9.3132e-09, 1.4901e-08, -5.9605e-08, -1.1921e-07)
    g = np.flatnonzero(e.sat == "G01")[0]
    assert e.sqrt_a[g] == GPS["sqrt_a"] and e.tgd_s[g] == GPS["tgd_s"]
    assert e.toe_s[g] == 2050 * 604800 + GPS["toe_sow_s"] == e.toc_s[g]
    c = np.flatnonzero(e.sat == "C20")[0]
    # BDT: week 0 is GPS week 1356, 14 s behind GPS time; toc 11:00 BDT is toe
    assert e.toe_s[c] == (694 + 1356) * 604800 + BDS_MEO["toe_sow_s"] + 14 == e.toc_s[c]


def test_damage_is_counted_and_wrong_files_are_one_error(tmp_path, synthetic):
    text = synthetic.read_text().splitlines()
    text[7] = text[7][:30] + "x" + text[7][31:]          # a field of the first record's first orbit line
    bad = tmp_path / "bad.rnx"
    bad.write_text("\n".join(text) + "\n")
    with pytest.warns(DataWarning, match="navigation records damaged"):
        nav = read_rinex_nav(bad)
    assert len(nav.ephemerides) == 3
    glonass2 = tmp_path / "old.g"          # RINEX 2's GLONASS navigation type
    glonass2.write_text(f"{'     2.11':9}{'':11}{'G: GLONASS NAV DATA':40}RINEX VERSION / TYPE\n")
    with pytest.raises(InputError, match="RINEX 2.11 file of type 'G'"):
        read_rinex_nav(glonass2)
    with pytest.raises(InputError, match="not a RINEX file"):
        read_rinex_nav(_plain(tmp_path))


def _plain(tmp_path):
    p = tmp_path / "plain.txt"
    p.write_text("345600.0 1 2 3\n")
    return p


def _against_cssrlib(files):
    """The largest position (m) and clock (m) differences from cssrlib over every GPS, Galileo
    and BeiDou record at five times from toe - 1 h to toe + 1 h, and of our velocity from
    cssrlib's positions 1 ms either side differenced (m/s)."""
    from cssrlib.ephemeris import eph2pos
    from cssrlib.gnss import Nav, sat2id, timeadd
    from cssrlib.rinex import rnxdec
    nav, dec = Nav(), rnxdec()
    for f in files:
        nav = dec.decode_nav(str(f), nav, append=True)
    ours = read_rinex_nav(*files).ephemerides
    dp = dc = dv = 0.0
    n = 0
    for eph in nav.eph:
        sid = sat2id(eph.sat)
        toe = eph.toe.time + eph.toe.sec - 315964800.0       # cssrlib's time: Unix seconds of GPS time
        k = np.flatnonzero((ours.sat == sid) & (np.abs(ours.toe_s - toe) < 1e-3) & (ours.iode == eph.iode))
        assert len(k) == 1, sid
        for dt_s in (-3600.0, -600.0, 0.0, 900.0, 3600.0):
            rs, dts = eph2pos(timeadd(eph.toe, dt_s), eph)
            r1 = eph2pos(timeadd(eph.toe, dt_s + 1e-3), eph)[0]
            r0 = eph2pos(timeadd(eph.toe, dt_s - 1e-3), eph)[0]
            p, clk = orbits.positions(ours.select(k), np.array([toe]), dt_s)
            _p, v, _c, _d = orbits.states(ours.select(k), np.array([toe + dt_s]))
            dp = max(dp, float(np.linalg.norm(p[0] - rs)))
            dc = max(dc, abs(float(clk[0] - dts)) * orbits.C_M_S)
            dv = max(dv, float(np.linalg.norm(v[0] - (r1 - r0) / 2e-3)))
            n += 1
    return n, dp, dc, dv, len(ours)


def test_positions_and_clocks_equal_cssrlibs(synthetic):
    """Every system's record (GPS, Galileo, a BeiDou MEO and GEO): positions within 1 mm, clocks
    within 1 mm of range, velocities within 1 mm/s (cssrlib's positions differenced: its own
    velocities leave out the GEO's turn)."""
    require_cssrlib()
    n, dp, dc, dv, _ = _against_cssrlib([synthetic])
    assert n == 20 and dp < 1e-3 and dc < 1e-3 and dv < 1e-3, (dp, dc, dv)


@pytest.mark.skipif(not HK_NAV[0].exists(), reason="../shared/data (UrbanNav) is not here")
def test_a_stations_navigation_files_equal_cssrlibs():
    """Hong Kong's station files of 2019-04-28 (GPS and BeiDou, merged): every record cssrlib
    reads is ours too, its states within 1 mm."""
    require_cssrlib()
    n, dp, dc, dv, ours = _against_cssrlib(HK_NAV)
    assert n > 2500 and ours == 557 and dp < 1e-3 and dc < 1e-3 and dv < 1e-3, (n, dp, dc, dv)


def test_inspect_describes_a_navigation_file(synthetic):
    """`landnav inspect` names what a navigation file holds: records per system, satellites,
    the header's ionosphere and leap seconds."""
    from typer.testing import CliRunner

    from landnav.cli import app
    from landnav.io.inspect import inspect_file
    info = inspect_file(synthetic)
    assert info["records"] == {"C": 2, "E": 1, "G": 1} and info["satellites"] == 4 and info["leap_seconds"] == 18
    r = CliRunner().invoke(app, ["inspect", str(synthetic)])
    assert r.exit_code == 0 and "1 GPS, 1 Galileo, 2 BeiDou" in r.output.replace("\n", " "), r.output


@pytest.mark.skipif(not HK_NAV[0].exists(), reason="../shared/data (UrbanNav) is not here")
def test_a_beidou_headers_leap_seconds_are_gps_minus_utc():
    """The station's BeiDou file says 4 (BDT - UTC, its week a BDT week, no time system named),
    its GPS file 18: both are GPS - UTC 18 s on 2019-04-28."""
    assert read_rinex_nav(HK_NAV[1]).leap_seconds == read_rinex_nav(HK_NAV[0]).leap_seconds == 18


def test_a_rinex2_gps_file_reads_as_its_rinex3_twin(tmp_path):
    """The same GPS record written in RINEX 2.11 and 3.04: the same elements, times and
    positions; the header's ION ALPHA / BETA as the Klobuchar parameters."""
    from rinex_nav_text import header_v2, record_v2
    v2, v3 = tmp_path / "g.19n", tmp_path / "g.rnx"
    v2.write_text(header_v2() + record_v2(1, WHEN["G01"], GPS))
    v3.write_text(header("G") + record("G01", WHEN["G01"], GPS))
    a, b = read_rinex_nav(v2), read_rinex_nav(v3)
    assert list(a.ephemerides.sat) == ["G01"] and a.leap_seconds == 18
    assert a.ephemerides.toe_s[0] == b.ephemerides.toe_s[0] and a.ephemerides.toc_s[0] == b.ephemerides.toc_s[0]
    for k in ("sqrt_a", "e", "m0", "omega0", "tgd_s", "af0", "af1"):
        assert getattr(a.ephemerides, k)[0] == getattr(b.ephemerides, k)[0], k
    assert a.klobuchar["GPS"].alpha == (0.9313e-08, 0.1490e-07, -0.5960e-07, -0.1192e-06)
    assert a.klobuchar["GPS"].beta[3] == -0.3277e6
