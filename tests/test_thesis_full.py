"""Full mode on the RGA300CA's reduced sensor set against thesis mode, and what the study's
Table 9 says about its two denoisers."""

import math

import numpy as np
import pytest

from landnav.errors import InputError

SURVEY = {"rate_hz": 132.0, "gnss_std_ned_m": (0.5, 0.5, 1.0), "lever_arm_b_m": (0.3, 0.0, -0.3)}
MOUNT = (0.5, -0.5, 3.0)


def _survey(seed):
    from landnav import sim
    from landnav.sim.gyroview import gyroview_log
    s = sim.simulate("survey", "rga300ca-typical", seed, **SURVEY)
    return s, gyroview_log(s, zero_time=False, mounting_rpy_deg=MOUNT, seed=seed)


def _cfg():
    from landnav import sim
    from landnav.config import config_for_grade
    from landnav.config import with_overrides
    return with_overrides(config_for_grade(sim.GRADES["rga300ca"]),
                          {"gnss": {"lever_arm_frd_m": list(SURVEY["lever_arm_b_m"])}}, "test")


@pytest.fixture(scope="module")
def comparison():
    import pandas as pd
    from landnav.thesis import experiments as te
    tables = []
    for seed in (1, 2):
        s, log = _survey(seed)
        tables.append(te.full_mode_comparison(log, s.gnss, _cfg(), s.truth))
    return pd.concat(tables), tables[0].attrs


def test_full_mode_beats_thesis_mode_on_the_survey(comparison):
    """At 100 m, DGPS-aided full mode at least 10x and free-inertial full mode (no DGPS from
    the run's start) at least 3x below thesis mode (mean absolute along-track error vs truth)."""
    from landnav.thesis import experiments as te
    table, _ = comparison
    summ = te.straight_summary(table).set_index("length_m")
    at100 = summ.loc[100.0]
    assert at100.thesis_lowpass_m > 1.0          # the road's grade change: metres, as in the study
    assert at100.factor_dgps >= 10.0, at100
    assert at100.factor_free >= 3.0, at100
    assert (summ.full_dgps_m < 0.5).all()


def test_mounting_yaw_is_found(comparison):
    _, attrs = comparison
    assert attrs["mounting_rpy_deg"][2] == pytest.approx(MOUNT[2], abs=0.3)


def test_thesis_survey_errors_are_of_the_study_order(comparison):
    """Mean absolute thesis-mode error per run length within a factor of 3 of one of the
    study's two columns (its columns differ by 7.5 % gain, so beyond 40 m one is near zero)."""
    from landnav.thesis import experiments as te
    table, _ = comparison
    summ = te.straight_summary(table)
    ours = summ.thesis_lowpass_m.to_numpy()
    study = np.stack([summ.study_lowpass_m, summ.study_wavelet_m], -1)
    ratio = np.min(np.abs(np.log(ours[:, None] / study)), axis=1)
    assert np.all(ratio < math.log(3.0)), summ


def test_table9_denoisers_differ_by_a_gain():
    """Wavelet over low-pass X distance, every sample of Table 9: a constant ratio (a gain),
    not a constant difference (a delay or offset would give one)."""
    from landnav.thesis.tables import TABLE9
    t = np.array(TABLE9)
    assert t.shape == (100, 7)
    ratio = t[:, 3] / t[:, 5]
    assert ratio.mean() == pytest.approx(1.0751, abs=5e-4)
    assert ratio.std() < 0.003
    slope = np.polyfit(t[:, 0], ratio, 1)[0]
    assert abs(slope * 100) < 0.005            # under 0.5 % change from 10 m to 100 m
    diff = t[:, 3] - t[:, 5]
    assert np.corrcoef(t[:, 5], diff)[0, 1] > 0.99   # the difference grows with the distance


