"""The IMU half of the standstill detector in the Rust core against the same windows in numpy
(cumulative sums, as the detector was written before it moved into the core): the masks equal
bit for bit on simulated drives and on random logs with rests, bumps and turns."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from landnav import _core, sim


def numpy_still(dtheta_b, dv_b, dt, w, accel_std_max, gyro_max):
    n = len(dt)
    lo = np.clip(np.arange(n) - w // 2, 0, n)
    hi = np.clip(np.arange(n) + (w - w // 2), 0, n)
    cnt = (hi - lo)[:, None]

    def mean(x):
        c = np.concatenate((np.zeros((1, x.shape[1])), np.cumsum(x, axis=0)))
        return (c[hi] - c[lo]) / cnt

    f = dv_b / dt[:, None]
    m = mean(f)
    c2 = np.concatenate((np.zeros((1, 3)), np.cumsum(f * f, axis=0)))
    f_std = np.max(np.sqrt(np.maximum((c2[hi] - c2[lo]) / cnt - m * m, 0.0)), axis=1)
    rate = mean(dtheta_b / dt[:, None])
    quiet = (f_std < accel_std_max) & (np.linalg.norm(rate, axis=1) < gyro_max)
    return mean(quiet.astype(float)[:, None])[:, 0] > 1 - 0.5 / w


def test_the_core_equals_numpy_on_simulated_drives():
    for scenario, grade, seed in (("city", "mems-automotive", 3), ("city", "rga300ca", 5)):
        s = sim.simulate(scenario, grade, seed)
        dt = s.imu.dt_s
        for w, a_max, g_max in ((200, 0.05, 0.02), (37, 0.2, 0.05)):
            got = _core.still_mask(s.imu.dtheta_b, s.imu.dv_b, dt, w, a_max, g_max)
            want = numpy_still(s.imu.dtheta_b, s.imu.dv_b, dt, w, a_max, g_max)
            assert np.array_equal(got, want) and 0 < want.sum() < len(want), (scenario, w)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(2, 120))
def test_the_core_equals_numpy_on_random_logs(seed, w):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 3000))
    dt = rng.choice([0.01, 0.005, 0.0101], n)
    moving = np.repeat(rng.random(n // 50 + 1) < 0.4, 50)[:n]
    f = rng.normal(0, np.where(moving, 0.5, 0.01)[:, None], (n, 3)) + [0.0, 0.0, -9.81]
    rate = rng.normal(0, np.where(moving, 0.1, 0.002)[:, None], (n, 3))
    got = _core.still_mask(rate * dt[:, None], f * dt[:, None], dt, w, 0.05, 0.02)
    assert np.array_equal(got, numpy_still(rate * dt[:, None], f * dt[:, None], dt, w, 0.05, 0.02))


def numpy_veto(t, fix_t, moving, tol):
    """The GNSS half as the detector had it in numpy: the nearest fix by a binary search."""
    i = np.clip(np.searchsorted(fix_t, t), 1, len(fix_t) - 1)
    near = np.where(np.abs(fix_t[i] - t) < np.abs(fix_t[i - 1] - t), i, i - 1)
    return (np.abs(fix_t[near] - t) <= tol) & moving[near]


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_the_gnss_veto_equals_numpy(seed):
    rng = np.random.default_rng(seed)
    m = int(rng.integers(2, 60))
    # 1 Hz fixes with outages, IMU times at 100 Hz from before the first to after the last,
    # with the fixes' own times and the midpoints between them (ties) among them
    fix_t = np.cumsum(np.where(rng.random(m) < 0.1, rng.uniform(2, 20, m), 1.0)) + rng.uniform(-5, 5)
    t = np.arange(fix_t[0] - 3, fix_t[-1] + 3, 0.01)
    t = np.unique(np.r_[t, fix_t, 0.5 * (fix_t[1:] + fix_t[:-1])])
    moving = rng.random(m) < 0.5
    tol = 1.5 * float(np.median(np.diff(fix_t)))
    assert np.array_equal(_core.fix_veto(t, fix_t, moving, tol), numpy_veto(t, fix_t, moving, tol))


def test_the_gnss_veto_equals_numpy_on_a_simulated_drive():
    from landnav.processing.standstill import _still_speed_noise, gnss_speed
    s = sim.simulate("city", "mems-automotive", 3, outages_s=[(400.0, 460.0)])
    speed, _ = gnss_speed(s.gnss)
    moving = ~(speed < np.maximum(0.3, _still_speed_noise(s.gnss)))
    tol = 1.5 * float(np.median(np.diff(s.gnss.time_s)))
    got = _core.fix_veto(s.imu.time_s, s.gnss.time_s, moving, tol)
    assert np.array_equal(got, numpy_veto(s.imu.time_s, s.gnss.time_s, moving, tol)) and 0 < got.sum() < len(got)
