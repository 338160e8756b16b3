"""Engine faults found by review, each with the test that failed before its fix (issue 14)."""

import dataclasses

import numpy as np
import pytest

from landnav import InputError, sim
from landnav.config import config_for_grade
from landnav.evaluate import compare
from landnav.io.formats import RunInputs
from landnav.processing.pipeline import run
from landnav.types import GnssPositions, Odometer

LEVER = (0.0, 0.0, -1.0)


def _stepped(gnss: GnssPositions, t_step: float, north_m: float) -> GnssPositions:
    """The fixes from ``t_step`` on moved north by ``north_m`` (a change of correction source)."""
    lat = gnss.lat_rad.copy()
    lat[gnss.time_s >= t_step] += north_m / 6.37e6
    return dataclasses.replace(gnss, lat_rad=lat)


def test_a_forced_fix_does_not_corrupt_the_smoothed_track_before_it():
    """A persistent 15 m step in the GNSS: the gate rejects the fixes after it until the
    recovery forces one in with the position covariance widened. The smoother must see that
    widening (as process noise at that epoch), or it spreads the jump backwards as drift:
    before the fix, 14 m smoothed errors in the 10 s before the step where the forward pass
    had 0.1 m."""
    g = sim.GRADES["mems-automotive"]
    s = sim.simulate("city", g, 3, lever_arm_b_m=LEVER)
    cfg = config_for_grade(g, LEVER)
    t_step = s.truth.time_s[0] + 600.0
    clean = run(RunInputs(s.imu, s.gnss), cfg)
    step = run(RunInputs(s.imu, _stepped(s.gnss, t_step, 15.0)), cfg)
    assert step.updates.forced.any()
    before = (clean.smoothed.time_s > t_step - 60.0) & (clean.smoothed.time_s < t_step)
    e_clean = compare(clean.smoothed, s.truth).horizontal_m[before]
    e_step = compare(step.smoothed, s.truth).horizontal_m[before]
    rms = lambda e: float(np.sqrt(np.mean(e * e)))  # noqa: E731
    assert rms(e_step) < 2 * rms(e_clean) + 0.05, (rms(e_step), rms(e_clean))
    assert e_step.max() < 2 * e_clean.max() + 0.1, (e_step.max(), e_clean.max())


def test_non_finite_inputs_are_errors_naming_the_time():
    s = sim.simulate("straight", "tactical", 1, lever_arm_b_m=LEVER)
    cfg = config_for_grade(sim.GRADES["tactical"], LEVER)
    t = s.truth.time_s[::20]
    speed = np.linalg.norm(s.truth.v_n, axis=1)[::20]
    speed[100] = np.nan
    with pytest.raises(InputError, match=rf"odometer speed is nan at {t[100]:.3f} s"):
        run(RunInputs(s.imu, s.gnss, Odometer(t, speed)), cfg)


def test_fixes_outside_the_imu_span_are_counted_not_moved():
    s = sim.simulate("straight", "tactical", 1, lever_arm_b_m=LEVER)
    cfg = config_for_grade(sim.GRADES["tactical"], LEVER)
    keep = s.imu.time_s < s.imu.time_s[0] + 0.8 * (s.imu.time_s[-1] - s.imu.time_s[0])
    imu = type(s.imu)(s.imu.time_s[keep], s.imu.dtheta_b[keep], s.imu.dv_b[keep])
    sol = run(RunInputs(imu, s.gnss), cfg)
    out = sol.summary()["gnss_fixes_outside_span"]
    assert out["after_end"] == int((s.gnss.time_s > imu.time_s[-1]).sum()) > 0
    assert out["before_start"] == int((s.gnss.time_s <= sol.initial.time_s + 1e-9).sum())
    used = sol.updates[sol.updates.kind == "gnss_position"]
    assert used.time_s.min() > sol.initial.time_s and used.time_s.max() <= imu.time_s[-1]
