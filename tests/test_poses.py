"""The solution at any time: IMU-rate output and poses at event times, against simulator truth."""

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from landnav import sim
from landnav.cli import app
from landnav.config import config_for_grade, toml_section
from landnav.evaluate import compare
from landnav.io import read_imu_errors, read_nav, read_std
from landnav.io.formats import RunInputs
from landnav.output.results import read_results
from landnav.processing.pipeline import run
from landnav.processing.poses import at_times, output_times

LEVER = (0.0, 0.0, -1.0)


@pytest.fixture(scope="module")
def drive():
    g = sim.GRADES["mems-automotive"]
    s = sim.simulate("city", g, 2, lever_arm_b_m=LEVER, outages_s=[(400.0, 430.0)])
    return s, run(RunInputs(s.imu, s.gnss), config_for_grade(g, LEVER), nominal=True)


def _rms(x):
    return float(np.sqrt(np.mean(np.asarray(x) ** 2)))


def test_poses_at_random_events_are_as_good_as_at_the_epochs(drive):
    s, sol = drive
    rng = np.random.default_rng(7)
    t = np.sort(rng.uniform(sol.forward.time_s[0], sol.forward.time_s[-1], 500))
    p = at_times(sol, t)
    ev = compare(p.smoothed, s.truth)
    epochs = compare(sol.smoothed, s.truth)
    h_ev, h_ep = _rms(ev.horizontal_m), _rms(epochs.horizontal_m)
    y_ev, y_ep = _rms(np.degrees(ev.att_rpy_rad[:, 2])), _rms(np.degrees(epochs.att_rpy_rad[:, 2]))
    assert h_ev < 1.05 * h_ep + 0.01, (h_ev, h_ep)
    assert y_ev < 1.05 * y_ep + 0.01, (y_ev, y_ep)
    # the forward pass between epochs is the mechanization itself: as good as at the epochs
    assert _rms(compare(p.forward, s.truth).horizontal_m) < 1.05 * _rms(compare(sol.forward, s.truth).horizontal_m) + 0.01


def test_at_the_epochs_the_poses_are_the_epochs(drive):
    _s, sol = drive
    p = at_times(sol, sol.forward.time_s)
    for a, b in ((p.forward, sol.forward), (p.smoothed, sol.smoothed)):
        np.testing.assert_array_equal(a.lat_rad, b.lat_rad)
        np.testing.assert_array_equal(a.rpy_rad, b.rpy_rad)
    np.testing.assert_array_equal(p.smoothed_std.pos_ned_m, sol.smoothed_std.pos_ned_m)


def test_imu_rate_output_is_the_nominal_between_epochs(drive):
    s, sol = drive
    t = output_times(sol, s.imu.time_s, "imu")
    p = at_times(sol, t)
    assert np.allclose(np.diff(t), 0.005)
    # one IMU step of the forward output moves as far as the truth does (no jumps but at fixes)
    step = np.hypot(*compare(p.forward, s.truth).pos_ned_m[:, :2].T)
    assert np.percentile(np.abs(np.diff(step)), 99) < 0.01
    with pytest.raises(Exception, match="does not divide"):
        output_times(sol, s.imu.time_s, 30.0)


