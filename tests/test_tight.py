"""Tight coupling against what it is for: the simulator's orchard rows, where a receiver gives no
fix below four satellites and the tightly coupled filter still takes the two or three left; the
real phone city drive's withholding score with three satellites kept in each window, its std
against the errors; the command line (process, score --keep-satellites) and the results folder
(updates.csv and summary.json by satellite)."""

import json
import warnings

import numpy as np
import pymap3d
import pytest
from typer.testing import CliRunner

from landnav import sim
from landnav.cli import app
from landnav.errors import DataWarning
from landnav.evaluate import compare
from landnav.gnss import fixes as gnss_fixes
from landnav.gnss import spp, tight
from landnav.output.results import read_results, write_run
from landnav.processing.integrate import process
from landnav.sim import GRADES
from landnav.sim import raw_gnss as rg
from test_integration import datasheet_config


@pytest.fixture(scope="module")
def orchard():
    return orchard_runs()


def orchard_runs(errors=None, seed=1, biases=False, told=False):
    """The simulated city drive (mems-automotive, 20 min) with an orchard row of 40 s every
    100 s: the loosely coupled filter on the single-point fixes of the raw GNSS (none where
    fewer than four satellites are above the mask), the tightly coupled one on its satellites
    (with ``gnss.satellite_biases`` where ``biases``), and those fixes. ``errors``: the raw GNSS
    simulator's (``RawErrors``), by default its defaults; ``seed``: the raw GNSS's. ``told``: an
    oracle for white-noise-only errors, the tightly coupled filter given the simulator's own
    variances (the code's by C/N0 without the atmosphere models' errors, white; the Doppler's
    0.03 m/s at 45 dB-Hz instead of 0.1)."""
    s = sim.simulate("city", "mems-automotive", 1, lever_arm_b_m=(0.0, 0.0, -1.0))
    span = s.truth.time_s[-1] - s.truth.time_s[0]
    scenes = [rg.orchard(a, a + 40.0) for a in np.arange(60.0, span - 60.0, 100.0)]
    s, raw, eph = sim.with_raw_gnss(s, "GEC", scenes, seed=seed, errors=errors)
    fixes, _counts = spp.solve(raw.observations, eph, rg.KLOBUCHAR)
    gnss, week = gnss_fixes.positions(fixes, "single-point fixes")
    x, y, z = pymap3d.geodetic2ecef(gnss.lat_rad, gnss.lon_rad, gnss.height_m, deg=False)
    sats = tight.satellites(raw.observations, eph, rg.KLOBUCHAR, gnss.time_s + week * 604800.0,
                            np.column_stack([x, y, z]))
    cfg = datasheet_config(GRADES["mems-automotive"])
    loose = process(s.imu, gnss, cfg)
    cfg.values["gnss"]["satellite_biases"] = biases
    if told:
        col = {c: i for i, c in enumerate(tight.COLUMNS)}
        sats.table[:, col["range_var_m2"]] -= sats.table[:, col["range_slow_var_m2"]]
        sats.table[:, col["range_slow_var_m2"]] = 0.0
        sats.table[:, col["rate_var"]] *= (rg.DOPPLER_NOISE_M_S / spp.DOPPLER_SIGMA_M_S) ** 2
        cfg.values["gnss"]["code_correlation_s"] = 0.0
    return s, scenes, sats, loose, process(s.imu, gnss, cfg, satellites=sats), gnss


def _window_max(sol_pass, s, scenes):
    e = compare(sol_pass, s.truth)
    t = e.time_s - s.truth.time_s[0]
    return np.array([e.horizontal_m[(t >= w.start_s) & (t < w.end_s)].max() for w in scenes])


def test_orchard_rows_are_held_by_the_satellites_left(orchard):
    """Rows leaving 1-11 satellites (3 in most): the tightly coupled forward pass's worst error
    in a row and its mean over the rows below the loosely coupled one's, which has no fix in
    the rows where fewer than four satellites are above the mask."""
    s, scenes, sats, loose, tc, _gnss = orchard
    rel = sats.time_s - s.truth.time_s[0]
    n = sats.per_epoch()
    few = np.array([n[(rel >= w.start_s) & (rel < w.end_s)].min() < 4 for w in scenes])
    assert few.sum() >= 6                 # the premise: most rows leave fewer than a fix needs
    lo, ti = _window_max(loose.forward, s, scenes), _window_max(tc.forward, s, scenes)
    assert ti.max() < lo.max() and ti[few].mean() < lo[few].mean(), (lo, ti)
    # the satellites below four were used, not only counted
    u = tc.updates
    pr_t = u.time_s[(u.kind == "pseudorange") & u.accepted]
    in_rows = np.zeros(len(pr_t), bool)
    for w in np.array(scenes)[few]:
        in_rows |= (pr_t - s.truth.time_s[0] >= w.start_s) & (pr_t - s.truth.time_s[0] < w.end_s)
    assert in_rows.sum() > 100


