"""File formats: exact round trips and one clear error per kind of bad input."""

import warnings

import numpy as np
import pytest

from landnav import DataWarning, InputError, sim
from landnav.io import (read_gnss, read_imu, read_imu_errors, read_nav, read_std, write_gnss, write_imu,
                        write_imu_errors, write_nav, write_std)
from landnav.types import GnssPositions, StateStd


@pytest.fixture(scope="module")
def small():
    return sim.simulate("straight", "mems-automotive", seed=4, rate_hz=100.0, n_outliers=2)


def _same_text_after_round_trip(tmp_path, write, read, obj, name):
    p1, p2 = tmp_path / f"a_{name}", tmp_path / f"b_{name}"
    write(p1, obj)
    back = read(p1)
    write(p2, back)
    assert p1.read_text() == p2.read_text()
    return back


def test_imu_round_trip_is_bit_exact(tmp_path, small):
    back = _same_text_after_round_trip(tmp_path, write_imu, read_imu, small.imu, "imu.txt")
    np.testing.assert_array_equal(back.dtheta_b, small.imu.dtheta_b)
    np.testing.assert_array_equal(back.dv_b, small.imu.dv_b)
    np.testing.assert_allclose(back.time_s, small.imu.time_s, rtol=0, atol=5e-10)


def test_nav_round_trip_to_printed_precision(tmp_path, small):
    back = _same_text_after_round_trip(tmp_path, write_nav, read_nav, small.truth, "t.nav")
    assert back.week == small.truth.week
    t = small.truth
    np.testing.assert_allclose(np.degrees(back.lat_rad), np.degrees(t.lat_rad), rtol=0, atol=6e-13)
    np.testing.assert_allclose(back.height_m, t.height_m, rtol=0, atol=5e-7)
    np.testing.assert_allclose(back.v_n, t.v_n, rtol=0, atol=5e-10)
    np.testing.assert_allclose(np.degrees(back.rpy_rad), np.degrees(t.rpy_rad), rtol=0, atol=5e-10)


def test_gnss_round_trip_7_and_13_columns(tmp_path, small):
    back = _same_text_after_round_trip(tmp_path, write_gnss, read_gnss, small.gnss, "g.txt")
    np.testing.assert_allclose(back.std_ned_m, small.gnss.std_ned_m, atol=5e-7)
    g = small.gnss
    v = np.tile([1.0, -2.0, 0.1], (len(g), 1))
    g13 = GnssPositions(g.time_s, g.lat_rad, g.lon_rad, g.height_m, g.std_ned_m, v, np.full_like(v, 0.05))
    back = _same_text_after_round_trip(tmp_path, write_gnss, read_gnss, g13, "g13.txt")
    np.testing.assert_allclose(back.v_n, v, atol=5e-10)
    assert len((tmp_path / "a_g13.txt").read_text().splitlines()[1].split()) == 13


def test_imu_errors_and_std_round_trip_in_file_units(tmp_path, small):
    e = small.imu_errors
    back = _same_text_after_round_trip(tmp_path, write_imu_errors, read_imu_errors, e, "err.txt")
    np.testing.assert_allclose(back.gyro_bias_rad_s, e.gyro_bias_rad_s, atol=5e-7 * np.radians(1) / 3600)
    np.testing.assert_allclose(back.accel_bias_m_s2, e.accel_bias_m_s2, atol=5e-7 * 1e-5)
    # a line of the file in its units: deg/h, mGal, ppm
    first = np.array((tmp_path / "a_err.txt").read_text().splitlines()[1].split(), float)
    np.testing.assert_allclose(first[1:4], np.degrees(e.gyro_bias_rad_s[0]) * 3600, atol=1e-6)
    np.testing.assert_allclose(first[10:13], e.accel_scale[0] * 1e6, atol=1e-6)
    n = 5
    r = np.abs(np.random.default_rng(0).normal(size=(7, n, 3)))
    s = StateStd(np.arange(n) + 100.0, *r)
    back = _same_text_after_round_trip(tmp_path, write_std, read_std, s, "std.txt")
    np.testing.assert_allclose(back.att_rpy_rad, s.att_rpy_rad, atol=np.radians(5e-10))
    assert len((tmp_path / "a_std.txt").read_text().splitlines()[1].split()) == 22


