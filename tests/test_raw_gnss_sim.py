"""The raw GNSS simulator against what it must be: its exact geometry (the range solved with the
Earth turning through the travel time) against the single-point solution's first-order Sagnac
model, the noise it says against the solution's std (chi-square), its clock against its
random-walk model, masking and reflection by scene, and its RINEX files read back."""

import numpy as np
import pymap3d
import pytest
from scipy.stats import chi2
from typer.testing import CliRunner

from landnav import sim
from landnav.cli import app
from landnav.gnss import fixes as fx
from landnav.gnss import geometry
from landnav.gnss import spp
from landnav.io.rinex_nav import read_rinex_nav
from landnav.io.rinex_obs import read_rinex_obs
from landnav.io.rinex_write import write_rinex_nav, write_rinex_obs
from landnav.sim import raw_gnss as rg
from landnav.sim.constellation import walker

C = 299792458.0


@pytest.fixture(scope="module")
def drive():
    s = sim.simulate("straight", "tactical", seed=1, rate_hz=50)
    t0 = s.truth.week * 604800.0 + s.truth.time_s[0]
    return s, walker("GEC", t0, t0 + s.truth.time_s[-1] - s.truth.time_s[0], np.random.default_rng(2))


def _solve(r, eph, smooth_s=0.0):
    """The single-point fixes, the code unsmoothed unless asked (the estimator's own tests)."""
    f, _c = spp.solve(r.observations, eph, rg.KLOBUCHAR, smooth_s=smooth_s)
    k = np.searchsorted(r.epoch_gps_s, np.round([fx.fix_time_s(x) for x in f], 3))
    return f, k


def _ned(f, r, k):
    ecef = np.array([x.ecef_m for x in f])
    true = r.antenna_ecef_m[k]
    lat, lon, _h = pymap3d.ecef2geodetic(*true.T, deg=False)
    R = fx.c_en(lat, lon)
    return np.einsum("nij,nj->ni", R, ecef - true), R


def test_without_errors_the_solution_is_the_truth(drive):
    """No atmosphere missed, multipath or noise, the receiver clock on: position and clock to a
    millimetre (the solution's Sagnac term is first order: 1e-3 m), the fix's time the true time,
    the velocity to a few mm/s (the Doppler model's approximations)."""
    s, eph = drive
    r = rg.simulate_raw(s.truth, eph, seed=3, errors=rg.RawErrors(0.0, 0.0, (0.0, 0.0), False, True))
    f, k = _solve(r, eph)
    assert len(f) == len(r.epoch_gps_s)
    assert np.abs(np.array([x.ecef_m for x in f]) - r.antenna_ecef_m[k]).max() < 1e-3
    assert np.abs(np.array([x.clock_m["G"] for x in f]) - r.clock_m[k]).max() < 1e-3
    assert np.abs(np.array([fx.fix_time_s(x) for x in f]) - r.epoch_gps_s[k]).max() < 1e-6
    assert np.abs(np.array([x.velocity_m_s for x in f]) - r.antenna_velocity_ecef_m_s[k]).max() < 5e-3
    assert np.abs(r.clock_m).max() > 1e3            # the clock was there to remove (up to 1 ms)


