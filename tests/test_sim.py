"""The simulator: truth geometry, sensor error statistics, GNSS, reproducibility."""

import math

import numpy as np
import pytest

from landnav import sim
from landnav.sim import earth
from landnav.sim.motion import Profile, accelerate, cruise, decelerate, hill, stand, turn
from landnav.sim.sensors import GRADES, Grade, apply_errors
from landnav.units import DEG, DEG_PER_H, DEG_PER_SQRT_H, G0_M_S2, M_S_PER_SQRT_H


def test_profile_closed_forms():
    p = Profile([stand(1), accelerate(4, 36.0), cruise(10), turn(5, 90), hill(8, 3.0), decelerate(4), stand(1)],
                0.01, heading_deg=0.0)
    t = np.array([0.5, 3.0, 5.0, 10.0, 20.0, 24.0, 33.0])
    k = p.evaluate(t)
    # accelerating 0 -> 10 m/s over 4 s with a raised-cosine acceleration: v(2 s) = 5 m/s, a = 5 m/s^2 peak
    assert k["v"][1] == pytest.approx(5.0, abs=1e-12) and k["v_dot"][1] == pytest.approx(5.0, abs=1e-12)
    assert k["v"][2] == 10.0 and k["v_dot"][2] == 0.0
    assert k["psi"][4] == pytest.approx(math.pi / 2, abs=1e-12)          # after the turn
    assert k["theta"][5] == pytest.approx(3.0 * DEG, abs=1e-12)          # mid-hill: the full grade
    assert k["v"][6] == 0.0 and k["psi_dot"][6] == 0.0
    with pytest.raises(ValueError, match="decelerate first"):
        Profile([accelerate(2, 10), stand(1)], 0.01)


def test_straight_scenario_runs_are_the_stated_lengths():
    s = sim.simulate("straight", "perfect", rate_hz=100.0)
    v = np.linalg.norm(s.truth.v_n, axis=1)
    moving = v > 1e-9
    edges = np.flatnonzero(np.diff(moving.astype(int)))
    starts, ends = edges[::2] + 1, edges[1::2] + 1
    dist = [np.sum(v[a:b]) * 0.01 for a, b in zip(starts, ends)]
    np.testing.assert_allclose(dist, np.arange(10, 101, 10), rtol=2e-3)
    # one straight road: heading constant, height constant
    assert np.ptp(s.truth.rpy_rad[:, 2]) == 0.0 and np.ptp(s.truth.height_m) < 1e-9


def test_truth_position_agrees_with_a_local_ned_integration(city_perfect):
    """Latitude and longitude from the simulator against pymap3d's geodetic-to-NED of the
    integrated north/east velocity over the first km (curvature negligible there)."""
    import pymap3d
    s = city_perfect
    t, v = s.truth.time_s, s.truth.v_n
    dt = np.diff(t)
    disp = np.concatenate(([[0, 0, 0]], np.cumsum(0.5 * (v[1:] + v[:-1]) * dt[:, None], axis=0)))
    k = np.searchsorted(np.linalg.norm(disp[:, :2], axis=1), 1000.0)
    n, e, d = pymap3d.geodetic2ned(s.truth.lat_rad[k], s.truth.lon_rad[k], s.truth.height_m[k],
                                   s.truth.lat_rad[0], s.truth.lon_rad[0], s.truth.height_m[0], deg=False)
    np.testing.assert_allclose([n, e, d], disp[k], atol=0.15)  # ~ the arc/chord curvature term


def test_hills_return_to_level_and_the_city_loop_heights(city_perfect):
    s = city_perfect
    assert np.abs(s.truth.rpy_rad[:, 1]).max() == pytest.approx(3.0 * DEG, rel=1e-3)
    assert s.truth.rpy_rad[-1, 1] == 0.0 and (s.truth.rpy_rad[:, 0] == 0).all()


def _static_noise(grade, n=400_000, dt=0.005, seed=7):
    zeros = np.zeros((n, 3))
    return apply_errors(grade, zeros, zeros, np.full(n, dt), np.random.default_rng(seed))