# --- bad input: one clear error naming file and line -----------------------------------------

GOOD = ["# header", "100.000 1e-5 2e-5 3e-5 0.01 0.02 -0.049", "100.005 1e-5 2e-5 3e-5 0.01 0.02 -0.049",
        "100.010 1e-5 2e-5 3e-5 0.01 0.02 -0.049", "100.015 1e-5 2e-5 3e-5 0.01 0.02 -0.049"]


def _write(tmp_path, lines, name="imu.txt"):
    p = tmp_path / name
    p.write_text("\n".join(lines) + "\n")
    return p


@pytest.mark.parametrize("edit, message, line", [
    (lambda L: L.__setitem__(3, "100.010 1e-5 2e-5 3e-5 0.01 0.02"), "expected 7 columns like the lines before, found 6", 4),
    (lambda L: L.__setitem__(2, "100.005 1e-5 2e-5 3e-5 0.01 0.02 -0.049 7"), "expected 7 columns like the lines before, found 8", 3),
    (lambda L: L.__setitem__(1, "100.000 1e-5 2e-5 3e-5 0.01 0.02"), "expected 7 columns, found 6", 2),
    (lambda L: L.__setitem__(3, "100.010 1e-5 abc 3e-5 0.01 0.02 -0.049"), "column 3: 'abc' is not a number", 4),
    (lambda L: L.__setitem__(4, "100.015 1e-5 2e-5 nan 0.01 0.02 -0.049"), "column 4: 'nan' is not a finite number", 5),
    (lambda L: L.__setitem__(2, "100.005 1e-5 2e-5 3e-5 inf 0.02 -0.049"), "column 5: 'inf' is not a finite number", 3),
    (lambda L: L.__setitem__(3, "100.000 1e-5 2e-5 3e-5 0.01 0.02 -0.049"), "time goes backwards", 4),
    (lambda L: L.__setitem__(3, "100.005 1e-5 2e-5 3e-5 0.01 0.02 -0.049"), "duplicate time stamp", 4),
])
def test_bad_imu_lines_are_named(tmp_path, edit, message, line):
    lines = list(GOOD)
    edit(lines)
    p = _write(tmp_path, lines)
    with pytest.raises(InputError) as ei:
        read_imu(p)
    assert ei.value.line == line and message in str(ei.value) and str(p) in str(ei.value)


def test_line_numbers_count_comments_and_blank_lines(tmp_path):
    lines = GOOD[:2] + ["", "# a note"] + GOOD[2:]
    lines[-1] = "100.010 1e-5 2e-5 3e-5 0.01 0.02 -0.049"  # duplicate of the line before
    with pytest.raises(InputError, match="duplicate time stamp") as ei:
        read_imu(_write(tmp_path, lines))
    assert ei.value.line == 7


def test_missing_empty_and_comment_only_files(tmp_path):
    with pytest.raises(InputError, match="file not found"):
        read_imu(tmp_path / "nope.txt")
    with pytest.raises(InputError, match="file is empty"):
        read_imu(_write(tmp_path, [""]))
    with pytest.raises(InputError, match="no data lines"):
        read_imu(_write(tmp_path, ["# only", "# comments"]))


def test_gap_is_a_counted_warning_or_a_strict_error(tmp_path):
    t = 100 + 0.005 * np.arange(50)
    t[20:] += 0.05   # one gap of 11 intervals
    t[40:] += 0.10   # and one of 21
    lines = [f"{x:.3f} 1e-5 2e-5 3e-5 0.01 0.02 -0.049" for x in t]
    p = _write(tmp_path, lines)
    with pytest.warns(DataWarning, match=r"2 gaps longer than 5 sample intervals.*line 21 .*line 41"):
        imu = read_imu(p)
    assert len(imu) == 50  # nothing dropped
    with pytest.raises(InputError, match="gap of 0.055 s") as ei:
        read_imu(p, strict=True)
    assert ei.value.line == 21