def test_the_carrier_is_the_codes_path_with_whole_cycles(drive):
    """No errors but the clock: lambda L - C = lambda N - c TGD - 2 I (the ionosphere advances the
    phase as it delays the code; I the Klobuchar delay on the satellite's line of sight), N a
    whole number, the same along a track; through a tunnel every track starts again, its
    loss-of-lock flag set and a new N."""
    from landnav.gnss import orbits
    s, eph = drive
    r = rg.simulate_raw(s.truth, eph, seed=3, errors=rg.RawErrors(0.0, 0.0, (0.0, 0.0), False, True),
                        scenes=[rg.tunnel(20.0, 30.0)], carrier=True)
    o = r.observations
    tags = r.epoch_gps_s + r.clock_m / C
    cycles, sats, slips, times = [], [], [], []
    for t in np.unique(o.time_s):
        rows = np.flatnonzero(o.time_s == t)
        ep = int(np.argmin(np.abs(tags - t)))
        sv = spp.satellites(eph, r.epoch_gps_s[ep], o.sat, o.values, rows)
        _rng, los = geometry.ranges(sv.pos, r.antenna_ecef_m[ep])
        lat, lon, h = pymap3d.ecef2geodetic(*r.antenna_ecef_m[ep], deg=False)
        az, el = geometry.azimuth_elevation(lat, lon, los)
        iono, _trop = spp.atmosphere_m(rg.KLOBUCHAR, lat, lon, h, az, el, r.epoch_gps_s[ep], sv.freq_hz)
        for j, name in enumerate(sv.sat):
            i = rows[list(o.sat[rows]).index(name)]
            code = spp.SIGNALS[name[0]][0]
            lam = C / sv.freq_hz[j]
            tgd = eph.tgd_s[orbits.usable(eph, str(name), r.epoch_gps_s[ep])]
            cycles.append((lam * o.values["L" + code[1:]][i] - o.values[code][i] + C * tgd + 2 * iono[j]) / lam)
            sats.append(str(name))
            slips.append(int(o.lli["L" + code[1:]][i]) & 1)
            times.append(t)
    cycles, sats, slips, times = np.array(cycles), np.array(sats), np.array(slips), np.array(times)
    assert np.abs(cycles - np.round(cycles)).max() < 0.01
    after = times > tags[0] + 30.0
    for name in set(sats):
        m = sats == name
        n = np.round(cycles[m])
        starts = np.flatnonzero(slips[m])
        assert starts[0] == 0 and (np.diff(n)[slips[m][1:] == 0] == 0).all()     # one N a track
        if (m & after).any() and (m & ~after).any():
            assert len(starts) == 2                                             # and a new one after the tunnel


def test_the_carrier_reads_back_from_rinex(drive, tmp_path):
    """The carrier to RINEX's 0.001 cycles and its loss-of-lock flags, as written."""
    s, eph = drive
    r = rg.simulate_raw(s.truth, eph, seed=3, scenes=[rg.tunnel(20.0, 30.0)], carrier=True)
    write_rinex_obs(tmp_path / "obs.rnx", r.observations)
    o = read_rinex_obs(tmp_path / "obs.rnx")
    for c, flags in r.observations.lli.items():
        assert np.nanmax(np.abs(o.values[c] - r.observations.values[c])) <= 5e-4
        assert np.array_equal(o.lli[c] & 1, flags & 1) and (flags & 1).any(), c


def test_white_noise_matches_the_solutions_std(drive, monkeypatch):
    """Noise only (the C/N0 model both use), the solution's atmosphere-error terms off: the
    position errors over their std have a mean square within the chi-square band of the epochs
    (0.1 % each side, per axis)."""
    s, eph = drive
    monkeypatch.setattr(spp, "IONO_MISS", 0.0)
    monkeypatch.setattr(spp, "TROP_ZENITH_M", 0.0)
    r = rg.simulate_raw(s.truth, eph, seed=4, errors=rg.RawErrors(0.0, 0.0, (0.0, 0.0), True, True))
    f, k = _solve(r, eph)
    dn, R = _ned(f, r, k)
    factor = np.array([x.std_scale for x in f])
    # the fix's own covariance, before its inflation (cov_m2 is it times std_scale)
    cov = R @ (np.array([x.cov_m2 for x in f]) / factor[:, None, None]) @ np.transpose(R, (0, 2, 1))
    z2 = dn ** 2 / np.diagonal(cov, axis1=1, axis2=2)
    n = len(z2)
    lo, hi = chi2.ppf(0.001, n) / n, chi2.ppf(0.999, n) / n
    for axis in range(3):
        assert lo < np.mean(z2[:, axis]) < hi, axis
    # the std written is never below that (the inflation where the residuals say more)
    assert np.all(factor >= 1.0) and np.any(factor > 1.0)


