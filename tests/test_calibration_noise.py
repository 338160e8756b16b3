"""Calibrations under the RGA300CA datasheet's noise, over 20 seeds: the estimates are unbiased
within the band of their mean, within the tolerance in at least 19 of 20 seeds, and their
reported standard errors match the seeds' spread within a factor of 1.5."""

import math

import numpy as np
import pytest

from landnav import characterize as ch
from landnav import sim
from landnav.sim.calibration import rotation_log, six_position_log
from landnav.thesis import experiments as te
from landnav.thesis.logs import TURNTABLE_ANGLES_DEG, turntable_log
from landnav.units import DEG, MG

SEEDS = range(1, 21)
ARW_DPSH = 2.25            # RGA300CA datasheet
VRW_MPSPH = 0.15
EARTH_DOWN_RAD_S = -7.292115e-5 * math.sin(45.0 * DEG)   # the Earth's rate on a level unit's down axis


def _check(estimates, ses, truth, rel_tol, what):
    e, se = np.asarray(estimates), np.asarray(ses)
    spread = e.std(ddof=1)
    assert abs(e.mean() - truth) < 3 * spread / math.sqrt(len(e)), (what, e.mean(), truth, spread)
    assert np.sum(np.abs(e / truth - 1) < rel_tol) >= 19, (what, e / truth - 1)
    assert 1 / 1.5 < se.mean() / spread < 1.5, (what, se.mean(), spread)


def test_turntable_fit_under_datasheet_noise():
    """+1.5 % scale factor, -0.08 deg/s bias, ARW 2.25 deg/sqrt(h), 20 s rests: the bias's
    std is ARW / sqrt(total rest) = 0.0033 deg/s, 4 % of it."""
    fits = [te.turntable(turntable_log(s, 0.015, -0.08, ARW_DPSH, rest_s=20.0), TURNTABLE_ANGLES_DEG)[1]
            for s in SEEDS]
    bias_true = -0.08 + 1.015 * EARTH_DOWN_RAD_S / DEG
    _check([f["scale_factor"] for f in fits], [f["scale_factor_se"] for f in fits], 0.015, 0.10, "scale")
    _check([f["bias_deg_s"] for f in fits], [f["bias_se_deg_s"] for f in fits], bias_true, 0.10, "bias")
    assert all(not f["warnings"] for f in fits)
    assert np.mean([f["arw_deg_sqrt_h"] for f in fits]) == pytest.approx(ARW_DPSH, rel=0.05)


def test_turntable_without_rests_warns_that_it_cannot_separate():
    log = turntable_log(1, 0.015, -0.08, ARW_DPSH, rest_s=2.0)
    spans = []
    t = log.time_s - log.time_s[0]
    start = 2.0
    for a in TURNTABLE_ANGLES_DEG:      # the rotations span everything but 0.4 s between them
        spans.append((log.time_s[0] + start - 0.8, log.time_s[0] + start + a / 15 + 0.8))
        start += a / 15 + 2.0
    assert t[-1] > start - 2.0
    _table, fit = te.turntable(log, TURNTABLE_ANGLES_DEG, spans)
    assert any("cannot separate" in w for w in fit["warnings"]), fit


ROTATIONS_DEG = [90, -90, 180, -180, 360, -360]


def test_rotation_calibration_under_datasheet_noise():
    """1 % scale factor, 0.1 deg/s bias (the datasheet's limits), ARW 2.25: the README's
    tolerances, scale to 0.05 % (5 % of it) and bias to 10 %."""
    rs = [ch.rotation_calibration(rotation_log(ROTATIONS_DEG, s, 0.01, 0.1 * DEG, ARW_DPSH), ROTATIONS_DEG)["z"]
          for s in SEEDS]
    bias_true = 0.1 * DEG + 1.01 * EARTH_DOWN_RAD_S
    _check([r["scale"] for r in rs], [r["scale_se"] for r in rs], 0.01, 0.05, "scale")
    _check([r["bias_rad_s"] for r in rs], [r["bias_se_rad_s"] for r in rs], bias_true, 0.10, "bias")


RGA300CA_ACCEL = sim.Grade("rga300ca-accel", "datasheet limits", accel_bias_mg=30.0, accel_scale_ppm=10000.0,
                           accel_misalign_deg=0.2, vrw_mpsph=VRW_MPSPH, arw_dpsh=ARW_DPSH)


def test_six_position_calibration_under_datasheet_noise():
    """Biases at 30 mg, scale factors at 1 %, 0.2 deg non-orthogonality, VRW 0.15 m/s/sqrt(h):
    the README's tolerances (0.1 mg, 100 ppm) hold in 19 of 20 seeds, and the reported
    standard errors are the seeds' spread of the estimation error."""
    errs = {"bias": [], "scale": [], "mis": []}
    ses = {"bias": [], "scale": [], "mis": []}
    for s in SEEDS:
        imu, real, gamma = six_position_log(RGA300CA_ACCEL, s)
        r = ch.six_position(imu, gamma)
        errs["bias"].append(r["bias_m_s2"] - real.accel_bias_m_s2)
        errs["scale"].append(r["scale"] - real.accel_scale)
        errs["mis"].append((r["misalignment"] - real.accel_misalign)[0, 1])
        ses["bias"].append(r["bias_se_m_s2"])
        ses["scale"].append(r["scale_se"])
        ses["mis"].append(r["misalignment_se"][0, 1])
    for k, tol in (("bias", 0.1 * MG), ("scale", 100e-6), ("mis", 100e-6)):
        e, se = np.asarray(errs[k]), np.asarray(ses[k])
        spread = e.std(axis=0, ddof=1)
        assert (np.abs(e.mean(axis=0)) < 3 * spread / math.sqrt(len(e))).all(), (k, e.mean(axis=0), spread)
        assert (np.sum(np.abs(e) < tol, axis=0) >= 19).all(), (k, np.abs(e).max(axis=0))
        ratio = se.mean(axis=0) / spread
        assert ((ratio > 1 / 1.5) & (ratio < 1.5)).all(), (k, ratio)


