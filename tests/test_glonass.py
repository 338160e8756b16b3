"""GLONASS broadcast ephemerides: RINEX 3 records read (UTC moved onto GPS time, km to m, the
channel), orbits integrated against cssrlib's (a test-only oracle) and against the closed form
of a Keplerian circle, and the single-point solution with GLONASS satellites in it."""


import numpy as np
import pytest

from landnav.gnss import glonass
from landnav.io.rinex_nav import read_rinex_nav
from oracles import require_cssrlib
from rinex_nav_text import field

OMEGA = glonass.OMEGA_E


def _state(raan: float, u: float, inc: float = np.radians(64.8), radius: float = 25_510_000.0):
    """A circular orbit's PZ-90 (rotating) position and velocity at toe."""
    n = np.sqrt(glonass.MU_M3_S2 / radius ** 3)
    cu, su, cr, sr, ci, si = np.cos(u), np.sin(u), np.cos(raan), np.sin(raan), np.cos(inc), np.sin(inc)
    r = radius * np.array([cr * cu - sr * su * ci, sr * cu + cr * su * ci, su * si])
    v = radius * n * np.array([-cr * su - sr * cu * ci, -sr * su + cr * cu * ci, cu * si])
    return r, v - np.cross([0.0, 0.0, OMEGA], r)


def _record(slot: int, when: tuple, r, v, acc=(1e-9, -2e-9, 3e-9), tau=-1.2e-5, gamma=1.8e-12, channel=-3,
            health=0.0) -> str:
    y, mo, d, h, mi, s = when
    head = f"R{slot:02d} {y:04d} {mo:02d} {d:02d} {h:02d} {mi:02d} {s:02d}" + field(-tau) + field(gamma) + field(45000.0)
    lines = [head]
    extra = (health, float(channel), 0.0)
    for k in range(3):
        lines.append("    " + field(r[k] / 1e3) + field(v[k] / 1e3) + field(acc[k]) + field(extra[k]))
    return "\n".join(lines) + "\n"


def _file(tmp_path, records: str, version: str = "3.04"):
    head = [f"{version:>9}{'':11}{'N: GNSS NAV DATA':20}{'R: GLONASS':20}RINEX VERSION / TYPE",
            f"{'    18':60}LEAP SECONDS", f"{'':60}END OF HEADER"]
    p = tmp_path / "glo.rnx"
    p.write_text("\n".join(head) + "\n" + records)
    return p


def test_records_read_on_gps_time(tmp_path):
    r, v = _state(0.4, 1.1)
    p = _file(tmp_path, _record(7, (2020, 11, 21, 14, 15, 0), r, v) + _record(8, (2020, 11, 21, 14, 15, 0), r, -v,
                                                                                 channel=250))
    nav = read_rinex_nav(p)
    g = nav.glonass
    assert list(g.sat) == ["R07", "R08"] and len(nav.ephemerides) == 0
    # 2020-11-21 14:15:00 UTC is GPS week 2132, 6 * 86400 + 51300 + 18 s
    assert g.toe_s[0] == 2132 * 604800 + 6 * 86400 + 51300 + 18
    assert np.allclose(g.pos_m[0], r, atol=1e-6) and np.allclose(g.vel_m_s[0], v, atol=1e-9)
    assert g.acc_m_s2[0] == pytest.approx([1e-6, -2e-6, 3e-6]) and g.tau_n_s[0] == pytest.approx(-1.2e-5)
    assert list(g.channel) == [-3, -6]               # 250 as written by some receivers: 250 - 256


def test_a_circle_without_j2_is_the_closed_form(monkeypatch):
    monkeypatch.setattr(glonass, "J2", 0.0)
    r, v = _state(0.4, 1.1)
    from landnav.ephemeris import GlonassEphemerides
    g = GlonassEphemerides(np.array(["R01"]), np.array([0.0]), r[None], v[None], np.zeros((1, 3)), np.zeros(1),
                           np.zeros(1), np.zeros(1, dtype=int), np.zeros(1))
    t = 900.0
    p, vel, _c, _d = glonass.states(g, np.array([t]))
    n = np.sqrt(glonass.MU_M3_S2 / 25_510_000.0 ** 3)
    r_t, _v = _state(0.4 - OMEGA * t, 1.1 + n * t)      # inertial motion seen from the turned frame
    assert np.linalg.norm(p[0] - r_t) < 1e-3
    fine, *_ = glonass.states(g, np.array([t]), max_step_s=1.0)
    assert np.linalg.norm(p[0] - fine[0]) < 1e-3


