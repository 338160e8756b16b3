"""The landnav command end to end, and its errors."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from typer.testing import CliRunner

from landnav.cli import app
from landnav.errors import DataWarning
from landnav.io import read_nav

runner = CliRunner()


@pytest.fixture(scope="module")
def simdir(tmp_path_factory):
    d = tmp_path_factory.mktemp("sim")
    r = runner.invoke(app, ["simulate", "--scenario", "straight", "--grade", "perfect", "--seed", "2",
                            "--imu-rate", "100", "--out", str(d)])
    assert r.exit_code == 0, r.output
    return d


def test_simulate_mechanize_evaluate(simdir, tmp_path):
    for f in ("imu.txt", "gnss.txt", "truth.nav", "scenario.json", "imu_err_truth.txt"):
        assert (simdir / f).exists()
    r = runner.invoke(app, ["mechanize", "--imu", str(simdir / "imu.txt"), "--init-from",
                            str(simdir / "truth.nav"), "--out", str(tmp_path / "ins")])
    assert r.exit_code == 0, r.output
    out = tmp_path / "ins" / "mechanized.nav"
    nav, truth = read_nav(out), read_nav(simdir / "truth.nav")
    assert nav.week == truth.week and len(nav) == len(truth)
    r = runner.invoke(app, ["evaluate", "--nav", str(out), "--truth", str(simdir / "truth.nav"),
                            "--json", "--times", "10,60"])
    assert r.exit_code == 0, r.output
    s = json.loads(r.stdout)
    assert s["horizontal_m"]["max"] < 0.02 and set(s["at"]) == {"10", "60"}


def test_mechanize_with_an_explicit_initial_state(simdir, tmp_path):
    truth = read_nav(simdir / "truth.nav")
    st = truth.state(0)
    init = ",".join(f"{x:.12f}" for x in [np.degrees(st.lat_rad), np.degrees(st.lon_rad), st.height_m,
                                          *st.v_n, *np.degrees(st.rpy_rad)])
    r = runner.invoke(app, ["mechanize", "--imu", str(simdir / "imu.txt"), "--init", init,
                            "--init-time", repr(float(st.time_s)), "--out", str(tmp_path / "ins"), "--week", "2345"])
    assert r.exit_code == 0, r.output
    assert read_nav(tmp_path / "ins" / "mechanized.nav").week == 2345


@pytest.mark.parametrize("init, message", [
    ("95,10,100,0,0,0,0,0,30", "latitude 95 deg is outside [-90, 90]"),
    ("45,10,100,0,0,0,0,0,400", "yaw 400 deg is outside"),
    ("45,10,100,0,0,0,0,95,30", "pitch 95 deg is outside"),
    ("45,10,100,300,0,0,0,0,30", "speed 300 m/s is outside"),
])
def test_initial_state_out_of_range(simdir, tmp_path, init, message):
    r = runner.invoke(app, ["mechanize", "--imu", str(simdir / "imu.txt"), "--init", init,
                            "--init-time", "345600", "--out", str(tmp_path / "x")])
    assert r.exit_code == 2 and message in r.output.replace("\n", " ")
    assert not (tmp_path / "x" / "mechanized.nav").exists()


def test_bad_imu_file_names_file_and_line_and_writes_nothing(simdir, tmp_path):
    lines = (simdir / "imu.txt").read_text().splitlines()
    lines[10] = lines[10].replace(" ", " x", 1)
    bad = tmp_path / "imu.txt"
    bad.write_text("\n".join(lines) + "\n")
    r = runner.invoke(app, ["mechanize", "--imu", str(bad), "--init-from", str(simdir / "truth.nav"),
                            "--out", str(tmp_path / "x")])
    text = " ".join(r.output.split())
    assert r.exit_code == 2 and "line 11" in text and "is not a number" in text
    assert not (tmp_path / "x" / "mechanized.nav").exists() and not list(tmp_path.rglob(".*.tmp"))


def test_range_check_from_the_command_line(simdir, tmp_path):
    r = runner.invoke(app, ["mechanize", "--imu", str(simdir / "imu.txt"), "--init-from",
                            str(simdir / "truth.nav"), "--out", str(tmp_path / "x"), "--accel-range", "0.5"])
    assert r.exit_code == 2 and "beyond the sensor range" in " ".join(r.output.split())


def test_help_names_units():
    r = runner.invoke(app, ["mechanize", "--help"])
    assert r.exit_code == 0 and "deg/s" in r.output and "(g)" in r.output
    r = runner.invoke(app, ["simulate", "--help"])
    assert "(Hz)" in r.output and "(m)" in r.output


def test_demo_on_the_bundled_phone_drive(tmp_path):
    """The Quickstart's demo: the real 100 s phone drive shipped in the package with its MIT
    notice; the phone's placeholder accuracy columns are said (DataWarning), the run is scored."""
    from landnav.demo_drive import drive_path
    assert "Copyright 2020 Fedor Baklanov" in (drive_path() / "LICENSE").read_text()
    with pytest.warns(DataWarning, match="placeholder"):
        r = runner.invoke(app, ["demo", "--out", str(tmp_path)], catch_exceptions=False)
    assert r.exit_code == 0, r.output
    for f in ("forward.nav", "smoothed.nav", "summary.json", "summary.md", "report.html", "track.geojson",
              "scores/scores.csv"):
        assert (tmp_path / f).exists(), f
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["updates"]["gnss_position"]["rejected"] <= 3
    assert s["mounting"]["from"].startswith("estimated")
    sc = json.loads((tmp_path / "scores" / "summary.json").read_text())["score"]
    assert sc["smoothed_mean_of_max_m"] < sc["interpolation_mean_of_max_m"]


