"""Calibrations under the RGA300CA datasheet's noise, over 20 seeds: the estimates are unbiased
within the band of their mean, within the tolerance in at least 19 of 20 seeds, and their
reported standard errors match the seeds' spread within a factor of 1.5."""

import math

import numpy as np
import pytest

from landnav import characterize as ch
from landnav import sim
from landnav.sim.motion import stand, turn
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


def _rotation_log(seed, scale, bias_rad_s):
    angles = [90, -90, 180, -180, 360, -360]
    segs = [stand(20)]
    for ang in angles:
        segs += [turn(abs(ang) / 30.0, ang), stand(20)]
    s = sim.simulate(segs, "perfect", 1, rate_hz=100.0)
    rng = np.random.default_rng(seed)
    dt = s.imu.dt_s
    th = s.imu.dtheta_b.copy()
    th[:, 2] = th[:, 2] * (1 + scale) + bias_rad_s * dt + rng.normal(0, ARW_DPSH * DEG / 60 * np.sqrt(dt))
    return sim.ImuIncrements(s.imu.time_s, th, s.imu.dv_b), angles


def test_rotation_calibration_under_datasheet_noise():
    """1 % scale factor, 0.1 deg/s bias (the datasheet's limits), ARW 2.25: the README's
    tolerances, scale to 0.05 % (5 % of it) and bias to 10 %."""
    rs = [ch.rotation_calibration(*_rotation_log(s, 0.01, 0.1 * DEG))["z"] for s in SEEDS]
    bias_true = 0.1 * DEG + 1.01 * EARTH_DOWN_RAD_S
    _check([r["scale"] for r in rs], [r["scale_se"] for r in rs], 0.01, 0.05, "scale")
    _check([r["bias_rad_s"] for r in rs], [r["bias_se_rad_s"] for r in rs], bias_true, 0.10, "bias")


def _six_position_log(seed):
    g = sim.Grade("rga300ca-accel", "datasheet limits", accel_bias_mg=30.0, accel_scale_ppm=10000.0,
                  accel_misalign_deg=0.2, vrw_mpsph=VRW_MPSPH, arw_dpsh=ARW_DPSH)
    from landnav.sim import earth
    rate, lat, h = 100.0, 45.0 * DEG, 200.0
    gamma = float(earth.gravity(lat, h))
    dtheta, dv = [], []
    for rpy in ((0, 0, 0), (180, 0, 0), (90, 0, 0), (-90, 0, 0), (0, 90, 0), (0, -90, 0)):
        c_bn = earth.dcm_from_euler(*np.radians(rpy)).T
        n = int(30 * rate)
        dtheta.append(np.tile(c_bn @ earth.omega_ie_n(lat) / rate, (n, 1)))
        dv.append(np.tile(c_bn @ [0, 0, -gamma] / rate, (n, 1)))
        m = int(3 * rate)   # turning to the next position: 30 deg/s about x, gravity swinging
        ang = np.linspace(0, np.pi / 2, m)
        dtheta.append(np.tile([np.radians(30) / rate, 0, 0], (m, 1)))
        dv.append(np.stack([np.zeros(m), np.sin(ang), -np.cos(ang)], -1) * gamma / rate)
    th, v, real = sim.sensors.apply_errors(g, np.vstack(dtheta), np.vstack(dv), np.full(sum(map(len, dv)), 1 / rate),
                                           np.random.default_rng(seed))
    return sim.ImuIncrements(345600 + np.arange(1, len(v) + 1) / rate, th, v), real, gamma


def test_six_position_calibration_under_datasheet_noise():
    """Biases at 30 mg, scale factors at 1 %, 0.2 deg non-orthogonality, VRW 0.15 m/s/sqrt(h):
    the README's tolerances (0.1 mg, 100 ppm) hold in 19 of 20 seeds, and the reported
    standard errors are the seeds' spread of the estimation error."""
    errs = {"bias": [], "scale": [], "mis": []}
    ses = {"bias": [], "scale": [], "mis": []}
    for s in SEEDS:
        imu, real, gamma = _six_position_log(s)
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