def test_orbits_equal_cssrlib(tmp_path, monkeypatch):
    """The same integration: cssrlib keeps the older ICD's gravity constant (3.9860044e14 against
    PZ-90.11's 3.986004418e14: 1 mm over 15 min), so the comparison takes its constants."""
    require_cssrlib()
    from cssrlib.gnss import rCST
    monkeypatch.setattr(glonass, "MU_M3_S2", rCST.MU_GLO)
    monkeypatch.setattr(glonass, "J2", rCST.J2_GLO)
    from cssrlib.ephemeris import geph2pos
    from cssrlib.gnss import Nav, gpst2time
    from cssrlib.rinex import rnxdec
    recs = "".join(_record(k + 1, (2020, 11, 21, 14, 15, 0), *_state(0.3 * k, 0.7 * k + 0.2), channel=k - 7)
                   for k in range(8))
    p = _file(tmp_path, recs)
    ours = read_rinex_nav(p).glonass
    nav = rnxdec().decode_nav(str(p), Nav())
    assert len(nav.geph) == len(ours) == 8
    for k, ge in enumerate(nav.geph):
        for dt_s in (-900.0, -300.0, 0.0, 450.0, 900.0):
            t = ours.toe_s[k] + dt_s
            week = int(t // 604800)
            theirs, vt, clk = geph2pos(gpst2time(week, t - week * 604800), ge, True, 60.0)
            p_, v_, c_, _d = glonass.states(ours.select([k]), np.array([t]))
            # both RK4 with steps of at most 60 s, cut differently (theirs 60 s and a remainder)
            assert np.linalg.norm(p_[0] - theirs) < 1e-4, (k, dt_s)
            assert np.linalg.norm(v_[0] - vt) < 1e-6
            assert c_[0] == pytest.approx(clk, abs=1e-15)


def test_a_fix_with_glonass_satellites_recovers_the_receiver():
    """GPS and GLONASS pseudoranges by the forward model (GLONASS at its channel's frequency, its
    clock 40 m apart from GPS's: the system time and inter-system bias): the fix recovers the
    receiver to 1 mm and both clocks."""
    import pymap3d

    from landnav.ephemeris import GlonassEphemerides
    from landnav.gnss import atmosphere, geometry, spp
    from test_spp import RX, T, K, _constellation, _observe
    gps = _constellation()
    sats, values = _observe(gps)
    keep = np.char.startswith(sats.astype(str), "G")
    sats, values = sats[keep], {c: v[keep] for c, v in values.items() if c in ("C1C", "S1C")}
    slots = [f"R{k + 1:02d}" for k in range(24)]
    st = [_state(2 * np.pi / 3 * (k // 8), 2 * np.pi / 8 * (k % 8) + 0.4 * (k // 8)) for k in range(24)]
    toe = np.full(24, T - 300.0)
    geph = GlonassEphemerides(np.array(slots), toe, np.array([s[0] for s in st]), np.array([s[1] for s in st]),
                              np.zeros((24, 3)), np.full(24, 2e-5), np.full(24, 1e-12), np.arange(24) % 14 - 7,
                              np.zeros(24))
    # the broadcast state is at toe: move it there from the circle's epoch (it is the state at toe by construction)
    lat, lon, h = pymap3d.ecef2geodetic(*RX, deg=False)
    arrival = T - 3000.0 / spp.C_M_S
    r_sats, r_pr = [], []
    for k in range(24):
        one = geph.select([k])
        tau = 0.07
        for _ in range(6):
            p, _v, clk, _d = glonass.states(one, np.array([arrival - tau]))
            r, los = geometry.ranges(p, RX)
            tau = r[0] / spp.C_M_S
        az, el = geometry.azimuth_elevation(lat, lon, los)
        if el[0] < np.radians(20.0):
            continue
        f = glonass.frequency_hz(one.channel)[0]
        delay = atmosphere.klobuchar_m(K, lat, lon, az, el, T % 604800) * (atmosphere.L1_HZ / f) ** 2 \
            + atmosphere.saastamoinen_m(lat, h, el)
        r_sats.append(slots[k])
        r_pr.append(r[0] + 3040.0 - spp.C_M_S * clk[0] + delay[0])
    assert len(r_sats) >= 4
    all_sats = np.concatenate([sats, r_sats])
    vals = {"C1C": np.concatenate([values["C1C"], r_pr]), "S1C": np.full(len(all_sats), 45.0)}
    s = spp.satellites(gps, T, all_sats, vals, np.arange(len(all_sats)), geph)
    assert set(s.system) == {"G", "R"}
    fix = spp.solve_epoch(s, T, K)
    assert fix is not None and not fix.excluded
    assert np.linalg.norm(fix.ecef_m - RX) < 1e-3
    assert fix.clock_m["R"] - fix.clock_m["G"] == pytest.approx(40.0, abs=1e-3)


def test_rinex_305s_fourth_line_and_merging(tmp_path):
    from landnav.ephemeris import merged
    r, v = _state(0.4, 1.1)
    rec = _record(7, (2020, 11, 21, 14, 15, 0), r, v)
    four = rec + "    " + field(0.0) + field(1e-9) + field(2.0) + field(0.0) + "\n"
    a = read_rinex_nav(_file(tmp_path, rec))
    (tmp_path / "b").mkdir()
    b = read_rinex_nav(_file(tmp_path / "b", four + _record(9, (2020, 11, 21, 14, 45, 0), r, v), version="3.05"))
    assert list(b.glonass.sat) == ["R07", "R09"]
    assert np.array_equal(b.glonass.pos_m[0], a.glonass.pos_m[0])
    both = merged(a, b)
    assert list(both.glonass.sat) == ["R07", "R09"]          # R07 given twice, kept once