def test_the_tight_run_reports_satellites_and_reads_back(orchard, tmp_path):
    """summary.json counts the satellites used per epoch and per satellite; updates.csv names
    each pseudorange's and Doppler's satellite and reads back equal."""
    _s, _scenes, sats, _loose, tc, _gnss = orchard
    write_run(tc, tmp_path)
    summary = json.loads((tmp_path / "summary.json").read_text())
    got = summary["satellites"]
    assert got["epochs_with_pseudoranges"] <= len(sats.time_s)
    assert sum(got["epochs_by_satellites_used"].values()) == got["epochs_with_pseudoranges"]
    assert set(got["per_satellite"]) <= set(sats.names)
    total = sum(v["pseudorange_accepted"] + v["pseudorange_rejected"] for v in got["per_satellite"].values())
    # every satellite of the epochs inside the processed span (it starts after the alignment)
    t0, t1 = tc.forward.time_s[0], tc.forward.time_s[-1]
    inside = (sats.time_s > t0 + 1e-9) & (sats.time_s <= t1 + 1e-9)
    assert total == int((tc.updates.kind == "pseudorange").sum()) == int(sats.per_epoch()[inside].sum())
    back = read_results(tmp_path).updates
    # written to 12 significant digits
    assert np.array_equal(back.satellite, tc.updates.satellite) and np.array_equal(back.kind, tc.updates.kind)
    assert np.array_equal(back.accepted, tc.updates.accepted)
    assert np.allclose(back.innovation_1, tc.updates.innovation_1, rtol=1e-11, atol=0, equal_nan=True)


def test_satellite_bias_states_carry_the_missed_atmosphere(orchard):
    """gnss.satellite_biases gives every satellite of the orchard drive (19 over 20 min, fewer
    than the slots) a bias state, started at its atmosphere variance: the slow variance the
    single-point rule puts in each pseudorange's, its share of the total as that rule has it;
    the smoothed std then covers the biases the white run averages away. (The std's honesty
    with bias states is the engine's test, over 60 draws of the biases: tight.rs.)"""
    s, _scenes, sats, _loose, tc, gnss = orchard
    col = {c: i for i, c in enumerate(tight.COLUMNS)}
    slow, total = sats.table[:, col["range_slow_var_m2"]], sats.table[:, col["range_var_m2"]]
    assert np.all(slow > 0) and np.all(slow < total)
    el = sats.elevation_rad
    assert np.median(slow[el < np.radians(30)]) > np.median(slow[el > np.radians(60)])
    cfg = datasheet_config(GRADES["mems-automotive"])
    cfg.values["gnss"]["satellite_biases"] = True
    on = process(s.imu, gnss, cfg, satellites=sats)
    b = on.satellite_summary()["satellite_bias_states"]
    assert b == {"satellites_given_one": len(np.unique(sats.table[:, col["satellite"]])), "pseudoranges_without_one": 0}
    assert tc.satellite_summary()["satellite_bias_states"]["satellites_given_one"] == 0
    ratio = np.median(on.smoothed_std.pos_ned_m[:, :2] / tc.smoothed_std.pos_ned_m[:, :2], axis=0)
    assert np.all(ratio > 1.5), ratio


def test_keeping_satellites_keeps_the_highest(orchard):
    """Withheld windows with two kept: two satellites an epoch there, the two highest."""
    _s, _scenes, sats, _loose, _tc, _gnss = orchard
    a, b = float(sats.time_s[100]), float(sats.time_s[130])
    kept = sats.withheld([(a, b)], keep=2)
    n = kept.per_epoch()
    inside = (sats.time_s >= a) & (sats.time_s < b)
    assert (n[inside] == np.minimum(sats.per_epoch()[inside], 2)).all()
    assert (n[~inside] == sats.per_epoch()[~inside]).all()
    k = int(np.flatnonzero(inside)[0])
    el = sats.elevation_rad[sats.offsets[k]:sats.offsets[k + 1]]
    assert np.allclose(np.sort(kept.elevation_rad[kept.offsets[k]:kept.offsets[k + 1]]), np.sort(el)[-2:])
    assert len(sats.withheld([(a, b)], keep=0).table) < len(sats.table)


TIGHT = """
[input]
imu = "imu.txt"
gnss = "obs.rnx"
gnss_nav = "nav.rnx"
imu_rate_hz = 100

[imu_noise]
arw_deg_sqrt_h = 0.15
vrw_m_s_sqrt_h = 0.03
gyro_bias_std_deg_h = 20.0
accel_bias_std_mgal = 980.665
gyro_scale_std_ppm = 500.0
accel_scale_std_ppm = 500.0
corr_time_h = 1.0

[gnss]
lever_arm_frd_m = [0.0, 0.0, -1.0]
coupling = "tight"
"""


