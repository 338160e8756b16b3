"""The real recorded drives of ../shared/data (phone and comma2k19): readers against the
figures their SOURCE.md measured independently, and the processing against what a sound
solution must show (no divergence, the real outage bridged, the comma camera pose)."""

import warnings

import numpy as np
import pymap3d
import pytest

from landnav.errors import DataWarning
from landnav.processing.pipeline import load, run

NSR = "nsr-phone-drives"
CITY = "20201121_152755_city"


def nsr(shared_data, drive, **overrides):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        return load(None, fmt="nsr", drive=shared_data / NSR / drive, overrides=overrides or None)


@pytest.fixture(scope="module")
def city(shared_data):
    cfg, inputs = nsr(shared_data, CITY)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        return inputs, run(inputs, cfg, nominal=True)


@pytest.mark.parametrize("drive, offset_s, acc, gyro", [
    ("20201104_091730", -1604003854.2205, 49925, 49914), ("20201104_093418", -1604003854.2230, 4974, 4981),
    (CITY, -1604940708.6110, 78991, 78978)])
def test_nsr_reader_against_source_md(shared_data, drive, offset_s, acc, gyro):
    """The boot clock's link to UTC is SOURCE.md's median (to 2 ms); the IMU is paired on the
    gyro's instants over the overlap of both streams; fixes at their UTC times (GPS = UTC + 18 s)."""
    _cfg, inp = nsr(shared_data, drive)
    link = inp.notes["clock_link"]
    assert link["boot_to_utc_s"] == pytest.approx(-offset_s, abs=2e-3)
    assert link["leap_seconds"] == 18
    # the gyro grid less the samples outside the accelerometer's span, one increment per interval
    assert gyro - 30 < len(inp.imu) + 1 <= gyro
    assert inp.notes["imu_pairing"]["grid"] == "gyro"
    dt = np.diff(inp.imu.time_s)
    assert np.median(dt) == pytest.approx(0.020, abs=2e-4)
    # fixes on whole UTC seconds after the first few (SOURCE.md), here GPS seconds of week
    frac = np.mod(inp.gnss.time_s[10:], 1.0)
    assert np.mean(np.minimum(frac, 1 - frac) < 2e-3) > 0.99


def test_city_held_fixes_and_glitch_reported(shared_data):
    """533 held fixes (SOURCE.md) are counted and not used; the 2-sample 20 rad/s gyro spike at
    121.88 s after the first accelerometer sample is found and repaired, with its time."""
    with pytest.warns(DataWarning, match="533 held GNSS fixes"):
        cfg, inp = load(None, fmt="nsr", drive=shared_data / NSR / CITY)
    assert inp.notes["gnss_held_fixes"] == 533
    assert len(inp.gnss) == 1525 - 533
    with pytest.warns(DataWarning, match="1 IMU glitch runs"):
        sol = run(inp, cfg)
    (g,) = sol.meta["imu_glitches"]
    t_acc0 = inp.imu.time_s[0] - inp.notes["imu_pairing"]["accel_before_s"]
    assert g["time_s"] - t_acc0 == pytest.approx(121.88, abs=0.03)
    assert g["max_rate_rad_s"] > 10 and g["samples"] <= 3
    # the repaired rates are the neighbours' (about 0.001 rad/s at that standstill), not the spike's
    from landnav.processing.pipeline import prepared
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        fixed = prepared(inp, cfg, {}).imu
    near = np.abs(fixed.time_s - g["time_s"]) < 0.2
    assert np.abs(fixed.dtheta_b[near] / fixed.dt_s[near, None]).max() < 0.01


def test_city_drive_processes_without_divergence(city):
    """The issue's failure (934 of 1251 fixes rejected, 43 % free-inertial): now fewer than 1 %
    of the fixes are rejected, nothing is forced, and the solution starts at the first fix."""
    inputs, sol = city
    s = sol.summary()
    pos = s["updates"]["gnss_position"]
    assert pos["rejected"] < 0.01 * (pos["accepted"] + pos["rejected"])
    assert not sol.updates.forced.any()
    assert s["start_s"] - (inputs.gnss.time_s[0] - sol.meta["gnss_lag_s"]) < 0.05
    # each channel's lag on its own: the positions are stamped early, the filtered course late
    lag = sol.meta["gnss_lag_estimate"]
    assert lag["lag_s"] == pytest.approx(-0.12, abs=0.03) and lag["stamped"] == "early"
    assert lag["velocity"]["lag_s"] == pytest.approx(0.30, abs=0.03) and lag["velocity"]["stamped"] == "late"
    assert lag["correlation"] > 0.95 and lag["velocity"]["correlation"] > 0.95
    # halves of the drive agree on the mounting within 2 deg (issue 8)
    m = sol.meta["mounting"]
    assert np.max(np.abs(np.subtract(*m["halves_deg"]))) < 2.0