@pytest.mark.parametrize("name", [g for g in GRADES if GRADES[g].arw_dpsh > 0])
def test_noise_statistics_match_arw_and_vrw_within_5_percent(name):
    g = GRADES[name]
    dt = 0.005
    dtheta, dv, _ = _static_noise(g, dt=dt)
    # first differences remove constant and slowly varying bias; white noise doubles its variance
    arw = np.std(np.diff(dtheta, axis=0), axis=0) / math.sqrt(2 * dt) / DEG_PER_SQRT_H
    vrw = np.std(np.diff(dv, axis=0), axis=0) / math.sqrt(2 * dt) / M_S_PER_SQRT_H
    np.testing.assert_allclose(arw, g.arw_dpsh, rtol=0.05)
    np.testing.assert_allclose(vrw, g.vrw_mpsph, rtol=0.05)


def test_constant_bias_scale_factor_and_misalignment_are_applied():
    g = Grade("t", "test", gyro_bias_dph=100.0, gyro_scale_ppm=1000.0, gyro_misalign_deg=0.1,
              accel_bias_mg=5.0, accel_scale_ppm=2000.0)
    n, dt = 1000, 0.01
    true_th = np.tile([0.01, -0.02, 0.03], (n, 1))
    true_dv = np.tile([0.0, 0.0, -0.098], (n, 1))
    th, dv, r = apply_errors(g, true_th, true_dv, np.full(n, dt), np.random.default_rng(1))
    m = np.eye(3) + np.diag(r.gyro_scale) + r.gyro_misalign
    np.testing.assert_allclose(th, true_th @ m.T + r.gyro_bias_rad_s * dt, rtol=1e-12)
    np.testing.assert_allclose(dv, true_dv * (1 + r.accel_scale) + r.accel_bias_m_s2 * dt, rtol=1e-12)
    assert np.all(np.abs(r.gyro_bias_rad_s) < 5 * 100 * DEG_PER_H) and np.any(r.gyro_misalign != 0)


def test_gauss_markov_instability_has_its_std_and_correlation():
    g = Grade("gm", "test", gyro_instability_dph=10.0, gyro_corr_time_s=2.0)
    _th, _dv, r = _static_noise(g, n=200_000, dt=0.01)
    b = r.gyro_bias_gm_rad_s / DEG_PER_H
    assert np.std(b) == pytest.approx(10.0, rel=0.05)
    lag = 200  # 2 s = tau: correlation 1/e
    c = np.mean([np.corrcoef(b[:-lag, i], b[lag:, i])[0, 1] for i in range(3)])
    assert c == pytest.approx(math.exp(-1), abs=0.05)


def test_saturation_and_quantization():
    g = Grade("q", "test", gyro_range_dps=100.0, gyro_lsb_rad=1e-4, accel_range_g=2.0)
    n, dt = 500, 0.01
    th = np.zeros((n, 3)); th[:, 2] = np.linspace(0, 3.0 * dt, n)       # 0..172 deg/s
    dv = np.zeros((n, 3)); dv[:, 0] = 3 * G0_M_S2 * dt                  # 3 g
    th_m, dv_m, r = apply_errors(g, th, dv, np.full(n, dt), np.random.default_rng(0))
    assert np.abs(th_m[:, 2]).max() <= 100 * DEG * dt + 1e-4 and np.abs(dv_m[:, 0]).max() <= 2 * G0_M_S2 * dt
    assert r.saturated_accel == n and 0 < r.saturated_gyro < n
    assert np.allclose(th_m / 1e-4, np.round(th_m / 1e-4))           # whole LSBs
    # the running sum stays within one LSB of the (clipped) true sum: nothing lost
    clipped = np.clip(th[:, 2], -100 * DEG * dt, 100 * DEG * dt)
    assert np.abs(np.cumsum(th_m[:, 2]) - np.cumsum(clipped)).max() <= 0.5e-4 + 1e-12


