"""Sensor characterisation: Allan deviation, fitted noise terms, calibration, tuning."""


import numpy as np
import pytest

from landnav import DataWarning, InputError, sim
from landnav import characterize as ch
from landnav.config import defaults
from landnav.evaluate import compare
from landnav.processing.integrate import process
from landnav.io import write_imu
from landnav.sim.motion import stand, turn
from landnav.units import DEG, MG, MGAL

NOISY = sim.Grade("noisy", "test", arw_dpsh=0.15, gyro_flicker_dph=2.0, gyro_rrw_dphsh=6.0, vrw_mpsph=0.05,
                  accel_flicker_mg=0.02, accel_rrw_mgsh=0.2, flicker_band_s=(5.0, 30000.0))


@pytest.fixture(scope="module")
def six_hours():
    imu, _ = sim.static_imu(NOISY, 6 * 3600.0, 1)
    return imu, ch.allan(imu)


def test_fitted_terms_of_a_six_hour_log(six_hours):
    _imu, a = six_hours
    u = ch.in_filter_units(ch.fit(a))
    assert u.loc["gyro", "random_walk"] == pytest.approx(0.15, rel=0.10)
    assert u.loc["accel", "random_walk"] == pytest.approx(0.05, rel=0.10)
    assert u.loc["gyro", "bias_instability"] == pytest.approx(2.0, rel=0.25)
    assert u.loc["accel", "bias_instability"] == pytest.approx(0.02 * MG / MGAL, rel=0.25)
    assert u.loc["gyro", "rate_random_walk"] == pytest.approx(6.0, rel=0.25)
    assert u.loc["accel", "rate_random_walk"] == pytest.approx(0.2 * MG / MGAL, rel=0.25)
    # each axis' white noise too
    np.testing.assert_allclose(u.random_walk.values[:3], 0.15, rtol=0.05)


def test_allan_deviation_agrees_with_allantools(six_hours):
    import allantools   # pinned by the test extras: a broken oracle fails, never skips
    imu, a = six_hours
    tau0 = imu.nominal_dt_s
    for k in (0, 4):
        inc = (imu.dtheta_b if k < 3 else imu.dv_b)[:, k % 3]
        taus, adev, _err, _n = allantools.oadev(inc / tau0, rate=1 / tau0, data_type="freq", taus=a.tau_s)
        np.testing.assert_allclose(a.adev[: len(adev), k], adev, rtol=1e-9)
        assert len(adev) >= len(a.tau_s) - 1


def test_confidence_intervals_bracket_and_widen(six_hours):
    _imu, a = six_hours
    assert (a.lo <= a.adev).all() and (a.hi >= a.adev).all()
    width = (a.hi - a.lo)[:, 0] / a.adev[:, 0]
    assert width[-1] > 10 * width[0]


def test_six_position_calibration():
    g = sim.Grade("cal", "test", accel_bias_mg=5.0, accel_scale_ppm=3000.0, accel_misalign_deg=0.2,
                  vrw_mpsph=0.03, arw_dpsh=0.1)
    from landnav.sim.calibration import six_position_log
    imu, real, gamma = six_position_log(g, 4)
    th, v = imu.dtheta_b, imu.dv_b
    r = ch.six_position(imu, gamma)
    assert np.abs(r["bias_m_s2"] - real.accel_bias_m_s2).max() < 0.1 * MG
    assert np.abs(r["scale"] - real.accel_scale).max() < 100e-6
    assert np.abs(r["misalignment"] - real.accel_misalign).max() < 100e-6
    with pytest.raises(InputError, match=r"no static period .* along \+x"):
        ch.six_position(sim.ImuIncrements(imu.time_s[:6000], th[:6000], v[:6000]), gamma)


def test_turntable_recovers_a_2_percent_scale_factor():
    segs = [stand(10)]
    angles = [90, -90, 180, -180, 360, -360]
    for ang in angles:
        segs += [turn(abs(ang) / 30.0, ang), stand(10)]
    s = sim.simulate(segs, "perfect", 1, rate_hz=100.0)
    th = s.imu.dtheta_b.copy()
    rng = np.random.default_rng(2)
    th[:, 2] = th[:, 2] * 1.02 + 5.0 * DEG / 3600 * 0.01 + rng.normal(0, 0.1 * DEG / 60 * 0.1, len(th))
    imu = sim.ImuIncrements(s.imu.time_s, th, s.imu.dv_b)
    r = ch.rotation_calibration(imu, angles)
    assert set(r) == {"z"} and r["z"]["rotations"] == 6
    assert r["z"]["scale"] == pytest.approx(0.02, abs=0.0005)
    with pytest.raises(InputError, match="found 6 rotations between static periods, 5 angles given"):
        ch.rotation_calibration(imu, angles[:5])