def test_process_and_score_tightly_from_rinex(tmp_path):
    """A simulated drive's RINEX through the commands: process and score --keep-satellites 2
    write results naming satellites; keeping satellites of a loosely coupled run is one error."""
    r = CliRunner()
    out = r.invoke(app, ["simulate", "--scenario", "straight", "--grade", "mems-automotive", "--imu-rate", "100",
                         "--raw-gnss", "GE", "--scene", "orchard:40:70", "--out", str(tmp_path)])
    assert out.exit_code == 0, out.output
    (tmp_path / "tight.toml").write_text(TIGHT)
    out = r.invoke(app, ["process", "--config", str(tmp_path / "tight.toml"), "--out", str(tmp_path / "run")])
    assert out.exit_code == 0, out.output
    assert "pseudorange" in out.output
    assert "satellite" in (tmp_path / "run" / "updates.csv").read_text().splitlines()[0].split(",")
    out = r.invoke(app, ["report", str(tmp_path / "run"), "--truth", str(tmp_path / "truth.nav")])
    assert out.exit_code == 0, out.output
    assert (tmp_path / "run" / "satellites.png").stat().st_size > 10_000
    assert "satellites used an epoch" in (tmp_path / "run" / "report.html").read_text()
    out = r.invoke(app, ["score", "--config", str(tmp_path / "tight.toml"), "--out", str(tmp_path / "score"),
                         "--withhold", "10:20:30", "--keep-satellites", "2"])
    assert out.exit_code == 0, out.output
    summary = json.loads((tmp_path / "score" / "summary.json").read_text())
    assert summary["coupling"] == "tight" and summary["kept_satellites_per_epoch"] == 2
    back = read_results(tmp_path / "score")
    u = back.updates[back.updates.kind == "pseudorange"]
    for a, b in summary["withheld_windows_s"]:
        times, n = np.unique(u.time_s[(u.time_s >= a - 1e-3) & (u.time_s < b - 1e-3)], return_counts=True)
        assert len(times) and n.max() <= 2
    loose = TIGHT.replace('coupling = "tight"', "").replace('gnss = "obs.rnx"', 'gnss = "gnss.txt"')
    (tmp_path / "loose.toml").write_text(loose)
    out = r.invoke(app, ["score", "--config", str(tmp_path / "loose.toml"), "--out", str(tmp_path / "s2"),
                         "--keep-satellites", "2"])
    assert out.exit_code == 2 and "tight" in out.output and "Traceback" not in out.output
    # the loose configuration made tight on the command line, the navigation file named there
    out = r.invoke(app, ["process", "--config", str(tmp_path / "loose.toml"), "--coupling", "tight", "--gnss",
                         str(tmp_path / "obs.rnx"), "--nav", str(tmp_path / "nav.rnx"), "--out", str(tmp_path / "r2")])
    assert out.exit_code == 0, out.output
    assert (tmp_path / "r2" / "updates.csv").read_bytes() == (tmp_path / "run" / "updates.csv").read_bytes()


def _city_score(shared_data, tmp_path, tight_mode: bool):
    from landnav.fleet.score import score
    from landnav.processing.pipeline import load
    drive = shared_data / "nsr-phone-drives" / "20201121_152755_city"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        over = {"gnss": {"coupling": "tight"}} if tight_mode else None
        cfg, inputs = load(None, drive=drive, fmt="nsr", overrides=over)
        return score(inputs, cfg, "20:20:50", keep_satellites=3 if tight_mode else 0)


def test_phone_city_drive_with_three_satellites_kept(shared_data, tmp_path):
    """The real city drive, fixes withheld 20 s in every 50 s: with three satellites kept in each
    window the tightly coupled forward pass's mean largest error is at most half the loosely
    coupled one's, which has nothing there; its std honest at the withheld fixes (RMS(z) per
    pass within 0.5-1.5, the fixes' own stated accuracy counted)."""
    loose, tc = _city_score(shared_data, tmp_path, False), _city_score(shared_data, tmp_path, True)
    ls, ts = loose.summary(), tc.summary()
    assert ts["forward_mean_of_max_m"] <= 0.5 * ls["forward_mean_of_max_m"], (ts, ls)
    for name, c in ts["consistency"].items():
        assert 0.5 <= c["rms_z"] <= 1.5, (name, c)


def test_a_batch_reruns_a_tight_drive_whose_navigation_file_changed(tmp_path):
    """The navigation files a drive's configuration names are part of what it ran on."""
    import os

    from landnav.fleet.batch import ran_on
    from landnav.fleet.manifest import Drive
    for name in ("imu.txt", "obs.rnx", "nav.rnx"):
        (tmp_path / name).write_text("x\n")
    (tmp_path / "tight.toml").write_text(TIGHT)
    d = Drive("a", str(tmp_path / "imu.txt"), str(tmp_path / "obs.rnx"), str(tmp_path / "tight.toml"))
    before = ran_on(d)
    os.utime(tmp_path / "nav.rnx", ns=(1, 1))
    assert ran_on(d) != before
