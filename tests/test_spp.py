"""Single-point positioning: a constellation built from broadcast-like elements, pseudoranges
made by the forward model from a known receiver, recovered; a reflected signal excluded; and a
real city drive (u-blox in Hong Kong) against its reference."""

from pathlib import Path

import numpy as np
import pymap3d
import pytest

from landnav.ephemeris import ELEMENTS, Ephemerides, Klobuchar
from landnav.gnss import atmosphere, geometry, orbits, spp
from rinex_nav_text import BDS_MEO, GPS

HK = Path(__file__).parents[2] / "shared" / "data" / "urbannav-tst-dev"
K = Klobuchar((9.3132e-09, 1.4901e-08, -5.9605e-08, -1.1921e-07), (88064.0, 49152.0, -131070.0, -327680.0))
RX = np.array(pymap3d.geodetic2ecef(22.30, 114.18, 10.0))      # Hong Kong
T = 2050 * 604800 + 561600.0 + 300.0


def _constellation():
    """30 GPS and 30 BeiDou MEOs, five to a plane in six planes each (a receiver sees about a
    third of them above 20 deg)."""
    sats, rows = [], []
    for k in range(60):
        base = GPS if k < 30 else BDS_MEO
        el = dict(base, omega0=base["omega0"] + (k % 6) * np.pi / 3 + (k >= 30) * 0.5,
                  m0=base["m0"] + (k // 6) * 2 * np.pi / 5 + 0.3 * (k % 6))
        sats.append(f"G{k + 1:02d}" if k < 30 else f"C{k - 30 + 6:02d}")
        rows.append(el)
    toe = np.array([2050 * 604800 + r["toe_sow_s"] if s[0] == "G" else (r["week"] + 1356) * 604800 + r["toe_sow_s"] + 14
                    for s, r in zip(sats, rows)])
    eph = Ephemerides(np.array(sats), toe, toe, {k: np.array([float(r.get(k, 0.0)) for r in rows]) for k in ELEMENTS})
    return eph


def _observe(eph, clock_m=(3000.0, 3015.0), fault=None):
    """Pseudoranges by the forward model: transmission time by iteration, range with Sagnac,
    satellite clock less its group delay, both atmosphere models; receiver clocks per system
    (the oscillator's 10 us and BeiDou's 15 m inter-system bias), the time tag the receiver's:
    the signals arrived 10 us before T."""
    sats, prs = [], []
    for k, s in enumerate(eph.sat):
        one = eph.select(np.array([k]))
        tau = 0.075
        arrival = T - clock_m[0] / spp.C_M_S
        for _ in range(5):
            p, clk = orbits.positions(one, np.array([arrival - tau]))
            r, los = geometry.ranges(p, RX)
            tau = r[0] / spp.C_M_S
        lat, lon, h = pymap3d.ecef2geodetic(*RX, deg=False)
        az, el = geometry.azimuth_elevation(lat, lon, los)
        if el[0] < np.radians(20.0):
            continue
        f = spp.SIGNALS[s[0]][3]
        delay = atmosphere.klobuchar_m(K, lat, lon, az, el, T % 604800) * (atmosphere.L1_HZ / f) ** 2 \
            + atmosphere.saastamoinen_m(lat, h, el)
        clock = clock_m[0] if s[0] == "G" else clock_m[1]
        pr = r[0] + clock - spp.C_M_S * (clk[0] - one.tgd_s[0]) + delay[0]
        sats.append(s)
        prs.append(pr + (80.0 if fault == s else 0.0))
    sats = np.array(sats)
    code = {"G": "C1C", "C": "C2I"}
    values = {c: np.array([pr if s[0] == sys else np.nan for s, pr in zip(sats, prs)]) for sys, c in code.items()}
    values |= {"S1C": np.full(len(sats), 45.0), "S2I": np.full(len(sats), 45.0)}
    return sats, values


def test_a_fix_recovers_the_receiver_and_its_clocks():
    eph = _constellation()
    sats, values = _observe(eph)
    assert len(sats) >= 8 and set(s[0] for s in sats) == {"G", "C"}
    s = spp.satellites(eph, T, sats, values, np.arange(len(sats)))
    fix = spp.solve_epoch(s, T, K)
    assert fix is not None and not fix.excluded
    assert np.linalg.norm(fix.ecef_m - RX) < 1e-3
    assert fix.clock_m["G"] == pytest.approx(3000.0, abs=1e-3) and fix.clock_m["C"] == pytest.approx(3015.0, abs=1e-3)


def test_a_reflected_signal_is_excluded():
    """One satellite 80 m long (a reflection): the test fails, it is excluded, and the fix is
    the receiver's again."""
    eph = _constellation()
    sats, _ = _observe(eph)
    bad = str(sats[3])
    sats, values = _observe(eph, fault=bad)
    s = spp.satellites(eph, T, sats, values, np.arange(len(sats)))
    fix = spp.solve_epoch(s, T, K)
    assert fix is not None and fix.excluded == [bad] and np.linalg.norm(fix.ecef_m - RX) < 1e-3


def test_the_robust_std_is_the_sum_of_leave_one_out_shifts():
    """Noise of 0.2-3 m std on the satellites (the weights say about 1 m for all): the closed-form HC3 is the
    sum of the squared shifts of the solution when each satellite is solved without, by
    solving again (to 1 %: the troposphere's change with the height, a millimetre a metre, is
    not in the Jacobian, so the shifts re-solved differ by some 0.1 %); the fix's std is scaled
    to its position trace, and the fix stays."""
    eph = _constellation()
    sats, values = _observe(eph)
    rng = np.random.default_rng(4)
    noise = rng.normal(size=len(sats)) * np.linspace(0.2, 3.0, len(sats))
    for c in ("C1C", "C2I"):
        values[c] = values[c] + noise
    s = spp.satellites(eph, T, sats, values, np.arange(len(sats)))
    systems = ["C", "G"]
    x, cov, v, H, var, _el = spp._wls(s, np.zeros(5), T, K, systems)
    shifts = []
    for i in range(len(sats)):
        use = np.arange(len(sats)) != i
        if min(np.sum(s.system[use] == c) for c in systems) < 2:
            continue
        shifts.append(x - spp._wls(spp._sub(s, use), x, T, K, systems)[0])
    assert len(shifts) == len(sats)
    loo = np.einsum("ni,nj->ij", shifts, shifts)
    np.testing.assert_allclose(spp.robust_covariance(cov, v, H, var), loo, rtol=1e-2, atol=1e-6)
    fix = spp.solve_epoch(s, T, K)
    assert fix is not None and not fix.excluded and np.linalg.norm(fix.ecef_m - x[:3]) < 1e-6
    assert fix.std_scale == pytest.approx(max(1.0, fix.variance_factor, np.trace(loo[:3, :3]) / np.trace(cov[:3, :3])),
                                          rel=1e-2)
    assert fix.std_scale > 1.5 * max(1.0, fix.variance_factor)     # the noise the weights miss
    np.testing.assert_allclose(fix.cov_m2, cov[:3, :3] * fix.std_scale, rtol=1e-9)


@pytest.mark.skipif(not (HK / "COM3_190428_124409.obs").exists(), reason="../shared/data (UrbanNav) is not here")
def test_a_city_drive_is_solved_in_the_right_place():
    """Every fix of the Hong Kong drive inside the reference's span is within 300 m of it
    (a wrong time scale, group delay or GEO turn puts fixes kilometres away)."""
    from landnav.io.rinex_nav import read_rinex_nav
    from landnav.io.rinex_obs import read_rinex_obs
    obs = read_rinex_obs(HK / "COM3_190428_124409.obs")
    nav = read_rinex_nav(HK / "hksc1180.19n", HK / "hksc1180.19b")
    gt = np.loadtxt(HK / "groundTruth_TST.csv", delimiter=",")
    gt_t = gt[:, 0] * 604800 + gt[:, 1]
    fixes, counts = spp.solve(obs, nav.ephemerides, nav.klobuchar["GPS"], obs.approx_position_ecef_m)
    assert counts["epochs"] == 1760 and counts["solved"] > 0
    n = 0
    for f in fixes:
        k = np.flatnonzero(np.abs(gt_t - f.time_s) < 0.01)
        if len(k):
            ned = pymap3d.ecef2ned(*f.ecef_m, gt[k[0], 2], gt[k[0], 3], gt[k[0], 4])
            assert np.hypot(ned[0], ned[1]) < 300.0
            n += 1
    assert n > 0


def test_the_velocity_from_doppler():
    """Dopplers made from a receiver moving at 12 m/s with a clock drift of 50 ns/s (and each
    satellite's velocity and drift): the fix's velocity is that motion."""
    eph = _constellation()
    sats, values = _observe(eph)
    v_rx = np.array([8.0, -9.0, 0.5])
    drift_m_s = 0.05e-6 * spp.C_M_S
    s = spp.satellites(eph, T, sats, values, np.arange(len(sats)))
    _r, los = geometry.ranges(s.pos, RX)
    sagnac = geometry.OMEGA_E / spp.C_M_S * (s.vel[:, 0] * RX[1] - s.vel[:, 1] * RX[0])
    rate = np.einsum("ij,ij->i", los, s.vel - v_rx) + drift_m_s - spp.C_M_S * s.drift + sagnac
    s.doppler_hz = -rate * s.freq_hz / spp.C_M_S
    s.cn0 = np.full(len(s.sat), 45.0)
    fix = spp.solve_epoch(s, T, K)
    spp.velocity(s, fix)
    np.testing.assert_allclose(fix.velocity_m_s, v_rx, atol=1e-6)