def test_gnss_lever_arm_outages_outliers_and_seeds():
    kw = dict(rate_hz=100.0, gnss_std_ned_m=(1e-9, 1e-9, 1e-9), lever_arm_b_m=(1.0, 0.5, -1.5),
              outages_s=[(40.0, 60.0)], n_outliers=3)
    s = sim.simulate("straight", "perfect", 3, **kw)
    t_rel = s.gnss.time_s - s.truth.time_s[0]
    assert not ((t_rel >= 40) & (t_rel < 60)).any() and len(s.gnss) == int(s.info["duration_s"]) + 1 - 20
    # antenna offset: heading 30 deg, level: the arm rotated by yaw, up 1.5 m
    k = np.searchsorted(s.truth.time_s, s.gnss.time_s)
    rm, rn = earth.radii(s.truth.lat_rad[k])
    dn = (s.gnss.lat_rad - s.truth.lat_rad[k]) * (rm + s.truth.height_m[k])
    de = (s.gnss.lon_rad - s.truth.lon_rad[k]) * (rn + s.truth.height_m[k]) * np.cos(s.truth.lat_rad[k])
    dh = s.gnss.height_m - s.truth.height_m[k]
    y = 30 * DEG
    off = np.array([math.cos(y) * 1.0 - math.sin(y) * 0.5, math.sin(y) * 1.0 + math.cos(y) * 0.5])
    jumps = np.hypot(dn - off[0], de - off[1])
    assert (jumps > 4.9).sum() == 3                                  # the three outliers, 5-50 m
    clean = jumps < 1e-6
    assert clean.sum() == len(s.gnss) - 3 and np.allclose(dh[clean], 1.5, atol=1e-6)
    again = sim.simulate("straight", "perfect", 3, **kw)
    np.testing.assert_array_equal(again.gnss.lat_rad, s.gnss.lat_rad)
    other = sim.simulate("straight", "perfect", 4, **kw)
    assert not np.array_equal(other.gnss.lat_rad, s.gnss.lat_rad)


def test_same_seed_same_imu_and_the_info_records_the_draws():
    a = sim.simulate("static", "mems-automotive", 11, duration_s=5.0)
    b = sim.simulate("static", "mems-automotive", 11, duration_s=5.0)
    np.testing.assert_array_equal(a.imu.dtheta_b, b.imu.dtheta_b)
    bias = np.array(a.info["sensor_errors"]["gyro_bias_dph"])
    np.testing.assert_allclose(bias * DEG_PER_H, a.sensors.gyro_bias_rad_s)
    # mean increment over the stand = Earth rate in body + bias (+ GM part)
    mean_rate = a.imu.dtheta_b.mean(axis=0) / 0.005
    c_bn = earth.dcm_from_euler(*a.truth.rpy_rad[0]).T
    w_ie_b = c_bn @ earth.omega_ie_n(a.truth.lat_rad[0])
    expect = w_ie_b + a.sensors.gyro_bias_rad_s + a.sensors.gyro_bias_gm_rad_s.mean(axis=0)
    np.testing.assert_allclose(mean_rate, expect, atol=3 * 0.15 * DEG_PER_SQRT_H / math.sqrt(5.0))


def test_unknown_names_are_rejected():
    with pytest.raises(ValueError, match="unknown scenario 'town'"):
        sim.simulate("town")
    with pytest.raises(ValueError, match="unknown grade 'consumer'"):
        sim.simulate("static", "consumer", duration_s=1.0)
    with pytest.raises(ValueError, match="whole multiple"):
        sim.simulate("static", "perfect", duration_s=1.0, rate_hz=100.0, gnss_rate_hz=3.0)


def test_write_produces_the_files(tmp_path):
    s = sim.simulate("static", "rga300ca", 2, duration_s=3.0)
    paths = sim.write(s, tmp_path / "out")
    assert sorted(p.name for p in paths.values()) == ["gnss.txt", "imu.txt", "imu_err_truth.txt",
                                                      "scenario.json", "truth.nav"]
    import json
    info = json.loads(paths["scenario"].read_text())
    assert info["grade"]["name"] == "rga300ca" and info["grade"]["gyro_range_dps"] == 100.0


def test_the_long_scenario_takes_its_length_in_rounds_of_20_minutes():
    hour = Profile(sim.SCENARIOS["long"](), 0.005).total_s
    six = Profile(sim.SCENARIOS["long"](6 * 3600.0), 0.005).total_s
    # the one-minute stand at the start, then three rounds an hour
    assert 3500 < hour < 4000
    assert six - 60.0 == pytest.approx(6 * (hour - 60.0), rel=1e-9)
    assert Profile(sim.SCENARIOS["long"](60.0), 0.005).total_s - 60.0 == pytest.approx((hour - 60.0) / 3, rel=1e-9)
