"""Configurations: a KF-GINS YAML file runs unchanged; bad keys and values are named."""

import numpy as np
import pytest
from typer.testing import CliRunner

from landnav import InputError, sim
from landnav.cli import app
from landnav.config import load
from landnav.evaluate import compare
from landnav.io import read_nav

runner = CliRunner()

KFGINS_YAML = """\
# KF-GINS configuration file (the layout of KF-GINS's dataset/kf-gins.yaml)

# imudata and gnssdata filepath
imupath: "imu.txt"
gnsspath: "gnss.txt"

# output folder path
outputpath: "result"

# IMU data columns, only use the first seven columns
imudatalen: 7
# IMU datarate [Hz]
imudatarate: 200

# processing interval[s]
# process until the imufile end if set endtime to -1
starttime: {start}
endtime: -1

# initial position, latitude, longitude, altitude. [deg, deg, m]
initpos: [ {lat}, {lon}, {h} ]
# initial velocity, speed in the directions of north, east and down. [m/s, m/s, m/s]
initvel: [ 0.0, 0.0, 0.0 ]
# initial attitude, euler angle(ZYX), roll, pitch and yaw [deg, deg, deg]
initatt: [ {roll}, {pitch}, {yaw} ]

# initial IMU bias and scale error, gyroscope and accelerometer
initgyrbias: [ 0, 0, 0 ]    # [deg/h]
initaccbias: [ 0, 0, 0 ]    # [mGal]
initgyrscale: [ 0, 0, 0 ]   # [ppm]
initaccscale: [ 0, 0, 0 ]   # [ppm]

# initial state std
initposstd: [ 0.1, 0.1, 0.2 ]       # [m, m, m]
initvelstd: [ 0.05, 0.05, 0.05 ]    # [m/s, m/s, m/s]
initattstd: [ 0.1, 0.1, 0.5 ]       # [deg, deg, deg]

# IMU noise parameters
imunoise:
  arw: 0.05          # [deg/sqrt(h)]
  vrw: 0.03          # [m/s/sqrt(h)]
  gbstd: 1.0         # [deg/h]
  abstd: 300.0       # [mGal]
  gsstd: 100.0       # [ppm]
  asstd: 100.0       # [ppm]
  corrtime: 1.0      # [h]

# antenna lever, forward, right and down [m]
antlever: [ 0.0, 0.0, -1.0 ]
"""


@pytest.fixture(scope="module")
def kfgins_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("kfgins")
    s = sim.simulate("straight", "tactical", 5, gnss_std_ned_m=(0.05, 0.05, 0.1), lever_arm_b_m=(0.0, 0.0, -1.0))
    sim.write(s, d)
    st = s.truth.state(1)
    (d / "kf-gins.yaml").write_text(KFGINS_YAML.format(
        start=f"{st.time_s:.3f}", lat=f"{np.degrees(st.lat_rad):.10f}", lon=f"{np.degrees(st.lon_rad):.10f}",
        h=f"{st.height_m:.3f}", roll=f"{np.degrees(st.rpy_rad[0]):.6f}", pitch=f"{np.degrees(st.rpy_rad[1]):.6f}",
        yaw=f"{np.degrees(st.rpy_rad[2]):.6f}"))
    return d


def test_kf_gins_yaml_and_data_run_unchanged(kfgins_dir):
    r = runner.invoke(app, ["process", "--config", str(kfgins_dir / "kf-gins.yaml")])
    assert r.exit_code == 0, r.output
    out = kfgins_dir / "result"
    for f in ("forward.nav", "smoothed.nav", "imu_err.txt", "std.txt", "smoothed_imu_err.txt",
              "smoothed_std.txt", "updates.csv", "summary.json"):
        assert (out / f).exists(), f
    truth = read_nav(kfgins_dir / "truth.nav")
    e = compare(read_nav(out / "forward.nav"), truth)
    assert np.sqrt(np.mean(e.horizontal_m ** 2)) < 0.1
    cfg = load(kfgins_dir / "kf-gins.yaml")
    # KF-GINS semantics: configured start, GNSS positions only
    assert cfg.dialect == "kf-gins" and not cfg.get("nhc", "enabled") and not cfg.get("zupt", "enabled")
    import pandas as pd
    u = pd.read_csv(out / "updates.csv")
    assert set(u.kind) == {"gnss_position"}
    assert list(u.columns[:3]) == ["time_s", "kind", "dim"] and "innovation_unit" in u.columns


def _edit(kfgins_dir, tmp_path, old, new):
    text = (kfgins_dir / "kf-gins.yaml").read_text()
    assert old in text
    p = tmp_path / "bad.yaml"
    p.write_text(text.replace(old, new))
    return p, text.replace(old, new)