def test_doppler_smoothing_averages_the_code_noise_down(drive):
    """White code noise only: smoothing over 100 s (Doppler noise 0.03 m/s) leaves the horizontal
    error at most half the unsmoothed (the noise of n epochs averaged falls as 1/sqrt(n); the
    first epochs of each track are less smoothed), and without noise it moves no fix by more
    than 0.5 m: the range change is the Doppler integrated by trapezoids at 1 Hz, whose error
    is the range's third derivative times dt^3 / 12 (decimetres under the braking car's jerk),
    against metres of code noise removed."""
    s, eph = drive
    r = rg.simulate_raw(s.truth, eph, seed=8, errors=rg.RawErrors(0.0, 0.0, (0.0, 0.0), True, True))
    rms = []
    for smooth in (0.0, 100.0):
        f, k = _solve(r, eph, smooth)
        dn, _R = _ned(f, r, k)
        rms.append(np.sqrt(np.mean(dn[60:, 0] ** 2 + dn[60:, 1] ** 2)))
    assert rms[1] < 0.5 * rms[0]
    exact = rg.simulate_raw(s.truth, eph, seed=8, errors=rg.RawErrors(0.0, 0.0, (0.0, 0.0), False, True))
    f, k = _solve(exact, eph, 100.0)
    assert np.abs(np.array([x.ecef_m for x in f]) - exact.antenna_ecef_m[k]).max() < 0.5


def test_a_loss_of_lock_does_not_restart_the_doppler_smoothing(drive):
    """The carrier's loss-of-lock flag set on every tenth row: the Doppler, which a cycle slip
    leaves whole, carries the smoothing on, so the smoothed code is as without the flags."""
    from dataclasses import replace

    from landnav.gnss.smoothing import doppler_smoothed
    s, eph = drive
    r = rg.simulate_raw(s.truth, eph, seed=8, carrier=True)
    flagged = {c: np.where(np.arange(len(v)) % 10 == 5, 1, v).astype(np.int8) for c, v in r.observations.lli.items()}
    plain, _ = doppler_smoothed(replace(r.observations, lli={c: np.zeros_like(v) for c, v in flagged.items()}))
    slips, counts = doppler_smoothed(replace(r.observations, lli=flagged))
    assert counts["restarts"] == 0
    for c in ("C1C", "C2I"):
        assert np.array_equal(slips.values[c], plain.values[c], equal_nan=True)
        assert not np.array_equal(slips.values[c], r.observations.values[c], equal_nan=True)     # it smoothed


def test_the_clock_walks_as_its_allan_coefficients_say(drive):
    s, eph = drive
    r = rg.simulate_raw(s.truth, eph, seed=5)
    d = np.diff(r.drift_m_s)
    q = C ** 2 * 2 * np.pi ** 2 * rg.H_2           # (m/s)^2 per second, steps of 1 s
    n = len(d)
    assert chi2.ppf(0.001, n) / n < np.mean(d ** 2) / q < chi2.ppf(0.999, n) / n


def test_scenes_mask_and_reflect(drive):
    s, eph = drive
    span = s.truth.time_s[-1] - s.truth.time_s[0]
    scenes = [rg.tunnel(20, 40), rg.city_canyon(60, 120), rg.orchard(150, 190)]
    r = rg.simulate_raw(s.truth, eph, seed=6, scenes=scenes)
    seen = rg.satellites_seen(r)
    rel = r.epoch_gps_s - r.epoch_gps_s[0]
    open_sky = (rel < 20) | ((rel >= 40) & (rel < 60)) | ((rel >= 120) & (rel < 150)) | (rel >= 190)
    assert span > 190
    assert seen[(rel >= 20) & (rel < 40)].max() == 0
    assert seen[(rel >= 150) & (rel < 190)].max() < seen[open_sky].min()
    assert seen[(rel >= 60) & (rel < 120)].max() < seen[open_sky].min()
    # reflections only in the canyon, delayed (the extra path is positive), 8 dB weaker
    o = r.observations
    t_true = o.time_s - np.interp(o.time_s, r.epoch_gps_s + r.clock_m / C, r.clock_m) / C
    in_canyon = (t_true - r.epoch_gps_s[0] >= 60) & (t_true - r.epoch_gps_s[0] < 120)
    assert r.reflected.any() and not r.reflected[~in_canyon].any()
    clean = rg.simulate_raw(s.truth, eph, seed=6, scenes=scenes, errors=rg.EXACT)
    assert np.all(clean.error_m[clean.reflected] > 0)
    assert np.median(r.error_m[r.reflected]) > 5 * np.median(np.abs(r.error_m[~r.reflected]))
    sat = o.sat.astype(str)
    g = np.char.startswith(sat, "G")
    assert np.all(o.values["S1C"][g & r.reflected] < 40.0 + 1e-9)     # 32 + 16 sin(el) - 8 <= 40


