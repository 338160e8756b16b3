"""KF-GINS's own configuration as KF-GINS reads it: per-axis lists for every imunoise entry (its
example, dataset/kf-gins.yaml of i2Nav-WHU/KF-GINS, gives arw: [0.003, 0.003, 0.003] and so
on), scalars as older copies write them, and per-axis noise carried into the filter."""

import numpy as np
import pytest

from landnav import sim
from landnav.config import load
from landnav.errors import InputError
from landnav.io import write_gnss, write_imu
from landnav.processing.integrate import process

# The example's values (KF-GINS's dataset/kf-gins.yaml, its Leador A15 drive): the layout and
# numbers, written here with our own comments.
EXAMPLE = """# the layout of KF-GINS's example configuration
imupath: "{imu}"
gnsspath: "{gnss}"
outputpath: "{out}"
imudatalen: 7
imudatarate: 200
starttime: {start}
endtime: -1
initpos: [ {lat}, {lon}, {h} ]
initvel: [ {vn}, {ve}, {vd} ]
initatt: [ {roll}, {pitch}, {yaw} ]
initgyrbias: [ 0, 0, 0 ]    # [deg/h]
initaccbias: [ 0, 0, 0 ]    # [mGal]
initgyrscale: [ 0, 0, 0 ]   # [ppm]
initaccscale: [ 0, 0, 0 ]   # [ppm]
initposstd: [ 0.005, 0.004, 0.008 ]
initvelstd: [ 0.003, 0.004, 0.004 ]
initattstd: [ 0.003, 0.003, 0.023 ]
imunoise:
  arw: [0.003, 0.003, 0.003]          # [deg/sqrt(hr)]
  vrw: [0.03, 0.03, 0.03]             # [m/s/sqrt(hr)]
  gbstd: [0.027, 0.027, 0.027]        # [deg/hr]
  abstd: [15.0, 15.0, 15.0]           # [mGal]
  gsstd: [300.0, 300.0, 300.0]        # [ppm]
  asstd: [300.0, 300.0, 300.0]        # [ppm]
  corrtime: 4.0                       # [hr]
antlever:  [ 0.136, -0.301, -0.184 ]
"""


@pytest.fixture(scope="module")
def drive(tmp_path_factory):
    d = tmp_path_factory.mktemp("kfgins_example")
    s = sim.simulate("city", "navigation", 4, rate_hz=200.0, duration_s=240.0, lever_arm_b_m=(0.136, -0.301, -0.184),
                     gnss_std_ned_m=(0.02, 0.02, 0.04), heading_deg=0.0)
    write_imu(d / "imu.txt", s.imu)
    write_gnss(d / "gnss.txt", s.gnss)
    return d, s


def _yaml(folder, s, text=EXAMPLE, **noise):
    t0 = s.truth.state(0)
    body = text.format(imu=folder / "imu.txt", gnss=folder / "gnss.txt", out=folder / "out", start=t0.time_s,
                       lat=np.degrees(t0.lat_rad), lon=np.degrees(t0.lon_rad), h=t0.height_m,
                       vn=t0.v_n[0], ve=t0.v_n[1], vd=t0.v_n[2], roll=np.degrees(t0.rpy_rad[0]),
                       pitch=np.degrees(t0.rpy_rad[1]), yaw=np.degrees(t0.rpy_rad[2]))
    for key, value in noise.items():
        body = "\n".join(f"  {key}: {value}" if line.strip().startswith(f"{key}:") else line for line in body.splitlines())
    p = folder / f"kf-gins-{len(noise)}-{abs(hash(str(noise))) % 10000}.yaml"
    p.write_text(body + "\n")
    return p


def test_kfgins_example_configuration_processes_unchanged(drive):
    from landnav.evaluate import compare
    from landnav.io import read_gnss, read_imu
    folder, s = drive
    cfg = load(_yaml(folder, s))
    assert cfg.get("imu_noise", "arw_deg_sqrt_h") == [0.003] * 3
    sol = process(read_imu(cfg.path("imu")), read_gnss(cfg.path("gnss")), cfg)
    assert compare(sol.smoothed, s.truth).horizontal_m.max() < 0.05
    # a scalar, as older copies write it, is the same three axes
    scalar = load(_yaml(folder, s, arw="0.003", vrw="0.03"))
    assert scalar.settings()["arw"] == cfg.settings()["arw"]
    with pytest.raises(InputError, match=r"imunoise.arw: expected 3 numbers \[deg/sqrt\(h\)\] or one for all axes"):
        load(_yaml(folder, s, arw="[0.003, 0.003]"))


def test_per_axis_noise_goes_where_the_axis_points(drive):
    """A velocity random walk 10x larger on the forward axis than on the others: through a
    60 s GNSS outage heading north, its share of the north velocity std (0.3 m/s/sqrt(h) over
    60 s: 0.039 m/s) is 10x the east's, on top of what both share (tilt, initial velocity:
    0.017 m/s), so north ends 3x above east; the same noise on the right axis swaps them to
    within 5 %; equal axes give equal stds. Averaged over the axes, these runs would be
    indistinguishable."""
    folder, s = drive
    from landnav.io import read_gnss, read_imu
    imu, gnss = read_imu(folder / "imu.txt"), read_gnss(folder / "gnss.txt")
    t0 = s.truth.time_s[0]
    keep = (gnss.time_s < t0 + 20) | (gnss.time_s > t0 + 80)     # a 60 s outage early on, heading north
    from landnav.types import GnssPositions
    g = GnssPositions(gnss.time_s[keep], gnss.lat_rad[keep], gnss.lon_rad[keep], gnss.height_m[keep],
                      gnss.std_ned_m[keep], source=gnss.source)

    def std_ne(vrw):
        sol = process(imu, g, load(_yaml(folder, s, vrw=vrw)))
        k = np.searchsorted(sol.forward_std.time_s, t0 + 79.0)
        return sol.forward_std.vel_ned_m_s[k, :2], sol.forward.rpy_rad[k, 2]

    fwd, yaw = std_ne("[0.3, 0.03, 0.03]")
    right, _ = std_ne("[0.03, 0.3, 0.03]")
    even, _ = std_ne("[0.3, 0.3, 0.3]")
    assert abs(np.degrees(yaw)) < 20           # heading about north at the end of the outage
    assert fwd[0] / fwd[1] > 2.5 and right[1] / right[0] > 2.5, (fwd, right)
    np.testing.assert_allclose(fwd, right[::-1], rtol=0.05)
    assert even[0] / even[1] == pytest.approx(1.0, rel=0.1)
