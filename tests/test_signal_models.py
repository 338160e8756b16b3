"""The signal's path: range with Sagnac, azimuth and elevation, Klobuchar ionosphere and
Saastamoinen troposphere, against closed forms and against cssrlib (a test-only oracle)."""

import os

import numpy as np
import pymap3d
import pytest

from landnav.ephemeris import Klobuchar
from landnav.gnss import atmosphere, geometry

# Hong Kong's station file of 2019-04-28 (GPSA / GPSB lines)
K = Klobuchar((9.3132e-09, 1.4901e-08, -5.9605e-08, -1.1921e-07), (88064.0, 49152.0, -131070.0, -327680.0))


def test_the_zenith_delays_are_the_textbook_ones():
    """Saastamoinen's dry zenith delay at standard pressure, 45 deg latitude, sea level:
    0.0022768 m/hPa x 1013.25 hPa = 2.3070 m; the Klobuchar night-time delay at the zenith: 5 ns
    of light times the obliquity 1 + 16 (0.53 - 0.5)^3."""
    dry = atmosphere.saastamoinen_m(np.radians(45.0), 0.0, np.array([np.pi / 2]), humidity=0.0)
    assert dry[0] == pytest.approx(0.0022768 * 1013.25, rel=1e-12)
    # local time 02:00 at the pierce point (lon 0: 43200 lambda = 0): far from the 14:00 peak
    night = atmosphere.klobuchar_m(K, 0.0, 0.0, np.array([0.0]), np.array([np.pi / 2]), 2 * 3600.0)
    assert night[0] == pytest.approx(299792458.0 * 5e-9 * (1 + 16 * 0.03 ** 3), rel=1e-12)
    low = atmosphere.saastamoinen_m(np.radians(45.0), 0.0, np.radians([90.0, 30.0, 10.0, -1.0]))
    assert 2.3 < low[0] < 2.6 and low[1] == pytest.approx(low[0] * 2, rel=1e-9) and low[3] == 0.0


def test_the_sagnac_term_is_the_earths_turn_during_travel():
    """A satellite 20 000 km above the equator 30 deg east of the receiver: the range grows by
    omega_e (x_s y_r - y_s x_r) / c, here negative (the receiver turns towards it) and tens of m."""
    rx = np.array(pymap3d.geodetic2ecef(0.0, 0.0, 0.0))
    sat = np.array(pymap3d.geodetic2ecef(0.0, 30.0, 2.0e7))[None]
    r, los = geometry.ranges(sat, rx)
    plain = np.linalg.norm(sat[0] - rx)
    assert r[0] - plain == pytest.approx(7.2921151467e-5 * (sat[0, 0] * rx[1] - sat[0, 1] * rx[0]) / 299792458.0)
    assert -40.0 < r[0] - plain < -10.0
    az, el = geometry.azimuth_elevation(0.0, 0.0, los)
    assert az[0] == pytest.approx(np.pi / 2, abs=1e-12) and 0 < el[0] < np.pi / 2


def test_the_signal_models_equal_cssrlibs():
    """300 random receivers (latitude within 80 deg, 0-3 km high), satellites and times: range
    within 1e-6 m, azimuth and elevation within 1e-12 rad, both delays within 1e-9 m."""
    try:
        from cssrlib.gnss import geodist, gpst2time, satazel, tropmodel
        from cssrlib.pntpos import ionKlobuchar
    except ImportError:
        if os.environ.get("LANDNAV_REQUIRE_ORACLES"):
            raise
        pytest.skip("cssrlib (the test-only oracle) is not installed: pip install --no-deps cssrlib bitstruct crccheck")
    rng = np.random.default_rng(1)
    ion = np.array([K.alpha, K.beta])
    worst = np.zeros(4)
    for _ in range(300):
        lat, lon, h = np.radians(rng.uniform(-80, 80)), np.radians(rng.uniform(-180, 180)), rng.uniform(0, 3000)
        tow = rng.uniform(0, 604800)
        rx = np.array(pymap3d.geodetic2ecef(lat, lon, h, deg=False))
        sat = rx + rng.normal(size=3) * 2.2e7
        r, los = geometry.ranges(sat[None], rx)
        rc, ec = geodist(sat, rx)
        az, el = geometry.azimuth_elevation(lat, lon, los)
        azc, elc = satazel(np.array([lat, lon, h]), ec)
        worst[0] = max(worst[0], abs(r[0] - rc))
        worst[1] = max(worst[1], abs(np.remainder(az[0] - azc + np.pi, 2 * np.pi) - np.pi), abs(el[0] - elc))
        if el[0] > 0.05:
            t = gpst2time(2050, tow)
            worst[2] = max(worst[2], abs(atmosphere.klobuchar_m(K, lat, lon, az, el, tow)[0]
                                         - ionKlobuchar(t, np.array([lat, lon, h]), azc, elc, ion)))
            zh, zw, z = tropmodel(t, np.array([lat, lon, h]), elc, 0.7)
            worst[3] = max(worst[3], abs(atmosphere.saastamoinen_m(lat, h, el)[0] - (zh + zw) / np.cos(z)))
    assert worst[0] < 1e-6 and worst[1] < 1e-12 and worst[2] < 1e-9 and worst[3] < 1e-9, worst