def test_rinex_files_read_back(drive, tmp_path):
    s, eph = drive
    r = rg.simulate_raw(s.truth, eph, seed=7)
    write_rinex_obs(tmp_path / "obs.rnx", r.observations)
    write_rinex_nav(tmp_path / "nav.rnx", eph, {"GPS": rg.KLOBUCHAR}, 18)
    o = read_rinex_obs(tmp_path / "obs.rnx")
    assert (o.sat == r.observations.sat).all()
    assert np.abs(o.time_s - r.observations.time_s).max() < 1e-6          # F11.7 seconds
    for c, v in r.observations.values.items():
        assert np.array_equal(np.isnan(o.values[c]), np.isnan(v))
        assert np.nanmax(np.abs(o.values[c] - v)) <= 5e-4 + 1e-9          # F14.3
    nav = read_rinex_nav(tmp_path / "nav.rnx")
    back = nav.ephemerides
    order = np.lexsort((eph.toe_s, eph.sat))
    assert (back.sat == eph.sat[order]).all() and np.array_equal(back.toe_s, eph.toe_s[order])
    assert np.array_equal(back.toc_s, eph.toc_s[order])
    for name, v in eph.elements.items():
        assert np.allclose(back.elements[name], v[order], rtol=1e-12, atol=1e-20, equal_nan=True), name
    assert nav.leap_seconds == 18 and nav.klobuchar["GPS"].alpha[0] == pytest.approx(rg.KLOBUCHAR.alpha[0], rel=1e-4)


def test_simulate_command_writes_raw_gnss_that_spp_solves(tmp_path):
    out = tmp_path / "sim"
    r = CliRunner().invoke(app, ["simulate", "--scenario", "straight", "--grade", "tactical", "--imu-rate", "50",
                                 "--out", str(out), "--raw-gnss", "GE", "--scene", "tunnel:40:60"])
    assert r.exit_code == 0, r.output
    truth = np.loadtxt(out / "raw_truth.csv", delimiter=",", skiprows=1)
    rel = truth[:, 0] - truth[0, 0]
    assert truth[(rel >= 40) & (rel < 60), -1].max() == 0
    fixes = np.loadtxt(out / "gnss.txt")
    assert not np.any((fixes[:, 0] - fixes[0, 0] >= 40.5) & (fixes[:, 0] - fixes[0, 0] < 59.5))
    r = CliRunner().invoke(app, ["spp", str(out / "obs.rnx"), "--nav", str(out / "nav.rnx"), "--out", str(out / "spp")])
    assert r.exit_code == 0, r.output
    g = np.loadtxt(out / "spp" / "gnss.txt")
    assert len(g) == int((truth[:, -1] >= 5).sum())
    bad = CliRunner().invoke(app, ["simulate", "--out", str(tmp_path / "x"), "--raw-gnss", "G", "--scene", "forest:1:2"])
    assert bad.exit_code == 2 and "KIND one of orchard, city, tunnel" in bad.output
    bad = CliRunner().invoke(app, ["simulate", "--out", str(tmp_path / "x"), "--carrier"])
    assert bad.exit_code == 2 and "--carrier needs --raw-gnss" in bad.output


def test_simulate_command_writes_the_carrier_on_request(tmp_path):
    out = tmp_path / "sim"
    r = CliRunner().invoke(app, ["simulate", "--scenario", "straight", "--grade", "tactical", "--imu-rate", "50",
                                 "--out", str(out), "--raw-gnss", "GC", "--carrier"])
    assert r.exit_code == 0, r.output
    o = read_rinex_obs(out / "obs.rnx")
    assert np.isfinite(o.values["L1C"][np.char.startswith(o.sat, "G")]).all()
    assert np.isfinite(o.values["L2I"][np.char.startswith(o.sat, "C")]).all()