def test_good_file_reads_without_warnings(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        imu = read_imu(_write(tmp_path, GOOD))
    assert len(imu) == 4 and list(imu.lines) == [2, 3, 4, 5]


def test_increment_beyond_sensor_range(tmp_path):
    lines = list(GOOD)
    lines[3] = "100.010 1e-5 2e-5 0.0175 0.01 0.02 -0.049"   # 3.5 rad/s = 200 deg/s about z
    imu = read_imu(_write(tmp_path, lines))
    with pytest.raises(InputError, match=r"angular rate 200.5.* deg/s on axis z is beyond the sensor range 100 deg/s") as ei:
        imu.check_range(np.radians(100), 2 * 9.80665)
    assert ei.value.line == 4
    with pytest.raises(InputError, match="specific force .* on axis z is beyond"):
        imu.check_range(np.radians(300), 0.5 * 9.80665)


def test_nav_file_with_two_weeks_and_gnss_with_zero_std(tmp_path):
    row = "2345 100.0 45.0 10.0 100.0 0 0 0 0 0 30"
    p = _write(tmp_path, [row, "2346 101.0 45.0 10.0 100.0 0 0 0 0 0 30"], "t.nav")
    with pytest.raises(InputError, match="GNSS week changes from 2345 to 2346") as ei:
        read_nav(p)
    assert ei.value.line == 2
    p = _write(tmp_path, ["100 45 10 100 0.5 0.5 1.0", "101 45 10 100 0.5 0 1.0"], "g.txt")
    with pytest.raises(InputError, match="standard deviations must be > 0") as ei:
        read_gnss(p)
    assert ei.value.line == 2
    p = _write(tmp_path, ["100 95 10 100 0.5 0.5 1.0"], "g2.txt")
    with pytest.raises(InputError, match="latitude 95.0 deg is outside"):
        read_gnss(p)


def test_odometer_file(tmp_path):
    from landnav.io.odometer import read_odometer
    p = _write(tmp_path, ["# sow speed", "100.0 1.5", "100.1 1.6"], "odo.txt")
    o = read_odometer(p)
    assert list(o.speed_m_s) == [1.5, 1.6]
    p = _write(tmp_path, ["100.0 1.5", "100.1 1.6", "100.05 1.7"], "odo2.txt")
    with pytest.raises(InputError, match="time goes backwards") as ei:
        read_odometer(p)
    assert ei.value.line == 3
    p = _write(tmp_path, ["100.0 1.5 3"], "odo3.txt")
    with pytest.raises(InputError, match="expected 2 columns, found 3"):
        read_odometer(p)


def test_read_nav_head_is_a_prefix_of_the_whole(tmp_path):
    """read_nav(until_s=...) reads the file in growing pieces (a truth's first epoch for
    mechanize --init-from): the same epochs as the whole file up to that time, whether it lies
    in the first 64 KB or far beyond."""
    from landnav import sim
    from landnav.io import read_nav, write_nav
    s = sim.simulate("static", "perfect", 1, duration_s=60.0)
    write_nav(tmp_path / "t.nav", s.truth)
    whole = read_nav(tmp_path / "t.nav")
    for until in (whole.time_s[3], whole.time_s[9000], whole.time_s[-1] + 5):
        head = read_nav(tmp_path / "t.nav", until_s=until)
        n = len(head)
        assert head.time_s[-1] >= min(until, whole.time_s[-1]) and n <= len(whole)
        np.testing.assert_array_equal(head.time_s, whole.time_s[:n])
        np.testing.assert_array_equal(head.lat_rad, whole.lat_rad[:n])
        np.testing.assert_array_equal(head.lines, whole.lines[:n])
