"""Cross-check against pyins (python-ins, MIT), an independent strapdown implementation.

Both mechanize the same simulated increments of the 20-minute city drive (perfect sensors,
200 Hz, at sea level so that the two gravity models agree: pyins keeps only the first-order
height term). pyins integrates position with the trapezoid rule and evaluates the earth terms
at the start of each interval; landnav at mid-interval. Over 20 minutes they agree to 1 mm
horizontally and 2 mm vertically, and each stays within 3 mm of the truth (measured).
"""

import numpy as np
import pandas as pd
import pytest

import landnav
from landnav import sim
from landnav.evaluate import compare

# pinned by the test extras (python-ins): a broken oracle fails, never skips
import pyins.strapdown as pyins_strapdown  # noqa: E402
import pyins.util as pyins_util  # noqa: E402


def pyins_and_landnav():
    """The city drive at sea level mechanized by both (also run by scripts/readme_figures.py)."""
    s = sim.simulate("city", "perfect", 1, start=(45.0, 10.0, 0.0))
    u = pyins_util
    df = pd.DataFrame(np.hstack([s.imu.dtheta_b, s.imu.dv_b]), index=s.imu.time_s,
                      columns=u.GYRO_COLS + u.ACCEL_COLS)
    # pyins uses its first reading as the "before" sample: start both at the end of increment 0
    k = 1
    tr = s.truth
    pva = pd.Series(dict(zip(u.TRAJECTORY_COLS, [np.degrees(tr.lat_rad[k]), np.degrees(tr.lon_rad[k]),
                                                 tr.height_m[k], *tr.v_n[k], *np.degrees(tr.rpy_rad[k])])))
    integ = pyins_strapdown.Integrator(pva)
    integ.integrate(pyins_strapdown.compute_increments_from_imu(df, "increment"))
    T = integ.trajectory
    t = T.index.values.astype(float)
    t[0] = tr.time_s[k]  # pyins labels its initial state 0
    theirs = landnav.Trajectory(t, np.radians(T.lat.values), np.radians(T.lon.values),
                                T.alt.values, T[u.VEL_COLS].values, np.radians(T[u.RPH_COLS].values))
    ours = landnav.mechanize(s.imu, tr.state(k))
    return s, ours, theirs


@pytest.fixture(scope="module")
def both():
    return pyins_and_landnav()


def test_landnav_and_pyins_agree(both):
    _s, ours, theirs = both
    np.testing.assert_allclose(ours.time_s, theirs.time_s, rtol=0, atol=1e-9)
    e = compare(ours, theirs)
    assert e.horizontal_m.max() < 2e-3
    assert e.vertical_m.max() < 3e-3
    assert np.degrees(np.abs(e.att_rpy_rad).max()) < 1e-7


def test_both_follow_the_truth(both):
    s, ours, theirs = both
    for nav in (ours, theirs):
        e = compare(nav, s.truth)
        assert e.horizontal_m.max() < 5e-3 and e.vertical_m.max() < 5e-3