def test_noise_fit_standard_errors_at_datasheet_noise():
    """1 h static logs at 100 Hz with the RGA300CA's white noise (ARW 2.25 deg/sqrt(h), VRW
    0.15 m/s/sqrt(h)): the fitted random walks within 5 % of truth in every seed (the README's
    bar for the presets), and their standard errors match the seeds' spread."""
    from landnav.units import DEG_PER_SQRT_H, M_S_PER_SQRT_H
    g = sim.Grade("rga300ca-white", "datasheet white noise", arw_dpsh=ARW_DPSH, vrw_mpsph=VRW_MPSPH)
    fits = [ch.fit(ch.allan(sim.static_imu(g, 3600.0, s, rate_hz=100.0)[0])) for s in SEEDS]
    for row, truth in (("gyro", ARW_DPSH * DEG_PER_SQRT_H), ("accel", VRW_MPSPH * M_S_PER_SQRT_H),
                       ("gyro_x", ARW_DPSH * DEG_PER_SQRT_H), ("accel_z", VRW_MPSPH * M_S_PER_SQRT_H)):
        e = np.array([f.loc[row, "random_walk"] for f in fits])
        se = np.array([f.loc[row, "random_walk_se"] for f in fits])
        assert (np.abs(e / truth - 1) < 0.05).all(), (row, e / truth - 1)
        assert 1 / 1.5 < se.mean() / e.std(ddof=1) < 1.5, (row, se.mean(), e.std(ddof=1))


def test_static_drift_standard_error_at_datasheet_noise():
    """600 s static logs of the RGA300CA at its datasheet noise: the experiment's mean drift over
    a log's non-overlapping runs, and its standard error, against the spread of that mean over
    20 seeds; the mean within 3x of the study's Table 3 (the datasheet's VRW drifts faster)."""
    from landnav.sim.gyroview import gyroview_log
    tables = [te.static_drift(gyroview_log(sim.simulate("static", "rga300ca", s, rate_hz=100.0, duration_s=600.0),
                                           seed=s), [10, 30]) for s in SEEDS]
    for k, d in enumerate((10, 30)):
        for name in ("none", "lowpass"):
            m = np.array([t[f"{name}_mean_m"][k] for t in tables])
            se = np.array([t[f"{name}_se_m"][k] for t in tables])
            assert 1 / 1.5 < se.mean() / m.std(ddof=1) < 1.5, (d, name, se.mean(), m.std(ddof=1))
            study = te.STUDY_STATIC_DRIFT_M[name if name != "none" else "lowpass"][d]
            assert study / 3 < m.mean() < 3 * study, (d, name, m.mean(), study)
    assert tables[0].pieces.tolist() == [59, 19]


def test_straight_run_dgps_distance_under_datasheet_noise():
    """The straight-run survey (10..100 m rest to rest) at the datasheet's noise with 0.5 m DGPS
    fixes, 20 seeds x 10 runs: the DGPS distance against the true distance is unbiased within
    the band of the mean of 200 runs (before the fixes next to the motion were left out it
    was 0.12 m short, 6x that band), within 1 m in 95 % of the runs, and its reported standard
    error matches the spread (the errors over their standard errors have a std of 1, within
    1.5x)."""
    import pymap3d
    from landnav.sim.gyroview import gyroview_log
    err, se = [], []
    for s in SEEDS:
        d = sim.simulate("straight", "rga300ca", s, rate_hz=132.0, gnss_std_ned_m=(0.5, 0.5, 1.0))
        for r in te.straight_runs(gyroview_log(d, zero_time=False, seed=s), d.gnss).itertuples():
            p = d.truth.at(np.array([r.start_s, r.end_s]))
            n, e, _ = pymap3d.geodetic2ned(p.lat_rad[1], p.lon_rad[1], p.height_m[1], p.lat_rad[0], p.lon_rad[0],
                                           p.height_m[0], deg=False)
            err.append(r.gps_distance_m - math.hypot(n, e))
            se.append(r.gps_distance_se_m)
    err, se = np.array(err), np.array(se)
    assert len(err) == 10 * len(SEEDS)
    assert abs(err.mean()) < 3 * err.std(ddof=1) / math.sqrt(len(err)), err.mean()
    assert np.mean(np.abs(err) < 1.0) >= 0.95
    assert 1 / 1.5 < (err / se).std(ddof=1) < 1.5, (err / se).std(ddof=1)