@pytest.mark.parametrize("old, new, message", [
    ("imunoise:", "imunoize:", "unknown key 'imunoize'; did you mean 'imunoise'?"),
    ("  gbstd: 1.0", "  gbsdt: 1.0", "unknown key imunoise.gbsdt; did you mean 'gbstd'?"),
    ("  arw: 0.05", "  arw: 1000000.0", "imunoise.arw: 1000000.0 is outside [1e-06, 100] deg/sqrt(h)"),
    ("initvelstd: [ 0.05, 0.05, 0.05 ]", "initvelstd: [ 0.05, 0.05 ]", "initvelstd: expected 3 numbers"),
])
def test_bad_yaml_is_named_with_line_and_hint(kfgins_dir, tmp_path, old, new, message):
    p, text = _edit(kfgins_dir, tmp_path, old, new)
    with pytest.raises(InputError) as ei:
        load(p)
    assert message in str(ei.value)
    line = text.splitlines()[ei.value.line - 1]
    assert new.split(":")[0].strip() in line


def test_yaw_beyond_360_and_missing_keys(kfgins_dir, tmp_path):
    text = (kfgins_dir / "kf-gins.yaml").read_text()
    i = text.index("initatt: [")
    j = text.index("]", i)
    p = tmp_path / "yaw.yaml"
    p.write_text(text[:i] + "initatt: [ 0.0, 0.0, 400.0 ]" + text[j + 1:])
    with pytest.raises(InputError, match=r"initatt: 400.0 is outside \[-360, 360\] deg") as ei:
        load(p)
    assert ei.value.line == text[:i].count("\n") + 1
    p.write_text(text[:i] + text[j + 1:])
    with pytest.raises(InputError, match="missing key 'initatt'"):
        load(p)


def test_toml_misspelt_key_and_section(tmp_path):
    p = tmp_path / "c.toml"
    p.write_text("[imu_noise]\narw_deg_sqrt_h = 0.1\nvrw_m_s_sqrt_hr = 0.1\n")
    with pytest.raises(InputError, match="unknown key imu_noise.vrw_m_s_sqrt_hr; did you mean 'vrw_m_s_sqrt_h'") as ei:
        load(p)
    assert ei.value.line == 3
    p.write_text("[imu_nosie]\narw_deg_sqrt_h = 0.1\n")
    with pytest.raises(InputError, match=r"unknown section \[imu_nosie\]; did you mean 'imu_noise'") as ei:
        load(p)
    assert ei.value.line == 1
    p.write_text("[imu_noise]\narw_deg_sqrt_h = 0.1\n")
    with pytest.raises(InputError, match="missing key 'imu_noise.vrw_m_s_sqrt_h'"):
        load(p)
    noise = ("[imu_noise]\narw_deg_sqrt_h = 0.1\nvrw_m_s_sqrt_h = 0.1\ngyro_bias_std_deg_h = 10\n"
             "accel_bias_std_mgal = 100\ngyro_scale_std_ppm = 100\naccel_scale_std_ppm = 100\n")
    p.write_text(noise + "[filter]\ncovariance_rate_hz = 'fast'\n")
    with pytest.raises(InputError, match="covariance_rate_hz: expected a finite number"):
        load(p)


def test_outage_command_end_to_end(kfgins_dir, tmp_path):
    out = tmp_path / "o"
    r = runner.invoke(app, ["outage", "--config", str(kfgins_dir / "kf-gins.yaml"), "--out", str(out),
                            "--outages", "100:120,200:220", "--truth", str(kfgins_dir / "truth.nav")])
    assert r.exit_code == 0, r.output
    import pandas as pd
    t = pd.read_csv(out / "outages.csv")
    assert len(t) == 2 and (t.forward_max_m > 0).all() and (out / "outage_growth.png").stat().st_size > 10_000
    r = runner.invoke(app, ["outage", "--config", str(kfgins_dir / "kf-gins.yaml"), "--out", str(out),
                            "--every", "100", "--length", "20"])
    assert r.exit_code == 0, r.output
    r = runner.invoke(app, ["outage", "--config", str(kfgins_dir / "kf-gins.yaml"), "--out", str(out)])
    assert r.exit_code != 0 and "give --outages, or --every with --length" in " ".join(r.output.split())


def test_every_section_round_trips_through_toml(tmp_path):
    from landnav import sim
    from landnav.config import SCHEMA, load, toml_section
    from landnav.config import config_for_grade
    cfg = config_for_grade(sim.GRADES["mems-automotive"])
    (tmp_path / "all.toml").write_text("".join(toml_section(cfg, s) for s in SCHEMA))
    again = load(tmp_path / "all.toml")
    assert again.values == cfg.values