def test_process_writes_100_hz_and_events(tmp_path):
    s = sim.simulate("straight", "tactical", 1, lever_arm_b_m=LEVER, week=2400)
    sim.write(s, tmp_path / "data")
    cfg = config_for_grade(sim.GRADES["tactical"], LEVER)
    (tmp_path / "c.toml").write_text('[input]\nimu = "data/imu.txt"\ngnss = "data/gnss.txt"\ngps_week = 2400\n'
                                     + toml_section(cfg, "imu_noise") + toml_section(cfg, "gnss"))
    t0, t1 = s.truth.time_s[0], s.truth.time_s[-1]
    events = [t1 - 5.0, t0 + 100.0, t1 + 50.0, t0 + 100.0]      # any order, a repeat, one outside
    (tmp_path / "events.txt").write_text("# camera triggers\n" + "\n".join(f"{x:.6f}" for x in events) + "\n")
    r = CliRunner().invoke(app, ["process", "--config", str(tmp_path / "c.toml"), "--out", str(tmp_path / "o"),
                                 "--rate", "100", "--at", str(tmp_path / "events.txt"), "--export", "csv"])
    assert r.exit_code == 0, r.output
    nav = read_nav(tmp_path / "o" / "smoothed.nav")
    np.testing.assert_allclose(np.diff(nav.time_s), 0.01, atol=1e-9)
    # the stds and IMU errors stay at the 5 Hz covariance epochs; read back, they are
    # interpolated to the trajectory's times
    std = read_std(tmp_path / "o" / "smoothed_std.txt")
    np.testing.assert_allclose(np.diff(std.time_s), 0.2, atol=1e-9)
    assert len(read_imu_errors(tmp_path / "o" / "imu_err.txt").time_s) == len(std.time_s)
    res = read_results(tmp_path / "o")
    tr, sd = res.solution("smoothed")
    assert len(sd.time_s) == len(tr.time_s) == len(nav)
    on = np.isin(np.round(tr.time_s, 6), np.round(std.time_s, 6))
    np.testing.assert_allclose(sd.pos_ned_m[on], std.pos_ned_m[np.isin(np.round(std.time_s, 6), np.round(tr.time_s, 6))])
    track = pd.read_csv(tmp_path / "o" / "track.csv")
    assert len(track) == len(nav) and np.isfinite(track.std_north_m).all()
    rows = [line.split() for line in (tmp_path / "o" / "events.nav").read_text().splitlines() if not line.startswith("#")]
    assert [float(r[1]) for r in rows] == pytest.approx(events)
    assert [r[-1] for r in rows][2] == "outside" and rows[1][2:] == rows[3][2:]
    assert rows[0][-1] in ("gnss", "constrained", "free")
    e = compare(read_nav(tmp_path / "o" / "smoothed.nav"), s.truth)
    assert _rms(e.horizontal_m) < 0.5


def test_states_at_the_output_rate_when_asked(tmp_path):
    s = sim.simulate("straight", "tactical", 1, lever_arm_b_m=LEVER, week=2400)
    sim.write(s, tmp_path / "data")
    cfg = config_for_grade(sim.GRADES["tactical"], LEVER)
    (tmp_path / "c.toml").write_text('[input]\nimu = "data/imu.txt"\ngnss = "data/gnss.txt"\ngps_week = 2400\n'
                                     '[output]\nrate_hz = 50\nstates_at_rate = true\n'
                                     + toml_section(cfg, "imu_noise") + toml_section(cfg, "gnss"))
    r = CliRunner().invoke(app, ["process", "--config", str(tmp_path / "c.toml"), "--out", str(tmp_path / "o")])
    assert r.exit_code == 0, r.output
    nav = read_nav(tmp_path / "o" / "forward.nav")
    np.testing.assert_allclose(np.diff(nav.time_s), 0.02, atol=1e-9)
    for name in ("std.txt", "smoothed_std.txt"):
        np.testing.assert_array_equal(read_std(tmp_path / "o" / name).time_s, nav.time_s)
    for name in ("imu_err.txt", "smoothed_imu_err.txt"):
        np.testing.assert_array_equal(read_imu_errors(tmp_path / "o" / name).time_s, nav.time_s)
    assert read_results(tmp_path / "o").summary["output"]["states_at"] == "output times"


def test_block_by_block_writes_the_bytes_of_one_pass(drive, tmp_path, monkeypatch):
    import landnav.output.results as results
    s, sol = drive
    t = output_times(sol, s.imu.time_s, 10.0)
    results.write_run(sol, tmp_path / "one", times=t, states_at_times=True)
    monkeypatch.setattr(results, "OUTPUT_BLOCK", 777)    # blocks that end anywhere in an epoch interval
    results.write_run(sol, tmp_path / "blocks", times=t, states_at_times=True)
    for name in ("forward.nav", "smoothed.nav", "std.txt", "smoothed_imu_err.txt"):
        assert (tmp_path / "one" / name).read_bytes() == (tmp_path / "blocks" / name).read_bytes(), name