def test_city_outage_bridged(city):
    """The real 53 s outage (SOURCE.md: 1067.8 -> 1120.8 s after the first acc sample): the
    smoothed track at the first fix after it is within the fix's own uncertainty. The forward
    one, just before that fix's update (the nominal at the IMU rate; the forward pass at the
    fix is after it), is far off, some 170 m of the 685 m crossed (the phone's inertial drift,
    docs/real-drives.md), but within its own std: N and E over the combined std of the pass
    (its epoch before the fix) and the fix, the sum of z^2 within chi-square(2)'s 99.9 %."""
    from scipy.stats import chi2
    from landnav.fleet.score import _horizontal_m
    inputs, sol = city
    g = inputs.gnss
    t = g.time_s - sol.meta["gnss_lag_s"]
    t_acc0 = inputs.imu.time_s[0] - inputs.notes["imu_pairing"]["accel_before_s"]
    i = int(np.searchsorted(t, t_acc0 + 1100.0))
    assert t[i] - t[i - 1] == pytest.approx(53.0, abs=0.5)
    assert t[i - 1] - t_acc0 == pytest.approx(1067.8, abs=0.5)
    errs = {}
    for name, tr in (("forward", sol.forward), ("smoothed", sol.smoothed)):
        p = tr.at(t[i:i + 1])
        errs[name] = float(_horizontal_m(p.lat_rad, p.lon_rad, p.height_m, g.lat_rad[i:i + 1], g.lon_rad[i:i + 1],
                                         g.height_m[i:i + 1])[0])
    sigma = float(np.hypot(*g.std_ned_m[i, :2]))
    assert errs["smoothed"] < 3 * sigma
    nom = sol.nominal
    j = int(np.searchsorted(nom[:, 0], t[i] - 1e-6))
    ned = pymap3d.geodetic2ned(g.lat_rad[i], g.lon_rad[i], g.height_m[i], *nom[j, 1:4], deg=False)
    sd = sol.forward_std
    k = int(np.searchsorted(sd.time_s, t[i] - 1e-6)) - 1
    z2 = np.array(ned[:2]) ** 2 / (sd.pos_ned_m[k, :2] ** 2 + g.std_ned_m[i, :2] ** 2)
    assert np.hypot(*ned[:2]) > 68.5           # the drift is there: no after-update value is taken
    assert z2.sum() < chi2.ppf(0.999, 2), (ned, sd.pos_ned_m[k])


def test_comma_layouts_agree_and_match_the_pose(shared_data):
    """The npy folders and their CSV copies read to the same data (SOURCE.md: lossless); the
    clock link is the pose's 357697.849502 s; the solution against the camera pose: horizontal
    RMS below the u-blox fixes' own 1.47 m against it, speed within 0.3 m/s."""
    from landnav.evaluate import compare
    from landnav.io.comma import read_pose
    seg = shared_data / "comma2k19-seg"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        cfg, a = load(None, fmt="comma2k19", drive=seg)
        _cfg, b = load(None, fmt="comma2k19", drive=seg / "csv")
    np.testing.assert_array_equal(a.imu.dtheta_b, b.imu.dtheta_b)
    np.testing.assert_array_equal(a.gnss.lat_rad, b.gnss.lat_rad)
    assert a.notes["clock_link"]["gps_tow_minus_boot_s"] == pytest.approx(357697.849502, abs=1e-6)
    assert a.notes["gnss_arrival_latency_s"] == pytest.approx(0.204, abs=0.01)
    assert a.week == 2012 and a.odometer is not None
    ref = read_pose(seg)
    assert ref.time_s[0] == pytest.approx(404106.397)
    sol = run(a, cfg)
    e = compare(sol.forward, ref)
    assert np.sqrt(np.mean(e.horizontal_m ** 2)) < 1.47
    assert np.sqrt(np.mean(np.sum(e.vel_ned_m_s ** 2, axis=1))) < 0.3
    assert sol.summary()["updates"]["odometer"]["accepted"] > 250


def test_cli_process_and_score_a_recorded_drive(shared_data, tmp_path):
    """landnav process/score --format PRESET --drive PATH without --config: the preset's own
    configuration; its warnings on stderr, exit 0, the results folder."""
    import json

    from typer.testing import CliRunner

    from landnav.cli import app
    runner = CliRunner()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        r = runner.invoke(app, ["process", "--format", "nsr", "--drive", str(shared_data / NSR / "20201104_093418"),
                                "--out", str(tmp_path / "p")])
        assert r.exit_code == 0, r.output
        r2 = runner.invoke(app, ["score", "--format", "wid", "--drive", str(shared_data / "wid-car-dev" / "trial09"),
                                 "--withhold", "20:20:50", "--out", str(tmp_path / "s")])
        assert r2.exit_code == 0, r2.output
        bad = runner.invoke(app, ["process", "--format", "gopro", "--drive", str(tmp_path), "--out", str(tmp_path / "x")])
    assert bad.exit_code == 2 and "nsr" in bad.output
    s = json.loads((tmp_path / "p" / "summary.json").read_text())
    assert s["mounting"]["from"].startswith("estimated") and s["reader_notes"]["clock_link"]["leap_seconds"] == 18
    assert (tmp_path / "s" / "scores_growth.csv").exists()