def tuned_filter_rms() -> dict:
    """Forward horizontal RMS (m) of a drive with outages for the filter given the simulated
    parameters, the noise block characterised from a 2 h static log, and the datasheet maxima
    (also run by scripts/readme_figures.py)."""
    unit = sim.Grade("unit", "test", gyro_bias_dph=20.0, gyro_instability_dph=3.0, gyro_corr_time_s=600.0,
                     arw_dpsh=0.3, accel_bias_mg=1.0, accel_instability_mg=0.05, accel_corr_time_s=600.0, vrw_mpsph=0.1)
    imu, _ = sim.static_imu(unit, 2 * 3600.0, 11)
    a = ch.allan(imu)
    block = ch.noise_config(a, ch.fit(a), scale_std_ppm=10.0)
    init = dict(gyro_bias_std_deg_h=[20.0] * 3, accel_bias_std_mgal=[1.0 * MG / MGAL] * 3)
    true = dict(arw_deg_sqrt_h=0.3, vrw_m_s_sqrt_h=0.1, gyro_bias_std_deg_h=3.0, accel_bias_std_mgal=0.05 * MG / MGAL,
                gyro_scale_std_ppm=10, accel_scale_std_ppm=10, corr_time_h=600 / 3600)
    sheet = dict(true, arw_deg_sqrt_h=0.9, vrw_m_s_sqrt_h=0.3, gyro_bias_std_deg_h=20.0, accel_bias_std_mgal=1.0 * MG / MGAL,
                 corr_time_h=1.0)
    s = sim.simulate("city", unit, 2, lever_arm_b_m=(0, 0, -1.0), outages_s=[(300, 360), (700, 760), (1000, 1060)])
    rms = {}
    for name, noise in (("true", true), ("characterised", block), ("datasheet", sheet)):
        sol = process(s.imu, s.gnss, defaults(imu_noise=noise, init=init, gnss={"lever_arm_frd_m": [0, 0, -1.0]}))
        rms[name] = float(np.sqrt(np.mean(compare(sol.forward, s.truth).horizontal_m ** 2)))
    return rms


def test_filter_tuned_from_characterisation():
    """A unit characterised from a 2 h static log, its noise block into the filter: as good as
    the filter given the simulated truth's parameters, better than the datasheet maxima."""
    rms = tuned_filter_rms()
    assert abs(rms["characterised"] / rms["true"] - 1) < 0.10, rms
    assert rms["datasheet"] > rms["characterised"], rms


def test_bad_logs(tmp_path):
    # motion: a turn in the middle of the "static" log
    s = sim.simulate([stand(20), turn(5, 45), stand(20)], "perfect", 1, rate_hz=100.0)
    with pytest.raises(InputError, match=r"not static: rotation or motion from 3456\d\d\.\d+ s"):
        ch.check_static(s.imu)
    imu, _ = sim.static_imu("mems-automotive", 60.0, 1, rate_hz=100.0)
    with pytest.raises(InputError, match="too short for tau = 100 s"):
        ch.allan(imu, max_tau_s=100.0)
    # a gap: the reader warns, the Allan variance refuses
    keep = np.r_[0:3000, 3050:len(imu)]
    gappy = sim.ImuIncrements(imu.time_s[keep], imu.dtheta_b[keep], imu.dv_b[keep])
    with pytest.raises(InputError, match="the Allan variance needs evenly spaced samples"):
        ch.allan(gappy)
    # saturation: a 1 g accelerometer at rest sits at its range on the vertical axis
    with pytest.warns(DataWarning, match=f"{len(imu)} accelerometer samples at the sensor range"):
        ch.check_static(imu, None, 9.70)


def test_characterize_command_writes_the_noise_block(tmp_path):
    from typer.testing import CliRunner
    from landnav.cli import app
    from landnav.config import load
    imu, _ = sim.static_imu(NOISY, 1800.0, 3, rate_hz=100.0)
    write_imu(tmp_path / "static.txt", imu)
    r = CliRunner().invoke(app, ["characterize", str(tmp_path / "static.txt"), "--out", str(tmp_path / "c"),
                                 "--write-config", str(tmp_path / "noise.toml"), "--grade", "mems-automotive"])
    assert r.exit_code == 0, r.output
    for f in ("allan.csv", "noise.csv", "allan.png", "datasheet.csv"):
        assert (tmp_path / "c" / f).exists()
    cfg = load(tmp_path / "noise.toml")
    assert cfg.get("imu_noise", "arw_deg_sqrt_h") == pytest.approx([0.15] * 3, rel=0.05)
    import pandas as pd
    d = pd.read_csv(tmp_path / "c" / "datasheet.csv")
    assert d[(d.axis == "gyro_x") & (d.term == "random_walk")]["pass"].item()      # 0.15 <= 0.15 deg/sqrt(h)
    assert not d[(d.axis == "accel_x") & (d.term == "random_walk")]["pass"].item()  # 0.05 > 0.03 m/s/sqrt(h)