def test_simulated_demo_writes_its_outputs(tmp_path):
    r = runner.invoke(app, ["demo", "--simulated", "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    for f in ("forward.nav", "smoothed.nav", "std.txt", "updates.csv", "summary.md", "errors.png",
              "outages.csv", "outage_growth.png", "config.toml", "data/imu.txt", "data/truth.nav"):
        assert (tmp_path / f).exists(), f
    acc = json.loads((tmp_path / "accuracy.json").read_text())
    # GNSS/INS with a MEMS unit: decimetres, smoothing better than filtering
    assert acc["forward"]["horizontal_m"]["rms"] < 1.0
    assert acc["smoothed"]["horizontal_m"]["rms"] < acc["forward"]["horizontal_m"]["rms"]
    import pandas as pd
    o = pd.read_csv(tmp_path / "outages.csv")
    assert len(o) == 2 and (o.smoothed_max_m < o.forward_max_m).all()


def test_process_with_a_toml_configuration_and_an_odometer(simdir, tmp_path):
    from landnav.demo import demo_config_text
    from landnav.sim import GRADES
    cfg = tmp_path / "c.toml"
    cfg.write_text(demo_config_text(GRADES["tactical"]).replace("imu_rate_hz = 200", "imu_rate_hz = 100"))
    truth = read_nav(simdir / "truth.nav")
    speed = np.linalg.norm(truth.v_n, axis=1)[::10]
    (tmp_path / "odo.txt").write_text("".join(f"{t:.3f} {v:.4f}\n" for t, v in zip(truth.time_s[::10], speed)))
    out = tmp_path / "out"
    r = runner.invoke(app, ["process", "--config", str(cfg), "--imu", str(simdir / "imu.txt"), "--gnss",
                            str(simdir / "gnss.txt"), "--odometer", str(tmp_path / "odo.txt"), "--out", str(out)])
    assert r.exit_code == 0, r.output
    s = json.loads((out / "summary.json").read_text())
    assert s["updates"]["odometer"]["accepted"] > 100 and s["updates"]["gnss_position"]["accepted"] > 100
    assert "odometer" in r.output


def test_process_reports_bad_input(simdir, tmp_path):
    from landnav.demo import demo_config_text
    from landnav.sim import GRADES
    cfg = tmp_path / "c.toml"
    cfg.write_text(demo_config_text(GRADES["tactical"]))   # says 200 Hz; the data are 100 Hz
    r = runner.invoke(app, ["process", "--config", str(cfg), "--imu", str(simdir / "imu.txt"), "--gnss",
                            str(simdir / "gnss.txt"), "--out", str(tmp_path / "o")])
    assert r.exit_code == 2 and "more than 1 % apart" in " ".join(r.output.split())
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("value", ["two", "0", "-1", " 3", "1.5"])
def test_an_unusable_thread_cap_is_an_error_before_any_work(value):
    r = subprocess.run([sys.executable, "-m", "landnav", "--help"], capture_output=True, text=True,
                       env=os.environ | {"LANDNAV_THREADS": value})
    assert r.returncode == 2 and r.stdout == ""
    assert f"LANDNAV_THREADS={value!r}: expected a whole number of text threads, at least 1" in r.stderr, r.stderr


@pytest.mark.parametrize("value", ["3", ""])   # empty is unset, as in a shell
def test_a_usable_thread_cap_runs(value):
    r = subprocess.run([sys.executable, "-m", "landnav", "--help"], capture_output=True, text=True,
                       env=os.environ | {"LANDNAV_THREADS": value})
    assert r.returncode == 0 and "Usage" in r.stdout, r.stderr


def test_warnings_are_one_line_each_on_the_command_line(tmp_path):
    """The bundled drive's placeholder columns, through the command as a user runs it: each
    warning one ``warning:`` line naming the file, never Python's format (a source path of
    landnav's code, the category, the code line)."""
    from landnav.demo_drive import drive_path
    r = subprocess.run([sys.executable, "-m", "landnav", "process", "--format", "nsr", "--drive", str(drive_path()),
                        "--out", str(tmp_path / "out")], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    said = [x for x in r.stderr.splitlines() if x.startswith("warning: ")]
    assert len(said) == 2 and all("_GNSS.csv: all 99 rows of" in x for x in said), r.stderr
    assert "Warning:" not in r.stderr and ".py:" not in r.stderr


@pytest.mark.parametrize("args", [["characterize", "LOG", "--grade", "nosuch"],
                                  ["simulate", "--out", "OUT", "--grade", "nosuch"],
                                  ["demo", "--simulated", "--scenario", "nosuch", "--out", "OUT"],
                                  ["thesis", "simulate", "--out", "OUT", "--grade", "nosuch"]])
def test_a_mistyped_choice_is_one_error_line(tmp_path, args):
    """No user input ends in a traceback: a mistyped grade or scenario exits 2 with one
    ``error:`` line that lists the valid choices."""
    (tmp_path / "LOG").write_text("0 0 0 0 0 0 0\n")
    args = [str(tmp_path / a) if a in ("LOG", "OUT") else a for a in args]
    r = CliRunner().invoke(app, args)
    assert r.exit_code == 2, r.output
    lines = [x for x in r.output.splitlines() if x.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: ") and "'nosuch'" in lines[0], r.output
    assert "tactical" in lines[0] or "city" in lines[0]


def test_out_is_a_folder_in_every_command(simdir, tmp_path):
    """--out names the folder a command writes into, everywhere: a name that looks like a file's
    (as --out took for convert and mechanize before) is one error line saying what goes there."""
    r = runner.invoke(app, ["mechanize", "--imu", str(simdir / "imu.txt"), "--init-from", str(simdir / "truth.nav"),
                            "--out", str(tmp_path / "ins.nav")])
    assert r.exit_code == 2 and "looks like a file name; this command writes mechanized.nav there" in \
        " ".join(r.output.split())
    r = runner.invoke(app, ["convert", str(simdir / "gnss.txt"), "--out", str(tmp_path / "k")])
    assert r.exit_code == 0 and (tmp_path / "k" / "gnss.txt").exists(), r.output
