"""Automatic mounting and the start at the first fix, on simulated drives whose truth is known:
a unit turned against the vehicle by given angles (the increments rotated by ``C_bv``), and
slow drives (0.5-5 m/s) with cm-level and 0.5 m fixes."""

import numpy as np
import pytest

from landnav import _core, sim
from landnav.config import config_for_grade, with_overrides
from landnav.io.formats import RunInputs
from landnav.processing.pipeline import run
from landnav.sim.motion import accelerate, cruise, stand, turn
from landnav.sim.sensors import grade
from landnav.types import ImuIncrements

GRADE = "mems-automotive"


def cfg(**sections):
    return with_overrides(config_for_grade(grade(GRADE), (0.0, 0.0, 0.0)), {"input": {"imu_rate_hz": 100.0}, **sections},
                          "test")


@pytest.fixture(scope="module")
def city():
    return sim.simulate("city", GRADE, 1, rate_hz=100.0, gnss_std_ned_m=(0.5, 0.5, 1.0), lever_arm_b_m=(0.0, 0.0, 0.0))


def mounted(s, rpy_deg):
    c_bv = _core.dcm_from_euler(np.radians([rpy_deg])).reshape(3, 3)
    return ImuIncrements(s.imu.time_s, s.imu.dtheta_b @ c_bv.T, s.imu.dv_b @ c_bv.T, "mounted", first_dt_s=s.imu.first_dt_s)


@pytest.mark.parametrize("rpy_deg", [(80.0, 5.0, 30.0), (2.0, 4.0, -6.0), (0.0, 0.0, 0.0)])
def test_mounting_estimated(city, rpy_deg):
    """Issue 8: a phone-like mounting (roll 80, pitch 5, yaw 30 deg) within 1 deg; measured
    2026-12-17: within 0.12 deg on each angle, halves within 0.1 deg."""
    sol = run(RunInputs(mounted(city, rpy_deg), city.gnss), cfg(vehicle={"mounting_rpy_deg": "auto"}))
    m = sol.meta["mounting"]
    err = np.angle(np.exp(1j * np.radians(np.subtract(m["rpy_deg"], rpy_deg))))
    assert np.degrees(np.abs(err)).max() < 1.0
    assert np.abs(np.subtract(*m["halves_deg"])).max() < 1.0
    assert np.all(np.isfinite(m["std_deg"]))


def test_nhc_with_the_wrong_mounting_hurts(city):
    """NHC with a 6 deg mounting yaw unknown (zero assumed) pulls the solution sideways: larger
    errors in 30 s outages than with the estimated mounting."""
    from landnav.processing.pipeline import withhold_fixes
    imu = mounted(city, (0.0, 0.0, 6.0))
    t0 = city.truth.time_s[0]
    wins = [(t0 + 400, t0 + 430), (t0 + 800, t0 + 830)]
    gnss = withhold_fixes(city.gnss, wins)
    errs = {}
    for name, mount in (("zero", [0.0, 0.0, 0.0]), ("auto", "auto")):
        sol = run(RunInputs(imu, gnss), cfg(vehicle={"mounting_rpy_deg": mount}))
        e = [np.max(np.hypot(*(_ned(sol.forward.at(city.truth.time_s[m]), city.truth, m)[:2]))) for m in
             (((city.truth.time_s >= a) & (city.truth.time_s < b)) for a, b in wins)]
        errs[name] = float(np.mean(e))
    assert errs["auto"] < 0.5 * errs["zero"]


def _ned(p, truth, m):
    import pymap3d
    return pymap3d.geodetic2ned(p.lat_rad, p.lon_rad, p.height_m, truth.lat_rad[m], truth.lon_rad[m], truth.height_m[m],
                                deg=False)


@pytest.mark.parametrize("speed", [0.5, 2.0, 5.0])
@pytest.mark.parametrize("sigma", [0.02, 0.5])
def test_start_at_first_fix_at_low_speed(speed, sigma):
    """Issue 12: a tractor at 0.5-5 m/s starts at its first fix, the heading from the GNSS
    track (cm fixes at 5 Hz, or 0.5 m at 1 Hz); the heading error within 3 of its stated std,
    which is below 0.5 deg with cm fixes and 2 deg with 0.5 m ones (README, Real drives: the
    table over speeds and seeds)."""
    segs = [stand(10.0), accelerate(4.0, speed * 3.6), cruise(30.0), turn(15.0, 60.0), cruise(30.0)]
    for seed in (1, 2):
        s = sim.simulate(segs, GRADE, seed, rate_hz=100.0, gnss_rate_hz=5.0 if sigma < 0.1 else 1.0,
                         gnss_std_ned_m=(sigma, sigma, 2 * sigma), lever_arm_b_m=(0.0, 0.0, 0.0))
        sol = run(RunInputs(s.imu, s.gnss), cfg())
        first = s.gnss.time_s[s.gnss.time_s >= s.imu.time_s[0]][0]
        assert sol.forward.time_s[0] == pytest.approx(first, abs=0.02)
        a = sol.alignment
        assert a["heading_from"] == "track" and a["at_rest"]
        truth = s.truth.at(np.array([sol.initial.time_s]))
        err = np.degrees(np.angle(np.exp(1j * (sol.initial.rpy_rad[2] - truth.rpy_rad[0, 2]))))
        assert abs(err) < 3 * a["heading_std_deg"]
        assert a["heading_std_deg"] < (0.5 if sigma < 0.1 else 2.0)


def test_heading_after_the_start_chord_is_consistent():
    """The start's heading comes from the first chords of fixes, which the filter then uses as
    updates too. Counted twice, the heading one second after the chord would be overconfident:
    over 12 simulated slow starts its RMS(z) lies in the chi-square band of an honest std
    (sqrt(chi2(12) / 12) at 0.1 % and 99.9 %), measured 1.04 over 24 starts (README)."""
    from scipy.stats import chi2
    z = []
    for speed in (0.5, 2.0, 5.0):
        for sigma in (0.02, 0.5):
            for seed in (1, 2):
                segs = [stand(10.0), accelerate(4.0, speed * 3.6), cruise(30.0), turn(15.0, 60.0), cruise(30.0)]
                s = sim.simulate(segs, GRADE, seed, rate_hz=100.0, gnss_rate_hz=5.0 if sigma < 0.1 else 1.0,
                                 gnss_std_ned_m=(sigma, sigma, 2 * sigma), lever_arm_b_m=(0.0, 0.0, 0.0))
                sol = run(RunInputs(s.imu, s.gnss), cfg())
                k = int(np.searchsorted(sol.forward.time_s, sol.alignment["chord_end_s"] + 1.0))
                truth = s.truth.at(sol.forward.time_s[k:k + 1])
                err = np.angle(np.exp(1j * (sol.forward.rpy_rad[k, 2] - truth.rpy_rad[0, 2])))
                z.append(err / sol.forward_std.att_rpy_rad[k, 2])
    n = len(z)
    rms = float(np.sqrt(np.mean(np.square(z))))
    lo, hi = (float(np.sqrt(chi2.ppf(q, n) / n)) for q in (0.001, 0.999))
    assert lo < rms < hi, (rms, lo, hi)