def test_write_config_per_axis_in_kfgins_layout_with_floors(tmp_path):
    """--write-config fits each axis and writes KF-GINS's lists; a log whose accelerometer bias
    is constant shows no instability: the datasheet's bias std is written as the floor with a
    note (it wrote abstd: 0 and corrtime: 0.001 h before), and without a floor it is an error."""
    from typer.testing import CliRunner
    from landnav.cli import app
    from landnav.config import load_kfgins_yaml
    unit = sim.Grade("axes", "per-axis noise", gyro_bias_dph=20.0, gyro_instability_dph=3.0, gyro_corr_time_s=600.0,
                     arw_dpsh=0.3, accel_bias_mg=1.0, vrw_mpsph=0.1)
    imu, _ = sim.static_imu(unit, 1800.0, 5, rate_hz=100.0)
    imu.dtheta_b[:, 0] *= 2.0                         # the forward gyro twice as noisy
    write_imu(tmp_path / "static.txt", imu)
    r = CliRunner().invoke(app, ["characterize", str(tmp_path / "static.txt"), "--out", str(tmp_path / "c"),
                                 "--write-config", str(tmp_path / "noise.yaml"), "--grade", "mems-automotive"])
    assert r.exit_code == 0, r.output
    text = (tmp_path / "noise.yaml").read_text()
    assert "abstd: [" in text and "below the floor" in text and "mems-automotive datasheet" in text
    import yaml
    noise = yaml.safe_load(text)["imunoise"]
    assert noise["arw"][0] == pytest.approx(0.6, rel=0.05) and noise["arw"][1] == pytest.approx(0.3, rel=0.05)
    assert noise["abstd"] == [pytest.approx(1.0 * MG / MGAL)] * 3          # the datasheet's 1 mg turn-on bias
    assert noise["corrtime"] > 0.01
    # the KF-GINS layout loads as KF-GINS's own file would (with the keys a run needs added)
    run = tmp_path / "run.yaml"
    run.write_text("imudatarate: 100\ninitpos: [45, 10, 100]\ninitvel: [0, 0, 0]\ninitatt: [0, 0, 0]\n"
                   "initposstd: [1, 1, 1]\ninitvelstd: [0.1, 0.1, 0.1]\ninitattstd: [1, 1, 1]\n"
                   "antlever: [0, 0, 0]\n" + text.split("imunoise:")[1].join(["imunoise:", ""]))
    assert load_kfgins_yaml(run).get("imu_noise", "arw_deg_sqrt_h")[0] == pytest.approx(noise["arw"][0])
    r = CliRunner().invoke(app, ["characterize", str(tmp_path / "static.txt"), "--out", str(tmp_path / "d"),
                                 "--write-config", str(tmp_path / "n2.yaml")])
    assert r.exit_code == 2 and "bias instability on axis" in r.output and "--grade" in r.output


def test_a_white_noise_log_does_not_invent_a_correlation_time(tmp_path):
    """White noise and constant biases, no bias instability: the Gauss-Markov fit finds 0.1-12 s
    on some seeds (a ripple of the Allan estimate; it was written as corrtime 0.001 h). The
    support test rejects it on every seed, and --write-config writes the datasheet's (1 h) with
    the note; a log with a resolved bias keeps its fit (the test can fail both ways)."""
    from typer.testing import CliRunner
    from landnav.cli import app
    white = sim.Grade("white", "white noise, constant biases", gyro_bias_dph=20.0, arw_dpsh=0.3, accel_bias_mg=1.0,
                      vrw_mpsph=0.1)
    for seed in range(1, 9):
        a = ch.allan(sim.static_imu(white, 1800.0, seed, rate_hz=100.0)[0])
        assert not any(ch.fit_gauss_markov(a, s)["supported"] for s in ("gyro", "accel")), seed
    imu, _ = sim.static_imu(white, 1800.0, 1, rate_hz=100.0)     # seed 1 fitted 0.13 s before
    write_imu(tmp_path / "white.txt", imu)
    r = CliRunner().invoke(app, ["characterize", str(tmp_path / "white.txt"), "--out", str(tmp_path / "c"),
                                 "--grade", "mems-automotive", "--write-config", str(tmp_path / "noise.yaml")])
    assert r.exit_code == 0, r.output
    import yaml
    text = (tmp_path / "noise.yaml").read_text()
    assert yaml.safe_load(text)["imunoise"]["corrtime"] >= 0.1
    assert "does not support the fitted correlation time" in text and "mems-automotive datasheet" in text
    strong = sim.Grade("gm", "a resolved bias", gyro_bias_dph=20.0, gyro_instability_dph=30.0, gyro_corr_time_s=60.0,
                       arw_dpsh=0.3, accel_bias_mg=1.0, vrw_mpsph=0.1)
    g = ch.fit_gauss_markov(ch.allan(sim.static_imu(strong, 1800.0, 1, rate_hz=100.0)[0]), "gyro")
    assert g["supported"] and 20.0 < g["gm_corr_time_s"] < 180.0
