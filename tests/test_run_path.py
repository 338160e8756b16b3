"""One run path: the same drive through process, batch, demo, outage and score gives the same
trajectory, byte for byte, as landnav.processing.pipeline.run written by write_run; and a
Gyroview log goes through every command with its inclinometer."""

from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from landnav.cli import app
from landnav.fleet.score import parse_spec, score_windows
from landnav.output.results import write_run
from landnav.processing.pipeline import load, run

NAV = ("forward.nav", "smoothed.nav", "std.txt", "smoothed_std.txt", "imu_err.txt", "smoothed_imu_err.txt")


def _cli(*args):
    r = CliRunner().invoke(app, [str(a) for a in args])
    assert r.exit_code == 0, r.output
    return r


def _same(a: Path, b: Path, files=NAV):
    for f in files:
        assert (a / f).read_bytes() == (b / f).read_bytes(), f"{a / f} differs from {b / f}"


def _batch(tmp: Path, config: Path, imu: Path, gnss: Path) -> Path:
    (tmp / "fleet.toml").write_text(f'config = "{config}"\n[[drive]]\nname = "d"\nimu = "{imu}"\ngnss = "{gnss}"\n')
    _cli("batch", tmp / "fleet.toml", "--out", tmp / "batch", "--workers", "1")
    return tmp / "batch" / "d"


@pytest.fixture(scope="module")
def demo_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("demo")
    _cli("demo", "--simulated", "--out", d / "demo")
    return d / "demo"


def test_process_batch_and_demo_give_the_same_trajectory(demo_dir, tmp_path):
    cfg = demo_dir / "config.toml"
    _cli("process", "--config", cfg, "--out", tmp_path / "p")
    _same(demo_dir, tmp_path / "p")
    _same(_batch(tmp_path, cfg, demo_dir / "data" / "imu.txt", demo_dir / "data" / "gnss.txt"), tmp_path / "p")


def test_outage_and_score_are_the_pipeline_with_fixes_withheld(demo_dir, tmp_path):
    cfg_path = demo_dir / "config.toml"
    cfg, inputs = load(cfg_path)
    t0 = float(inputs.imu.time_s[0])
    _cli("outage", "--config", cfg_path, "--outages", "200:230,500:530", "--out", tmp_path / "o")
    write_run(run(inputs, cfg, withhold=[(t0 + 200, t0 + 230), (t0 + 500, t0 + 530)]), tmp_path / "lib_o")
    _same(tmp_path / "o", tmp_path / "lib_o")
    _cli("score", "--config", cfg_path, "--withhold", "20:20:300", "--out", tmp_path / "s")
    windows = score_windows(inputs.gnss, *parse_spec("20:20:300"))
    write_run(run(inputs, cfg, withhold=windows), tmp_path / "lib_s")
    _same(tmp_path / "s", tmp_path / "lib_s")
    scores = pd.read_csv(tmp_path / "s" / "scores.csv")
    assert len(scores) == len(windows) >= 3
    # a MEMS unit with constraints beats straight-line interpolation across 20 s of city driving
    assert scores.smoothed_max_m.mean() < scores.interpolation_max_m.mean()


@pytest.fixture(scope="module")
def survey(tmp_path_factory):
    d = tmp_path_factory.mktemp("survey")
    _cli("thesis", "simulate", "--out", d, "--experiment", "survey", "--seed", "2")
    (d / "full.toml").write_text('''[input]
imu = "gyroview.txt"
gnss = "dgps.txt"
imu_format = "gyroview"
imu_rate_hz = 132
[imu_noise]
arw_deg_sqrt_h = 2.25
vrw_m_s_sqrt_h = 0.15
gyro_bias_std_deg_h = 360
accel_bias_std_mgal = 29420
gyro_scale_std_ppm = 10000
accel_scale_std_ppm = 10000
[gnss]
lever_arm_frd_m = [0.3, 0.0, -0.3]
''')
    return d


def test_a_gyroview_log_goes_through_every_command_alike(survey, tmp_path):
    cfg = survey / "full.toml"
    _cli("process", "--config", cfg, "--out", tmp_path / "p")
    _same(_batch(tmp_path, cfg, survey / "gyroview.txt", survey / "dgps.txt"), tmp_path / "p")
    _cli("outage", "--config", cfg, "--outages", "60:80", "--out", tmp_path / "o")
    _cli("score", "--config", cfg, "--withhold", "10:5:60", "--out", tmp_path / "s")
    for d in ("p", "o", "s"):
        u = pd.read_csv(tmp_path / d / "updates.csv")
        assert ((u.kind == "tilt") & u.accepted).sum() > 100, d    # the inclinometer is used
    c, inputs = load(cfg)
    write_run(run(inputs, c, withhold=score_windows(inputs.gnss, *parse_spec("10:5:60"))), tmp_path / "lib_s")
    _same(tmp_path / "s", tmp_path / "lib_s")
