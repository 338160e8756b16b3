"""Thesis mode behind the one run path: the study's mechanization as a Solution, placed on the
Earth by full mode's start, written and read back like the filter's results."""

import numpy as np
import pytest

from landnav.errors import InputError

SURVEY = {"rate_hz": 132.0, "gnss_std_ned_m": (0.5, 0.5, 1.0), "lever_arm_b_m": (0.3, 0.0, -0.3)}


@pytest.fixture(scope="module")
def survey():
    from landnav import sim
    from landnav.config import config_for_grade, with_overrides
    from landnav.io.formats import RunInputs
    from landnav.io.gyroview import increments
    from landnav.processing.pipeline import run
    from landnav.sim.gyroview import gyroview_log
    s = sim.simulate("survey", "rga300ca-typical", 3, **SURVEY)
    log = gyroview_log(s, zero_time=False, seed=3)
    cfg = with_overrides(config_for_grade(sim.GRADES["rga300ca"]),
                         {"gnss": {"lever_arm_frd_m": list(SURVEY["lever_arm_b_m"])},
                          "processing": {"mechanization": "thesis", "thesis_denoiser": "lowpass"}}, "test")
    return s, log, cfg, run(RunInputs(increments(log), s.gnss, gyroview=log), cfg)


def test_the_solution_is_the_study_mechanization(survey):
    """In the study's frame the placed track is the mechanization itself, every sample."""
    from landnav.processing import dead_reckoning as thesis
    from landnav.processing.preprocess import denoisers
    _s, log, _cfg, sol = survey
    want = thesis.mechanize(log, denoise=denoisers(log.rate_hz)["lowpass"])
    assert np.abs(thesis.study_frame(sol) - want.pos_m).max() < 1e-6
    assert sol.smoothed is sol.forward and len(sol.updates) == 0
    assert np.isnan(sol.forward_std.pos_ned_m).all() and np.isnan(sol.smoothed_imu_errors.gyro_bias_rad_s).all()
    assert (sol.kind_of_epochs() == "free").all()


def test_the_start_is_full_modes_start(survey):
    """Placed at the truth's start within the alignment's own std (3 sigma per axis): the
    position from the first standstill's fixes, the heading from the DGPS track."""
    import pymap3d
    s, _log, _cfg, sol = survey
    a, said = sol.initial, sol.alignment
    truth = s.truth.at(np.array([a.time_s]))
    n, e, _d = pymap3d.geodetic2ned(a.lat_rad, a.lon_rad, a.height_m, truth.lat_rad[0], truth.lon_rad[0],
                                    truth.height_m[0], deg=False)
    assert abs(n) < 3 * said["position_std_ned_m"][0] and abs(e) < 3 * said["position_std_ned_m"][1]
    dyaw = np.degrees(np.remainder(a.rpy_rad[2] - truth.rpy_rad[0, 2] + np.pi, 2 * np.pi) - np.pi)
    assert abs(dyaw) < 3 * said["attitude_std_rpy_deg"][2]


def test_results_without_a_std_read_back_export_and_report(survey, tmp_path):
    """The files the study has nothing for are left out and named; the folder reads back with
    NaN stds; the maps mark the track as having no std; the report has no innovation or IMU
    error figure."""
    from landnav.output.export import export, export_and_report
    from landnav.output.results import read_results, write_run
    _s, _log, _cfg, sol = survey
    write_run(sol, tmp_path)
    assert not any((tmp_path / n).exists() for n in ("std.txt", "smoothed_std.txt", "imu_err.txt", "smoothed_imu_err.txt"))
    res = read_results(tmp_path)
    assert np.isnan(res.forward_std.pos_ned_m).all() and len(res.updates) == 0
    np.testing.assert_allclose(res.forward.lat_rad, sol.forward.lat_rad, atol=1e-13)
    export(res, tmp_path, ["kml", "csv"])
    kml = (tmp_path / "track.kml").read_text()
    assert "no std (thesis mode)" in kml and "&gt; 2 m</name>" not in kml
    export_and_report(tmp_path, [], "smoothed", True, None, 18)
    figs = {p.name for p in tmp_path.glob("*.png")}
    assert "track.png" in figs and not figs & {"innovations.png", "imu_errors.png"}


def test_a_std_column_is_numbers_or_nan_throughout():
    """NaN throughout: not estimated. NaN among numbers: damage, one error naming the row."""
    from landnav.trajectory import StateStd
    t = np.arange(3.0)
    ok, nan = np.ones((3, 3)), np.full((3, 3), np.nan)
    StateStd(t, nan, nan, nan, nan, nan, nan, nan)
    bad = ok.copy()
    bad[1, 2] = np.nan
    with pytest.raises(InputError, match="sample 1"):
        StateStd(t, bad, ok, ok, ok, ok, ok, ok)


def test_scores_and_outage_studies_refuse_thesis_mode(survey):
    from landnav.fleet.outage import study
    from landnav.fleet.score import score
    from landnav.io.formats import RunInputs
    from landnav.io.gyroview import increments
    s, log, cfg, _sol = survey
    inputs = RunInputs(increments(log), s.gnss, gyroview=log)
    with pytest.raises(InputError, match="uses no fixes"):
        score(inputs, cfg, "20:20:50")
    with pytest.raises(InputError, match="uses no fixes"):
        study(inputs, cfg, [(float(s.gnss.time_s[50]), float(s.gnss.time_s[70]))])


def test_a_batch_runs_a_thesis_mode_drive(survey, tmp_path):
    """A batch row for thesis mode like any other: ok, a track, and no std (None, not NaN)."""
    from landnav.config import toml_section
    from landnav.fleet.batch import run_drive
    from landnav.io import write_gnss
    from landnav.io.gyroview import write_gyroview
    s, log, cfg, _sol = survey
    write_gyroview(tmp_path / "log.txt", log)
    write_gnss(tmp_path / "dgps.txt", s.gnss)
    (tmp_path / "thesis.toml").write_text('[input]\nimu_format = "gyroview"\n' + toml_section(cfg, "imu_noise")
                                          + '[processing]\nmechanization = "thesis"\n')
    row = run_drive({"name": "survey", "imu": str(tmp_path / "log.txt"), "gnss": str(tmp_path / "dgps.txt"),
                     "config": str(tmp_path / "thesis.toml")}, str(tmp_path / "out"))
    assert row["status"] == "ok", row["error"]
    assert row["distance_m"] > 100 and row["smoothed_hstd_median_m"] is None
    assert (tmp_path / "out" / "survey" / "forward.nav").exists()