def test_delay_leaves_a_rest_to_rest_distance_a_gain_scales_it():
    """Why a gain, not a delay: a causal FIR's delay moves the whole run in time and a
    rest-to-rest distance stays; the filter's DC gain multiplies it."""
    from landnav import sim
    from landnav.processing import dead_reckoning as thesis
    from landnav.processing.preprocess import fir_taps, lowpass_fir
    from landnav.sim.gyroview import gyroview_log
    from landnav.sim.motion import accelerate, cruise, decelerate, stand
    s = sim.simulate([stand(5), accelerate(5, 30), cruise(5), decelerate(5), stand(5)], "perfect", 1, rate_hz=132.0)
    from landnav.io.gyroview import GyroviewLog
    g0 = gyroview_log(s, angle_noise_deg=0.0)
    zero_angles = np.zeros(len(g0))   # the true, level attitude: the unit's leaning outputs would mix
    log = GyroviewLog(g0.time_s, zero_angles, zero_angles, g0.yaw_rate_rad_s, g0.f_b)   # in a second effect
    base = thesis.mechanize(log).pos_m[-1, 0]
    assert base == pytest.approx(s.info["distance_m"], rel=1e-3)
    for ripple, taps in ((None, 301), (1.0, 161)):
        g = fir_taps(132.0, 5.0, 2.5, taps, ripple).sum()
        causal = thesis.mechanize(log, denoise=lambda a: lowpass_fir(a, 132.0, 5.0, 2.5, taps, False, ripple)).pos_m[-1, 0]
        zero = thesis.mechanize(log, denoise=lambda a: lowpass_fir(a, 132.0, 5.0, 2.5, taps, True, ripple)).pos_m[-1, 0]
        assert causal / base == pytest.approx(g, rel=2e-3)
        assert zero / base == pytest.approx(g * g, rel=2e-3)   # forwards and backwards: squared
    # an FDATool-style design for 1 dB ripple sits at a ripple edge at DC: 3.3 % low, 6.5 % zero-phase
    g = fir_taps(132.0, 5.0, 2.5, 161, 1.0).sum()
    assert 0.9425 <= g <= 1.0575 and abs(g - 1) > 0.02


def test_inclinometer_waits_for_the_unit_to_settle():
    from landnav.processing.reduced_set import inclinometer
    _s, log = _survey(1)
    still = np.zeros(len(log), dtype=bool)
    still[1000:3000] = True
    inc = inclinometer(log, still, _cfg())
    settle = int(round(4.0 * log.rate_hz))
    assert np.isinf(inc.std_rad[1000:1000 + settle - 1]).all()
    assert np.isfinite(inc.std_rad[1000 + settle + 1:3000]).all()
    assert np.isinf(inc.std_rad[:1000]).all()


def test_reduced_start_needs_a_standstill_with_fixes():
    from landnav.io.gyroview import GyroviewLog
    from landnav.processing.pipeline import withhold_fixes
    from landnav.processing.reduced_set import process_log
    s, log = _survey(1)
    t0 = log.time_s[0]
    with pytest.raises(InputError, match="no GNSS fix during the first standstill"):
        process_log(log, withhold_fixes(s.gnss, [(t0 - 1, t0 + 29.0)]), _cfg())
    short = log.time_s < t0 + 1.0          # one second: no standstill of 2 s
    cut = GyroviewLog(log.time_s[short], log.roll_rad[short], log.pitch_rad[short], log.yaw_rate_rad_s[short],
                      log.f_b[short], log.source)
    with pytest.raises(InputError, match="standstill of 2 s"):
        process_log(cut, s.gnss, _cfg())


def test_thesis_commands_take_overrides_and_write_figures(tmp_path):
    from typer.testing import CliRunner
    from landnav.cli import app
    r = CliRunner().invoke(app, ["thesis", "simulate", "--out", str(tmp_path / "s"), "--experiment", "survey", "--seed", "3"])
    assert r.exit_code == 0, r.output
    s = tmp_path / "s"
    r = CliRunner().invoke(app, ["thesis", "straight", "--imu", str(s / "gyroview.txt"), "--gnss", str(s / "dgps.txt"),
                                 "--runs", "25:42", "--out", str(tmp_path / "one")])
    assert r.exit_code == 0, r.output
    import pandas as pd
    one = pd.read_csv(tmp_path / "one" / "straight_runs.csv")
    # --runs counts from the log's start (345600.0076 s of week), as --outages does
    assert len(one) == 1 and one.gps_distance_m[0] == pytest.approx(10.0, abs=1.5)
    assert one.start_s[0] == pytest.approx(345625.0076, abs=1e-3)
    assert (tmp_path / "one" / "straight_runs.png").stat().st_size > 10_000
    r = CliRunner().invoke(app, ["thesis", "straight", "--imu", str(s / "gyroview.txt"), "--gnss", str(s / "dgps.txt"),
                                 "--runs", "42:25"])
    assert r.exit_code == 2 and "ends before it starts" in r.output
    r = CliRunner().invoke(app, ["thesis", "simulate", "--out", str(tmp_path / "t"), "--experiment", "turntable"])
    assert r.exit_code == 0, r.output
    d = [a / 15 for a in (15, 30, 45, 60, 75, 90)]     # rotations at 15 deg/s, 10 s standstills
    starts = [10 + 10 * i + sum(d[:i]) for i in range(6)]
    spans = ",".join(f"{t - 0.5:.2f}:{t + di + 0.5:.2f}" for t, di in zip(starts, d))
    r = CliRunner().invoke(app, ["thesis", "turntable", str(tmp_path / "t" / "gyroview.txt"), "--spans", spans,
                                 "--out", str(tmp_path / "tt")])
    assert r.exit_code == 0, r.output
    tt = pd.read_csv(tmp_path / "tt" / "turntable.csv")
    np.testing.assert_allclose(tt.measured_deg, np.array([15, 30, 45, 60, 75, 90]) * 1.02 + 0.05 * tt.duration_s, rtol=0.02)
    assert (tmp_path / "tt" / "turntable.png").exists()


