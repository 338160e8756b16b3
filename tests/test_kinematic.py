"""The kinematic solution (one filter and smoother over the epochs, gnss.kinematic) against what it
must be: the truth itself where the simulator's measurements are exact, a reflected satellite
left out, a receiver's clock step taken, the phone's standstill through the command line, and
the real Hong Kong canyon drive against its reference at the raw GNSS issue's bar."""

import json
from dataclasses import replace

import numpy as np
import pymap3d
import pytest
from typer.testing import CliRunner

from landnav import sim
from landnav.cli import app
from landnav.gnss import fixes as fx
from landnav.gnss import kinematic, spp
from landnav.io import read_gnss
from landnav.observations import Observations
from landnav.sim import raw_gnss as rg
from landnav.sim.constellation import walker
from test_nex import NEX, assert_near_the_phone_at_rest
from test_spp import HK

EXACT_WITH_CLOCK = rg.RawErrors(0.0, 0.0, (0.0, 0.0), False, True)


@pytest.fixture(scope="module")
def drive():
    s = sim.simulate("straight", "tactical", seed=1, rate_hz=50)
    t0 = s.truth.week * 604800.0 + s.truth.time_s[0]
    eph = walker("GEC", t0, t0 + s.truth.time_s[-1] - s.truth.time_s[0], np.random.default_rng(2))
    return s, eph, rg.simulate_raw(s.truth, eph, seed=3, errors=EXACT_WITH_CLOCK)


def _errors(fixes, r):
    """Each fix's position error over its std, north, east, down, against the simulator's
    antenna at its epoch, and the epochs."""
    k = np.searchsorted(r.epoch_gps_s, np.round([fx.fix_time_s(x) for x in fixes], 3))
    lat, lon, _h = pymap3d.ecef2geodetic(*r.antenna_ecef_m[k].T, deg=False)
    R = fx.c_en(lat, lon)
    ned = np.einsum("nij,nj->ni", R, np.array([x.ecef_m for x in fixes]) - r.antenna_ecef_m[k])
    cov = np.einsum("nij,njk,nlk->nil", R, np.array([x.cov_m2 for x in fixes]), R)
    return ned / np.sqrt(np.einsum("nii->ni", cov)), k


def _with(obs: Observations, change) -> Observations:
    """``obs`` with its code pseudoranges changed by ``change(sat, time, values) -> values``."""
    values = dict(obs.values)
    for code in ("C1C", "C2I"):
        if code in values:
            values[code] = change(obs.sat, obs.time_s, values[code].copy())
    return replace(obs, values=values)


def test_the_models_are_exact_at_the_truth(drive):
    """No atmosphere missed, multipath or noise, the receiver clock on: at the true position,
    velocity, clock and drift every pseudorange's innovation is below a millimetre (the
    first-order Sagnac term) and every Doppler's below 5 mm/s."""
    _s, eph, r = drive
    obs = r.observations
    for i, t in enumerate(np.unique(obs.time_s)):
        s = spp.satellites(eph, float(t), obs.sat, obs.values, np.flatnonzero(obs.time_s == t))
        x = np.zeros(kinematic.DIM)
        x[:3], x[3:6] = r.antenna_ecef_m[i], r.antenna_velocity_ecef_m_s[i]
        x[kinematic.CLK:kinematic.CLK + 4], x[kinematic.DRIFT] = r.clock_m[i], r.drift_m_s[i]
        z, _H, _R, is_pr, _idx = kinematic.measurements(s, x, float(t), rg.KLOBUCHAR)
        assert np.abs(z[is_pr]).max() < 1e-3 and np.abs(z[~is_pr]).max() < 5e-3


def test_exact_measurements_stay_within_the_std(drive):
    """The same measurements through the filter and smoother: every epoch solved in one track,
    each position and velocity within three of its own std (the code's variance is widened for
    its correlation, so the position is known to a metre, not a millimetre)."""
    _s, eph, r = drive
    f, c = kinematic.solve(r.observations, eph, rg.KLOBUCHAR)
    assert c["solved"] == len(r.epoch_gps_s) and c["tracks"] == 1 and c["clock_steps"] == 0
    z, k = _errors(f, r)
    assert np.abs(z).max() < 3.0
    dv = np.array([x.velocity_m_s for x in f]) - r.antenna_velocity_ecef_m_s[k]
    assert np.abs(dv / np.sqrt(np.array([np.diag(x.velocity_cov) for x in f]))).max() < 3.0



def test_a_reflected_satellite_is_left_out_and_a_clock_step_is_taken(drive):
    """One satellite 40 m long for 30 epochs is excluded there and moves nothing; a millisecond
    step of the receiver's clock (every pseudorange 300 km longer from then on) starts that
    clock afresh, counted, and the track goes on."""
    _s, eph, r = drive
    t = np.unique(r.observations.time_s)
    sat = sorted({str(x) for x in r.observations.sat if str(x)[0] == "G"})[0]
    bad = (t[40], t[69])

    def change(sats, time_s, pr):
        pr[(sats.astype(str) == sat) & (time_s >= bad[0]) & (time_s <= bad[1])] += 40.0
        pr[time_s >= t[100]] += 299792.458
        return pr

    f, c = kinematic.solve(_with(r.observations, change), eph, rg.KLOBUCHAR)
    assert c["solved"] == len(t) and c["clock_steps"] >= 1 and c["tracks"] == 1
    z, _k = _errors(f, r)
    assert np.abs(z).max() < 3.0
    inside = [x for x in f if bad[0] <= fx.fix_time_s(x) + 1e-3 and fx.fix_time_s(x) - 1e-3 <= bad[1]]
    assert len(inside) == 30 and all(sat in x.excluded and sat not in x.used for x in inside)


def test_the_command_line_on_the_phones_standstill(tmp_path):
    """`landnav spp --kinematic` on the phone's 120 s at rest: every epoch, near the phone's own
    fixes (five times its stated median accuracy, as the per-epoch test has it), a velocity
    whose std is not smaller than its error (RMS of v / std at most 1 plus its sampling band),
    the summary saying which solution it is."""
    out = tmp_path / "kin"
    r = CliRunner().invoke(app, ["spp", str(NEX), "--kinematic", "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert "120 of 120 epochs solved" in r.output
    assert_near_the_phone_at_rest(read_gnss(out / "gnss.txt"))
    s = json.loads((out / "summary.json").read_text())
    assert s["solution"].startswith("kinematic") and s["counts"]["tracks"] == 1
    # a smoothing window it would not use is said, once, not silently dropped
    r = CliRunner().invoke(app, ["spp", str(NEX), "--kinematic", "--smooth", "30", "--out", str(tmp_path / "k2")])
    assert r.exit_code == 0 and r.output.count("--smooth does not apply") == 1, r.output


def test_hong_kong_canyon_at_the_bar(shared_data):
    """The UrbanNav Tsim Sha Tsui drive (u-blox M8T, GPS + BeiDou) inside its reference's 485 s:
    at least 90 % of the epochs solved with a horizontal RMS of at most 10 m (the raw GNSS
    issue's bar; RTKLIB 2.4.3: 41 % at 10.3 m), where the per-epoch solution has all at 24 m."""
    from landnav.io.rinex_nav import read_rinex_nav
    from landnav.io.rinex_obs import read_rinex_obs
    obs = read_rinex_obs(HK / "COM3_190428_124409.obs")
    nav = read_rinex_nav(HK / "hksc1180.19n", HK / "hksc1180.19b")
    gt = np.loadtxt(HK / "groundTruth_TST.csv", delimiter=",")
    gt_t = gt[:, 0] * 604800 + gt[:, 1]
    f, _c = kinematic.solve(obs, nav.ephemerides, nav.klobuchar["GPS"], obs.approx_position_ecef_m)
    h = []
    for x in f:
        k = np.flatnonzero(np.abs(gt_t - x.time_s) < 0.01)
        if len(k):
            ned = pymap3d.ecef2ned(*x.ecef_m, gt[k[0], 2], gt[k[0], 3], gt[k[0], 4])
            h.append(np.hypot(ned[0], ned[1]))
    assert len(h) >= 0.9 * len(gt) and np.sqrt(np.mean(np.square(h))) <= 10.0, (len(h), np.sqrt(np.mean(np.square(h))))