def test_static_drift_of_the_typical_unit_is_within_3x_of_table3():
    import pandas as pd
    from landnav import sim
    from landnav.thesis import experiments as te
    from landnav.sim.gyroview import gyroview_log
    t = pd.concat([te.static_drift(gyroview_log(sim.simulate("static", "rga300ca-typical", s, rate_hz=100.0,
                                                             duration_s=110.0), seed=s)) for s in range(1, 7)])
    m = t.groupby("duration_s").mean()
    ratio = m.lowpass_m / m.study_lowpass_m
    assert ((ratio > 1 / 3) & (ratio < 3)).all(), ratio


def test_landnav_process_runs_a_gyroview_log_both_ways(tmp_path):
    """The same log through `landnav process`: full mode (the filter on the reduced sensor set)
    and, with processing.mechanization = "thesis", the study's pipeline."""
    from typer.testing import CliRunner
    from landnav.processing import dead_reckoning as thesis
    from landnav.cli import app
    from landnav.io.gyroview import read_gyroview
    from landnav.processing.preprocess import denoisers
    r = CliRunner().invoke(app, ["thesis", "simulate", "--out", str(tmp_path / "s"), "--experiment", "survey", "--seed", "2"])
    assert r.exit_code == 0, r.output
    from landnav.config import toml_section
    text = """[input]
imu = "s/gyroview.txt"
gnss = "s/dgps.txt"
imu_format = "gyroview"
""" + toml_section(_cfg(), "imu_noise") + """[gnss]
lever_arm_frd_m = [0.3, 0.0, -0.3]
"""
    (tmp_path / "full.toml").write_text(text)
    r = CliRunner().invoke(app, ["process", "--config", str(tmp_path / "full.toml"), "--out", str(tmp_path / "full"),
                                 "--truth", str(tmp_path / "s" / "truth.nav"), "--report"])
    assert r.exit_code == 0, r.output
    from landnav.evaluate import compare
    from landnav.io import read_nav
    e = compare(read_nav(tmp_path / "full" / "smoothed.nav"), read_nav(tmp_path / "s" / "truth.nav"))
    assert np.sqrt(np.mean(e.horizontal_m ** 2)) < 0.5
    assert (tmp_path / "full" / "report.html").exists()
    (tmp_path / "thesis.toml").write_text(text + '[processing]\nmechanization = "thesis"\nthesis_denoiser = "wavelet"\n')
    r = CliRunner().invoke(app, ["process", "--config", str(tmp_path / "thesis.toml"), "--out", str(tmp_path / "th")])
    assert r.exit_code == 0, r.output
    from landnav.output.results import read_results
    got = read_results(tmp_path / "th")
    log = read_gyroview(tmp_path / "s" / "gyroview.txt")
    want = thesis.mechanize(log, denoise=denoisers(log.rate_hz)["wavelet"])
    # the study's frame back from the written track (12 decimals of a degree: 0.1 um)
    local = thesis.study_frame(got, got.summary["initial_state"]["alignment"])
    assert np.abs(local - want.pos_m).max() < 1e-5
    assert sorted(got.summary["not_estimated"]) == ["imu_err.txt", "smoothed_imu_err.txt", "smoothed_std.txt", "std.txt"]
    assert not (tmp_path / "th" / "std.txt").exists() and np.isnan(got.smoothed_std.pos_ned_m).all()
    # the format found by the log's header, without imu_format
    (tmp_path / "auto.toml").write_text(text.replace('imu_format = "gyroview"\n', "") + '[processing]\nmechanization = "thesis"\n')
    r = CliRunner().invoke(app, ["process", "--config", str(tmp_path / "auto.toml"), "--out", str(tmp_path / "auto")])
    assert r.exit_code == 0, r.output
    # thesis mode on a six-axis IMU file (no Gyroview log): one error
    from landnav import sim
    from landnav.io import write_imu
    write_imu(tmp_path / "s" / "imu.txt", sim.simulate("static", "rga300ca", 1, rate_hz=100.0, duration_s=20.0).imu)
    (tmp_path / "bad.toml").write_text(text.replace('imu_format = "gyroview"\n', "").replace("s/gyroview.txt", "s/imu.txt")
                                       + '[processing]\nmechanization = "thesis"\n')
    r = CliRunner().invoke(app, ["process", "--config", str(tmp_path / "bad.toml"), "--out", str(tmp_path / "b")])
    assert r.exit_code == 2 and r.output.startswith("error:"), r.output
