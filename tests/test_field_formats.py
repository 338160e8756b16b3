"""Receiver logs and mapped tables in: a UBX log written by pyubx2's generator, an NMEA file and
a CSV from a rotated sensor process to the native formats' trajectory; bad input is named."""

import numpy as np
import pytest

from landnav import sim
from landnav.config import load
from landnav.errors import DataWarning, InputError
from landnav.processing.integrate import process
from landnav.io import write_gnss, write_imu
from landnav.io.columns import axes_matrix, read_gnss_columns, read_imu_columns
from landnav.io.formats import read_run
from landnav.config import config_for_grade
from landnav.units import DEG, G0_M_S2

WEEK = 2345


@pytest.fixture(scope="module")
def drive():
    return sim.simulate("straight", "mems-automotive", 3, rate_hz=100.0, lever_arm_b_m=(0.0, 0.0, -1.0), week=WEEK)


def _cfg(tmp_path, text: str = "", rate: float = 100.0):
    from landnav.config import toml_section
    p = tmp_path / "run.toml"
    p.write_text(f"""[input]
imu_rate_hz = {rate}
""" + toml_section(config_for_grade(sim.GRADES["mems-automotive"]), "imu_noise") + """[gnss]
lever_arm_frd_m = [0.0, 0.0, -1.0]
""" + text)
    return load(p)


def _max_diff_m(a, b) -> float:
    from landnav.evaluate import compare
    return float(compare(a, b).horizontal_m.max())


def _native(tmp_path, imu, gnss, cfg):
    from landnav.io import read_gnss, read_imu
    write_imu(tmp_path / "n_imu.txt", imu)
    write_gnss(tmp_path / "n_gnss.txt", gnss)
    return process(read_imu(tmp_path / "n_imu.txt"), read_gnss(tmp_path / "n_gnss.txt"), cfg)


def test_ubx_log_processes_as_the_native_files(tmp_path, drive):
    from landnav.io.ubx import quantized, read_ubx, write_ubx
    write_ubx(tmp_path / "drive.ubx", drive.gnss, WEEK, drive.imu)
    log = read_ubx(tmp_path / "drive.ubx")
    assert log.week == WEEK and log.counts["bad_checksum"] == 0 and log.counts["truncated"] == 0
    assert len(log.imu) == len(drive.imu) and len(log.gnss) == len(drive.gnss)
    # what the log carries: positions to 1e-7 deg and mm, rates to their LSBs
    assert np.abs(log.gnss.lat_rad - drive.gnss.lat_rad).max() / DEG <= 0.51e-7
    q = quantized(drive.imu)
    np.testing.assert_allclose(log.imu.dtheta_b, q.dtheta_b, atol=1e-15)
    np.testing.assert_allclose(log.imu.dv_b, q.dv_b, atol=1e-15)
    cfg = _cfg(tmp_path, '\n[imu_columns]\naxes = "forward,right,down"\n')
    run = read_run(cfg, tmp_path / "drive.ubx", tmp_path / "drive.ubx")
    assert run.week == WEEK
    sol = process(run.imu, run.gnss, cfg)
    native = _native(tmp_path, q, log.gnss, cfg)
    assert _max_diff_m(sol.smoothed, native.smoothed) < 1e-3
    assert _max_diff_m(sol.forward, native.forward) < 1e-3
    # and the quantisation itself costs little against the unquantised drive
    full = process(drive.imu, drive.gnss, cfg)
    assert _max_diff_m(sol.smoothed, full.smoothed) < 0.05


def test_nmea_file_processes_as_the_native_gnss(tmp_path, drive):
    from landnav.io.dgps import write_nmea
    write_nmea(tmp_path / "fixes.nmea", drive.gnss, WEEK)
    write_imu(tmp_path / "imu.txt", drive.imu)
    cfg = _cfg(tmp_path)
    run = read_run(cfg, tmp_path / "imu.txt", tmp_path / "fixes.nmea")
    assert run.week == WEEK
    np.testing.assert_allclose(run.gnss.std_ned_m, drive.gnss.std_ned_m, atol=1e-4)   # from GST
    np.testing.assert_allclose(run.gnss.time_s, drive.gnss.time_s, atol=1e-9)
    sol = process(run.imu, run.gnss, cfg)
    native = _native(tmp_path, drive.imu, drive.gnss, cfg)
    assert _max_diff_m(sol.smoothed, native.smoothed) < 1e-3


def _rotated_csv(tmp_path, drive, axes="right,forward,up"):
    """The drive as a CSV from a sensor mounted with its axes along ``axes``: Unix times,
    gyro in deg/s, accelerometers in g."""
    from landnav.gpstime import GPS_EPOCH_UNIX_S
    c_sb = axes_matrix(axes).T
    imu = drive.imu
    w = (imu.dtheta_b / imu.dt_s[:, None]) @ c_sb.T / DEG
    f = (imu.dv_b / imu.dt_s[:, None]) @ c_sb.T / G0_M_S2
    base = WEEK * 604800 + int(GPS_EPOCH_UNIX_S) - 18      # Unix seconds as a logger writes them: decimals
    whole = np.floor(imu.time_s)
    stamps = [f"{base + int(s)}.{int(round((t - s) * 1e9)):09d}" for t, s in zip(imu.time_s, whole)]
    rows = ["t_unix,wx_dps,wy_dps,wz_dps,ax_g,ay_g,az_g"]
    rows += [",".join([u] + [f"{x:.17g}" for x in (*a, *b)]) for u, a, b in zip(stamps, w, f)]
    (tmp_path / "imu.csv").write_text("\n".join(rows) + "\n")
    return """
[input]
imu_format = "csv"
[imu_columns]
time = "t_unix"
time_epoch = "unix"
gyro = ["wx_dps", "wy_dps", "wz_dps"]
gyro_unit = "deg/s"
accel = ["ax_g", "ay_g", "az_g"]
accel_unit = "g"
axes = "%s"
""" % axes


def test_csv_from_a_rotated_sensor_processes_as_the_native_files(tmp_path, drive):
    text = _rotated_csv(tmp_path, drive).replace("[input]\n", "")
    cfg = _cfg(tmp_path, text.replace('imu_format = "csv"\n', ""))
    from landnav.config import with_overrides
    cfg = with_overrides(cfg, {"input": {"imu_format": "csv"}}, "test")
    write_gnss(tmp_path / "gnss.txt", drive.gnss)
    run = read_run(cfg, tmp_path / "imu.csv", tmp_path / "gnss.txt")
    assert run.week == WEEK
    np.testing.assert_allclose(run.imu.time_s, drive.imu.time_s, atol=2e-7)
    np.testing.assert_allclose(run.imu.dtheta_b, drive.imu.dtheta_b, rtol=1e-6, atol=1e-12)
    np.testing.assert_allclose(run.imu.dv_b, drive.imu.dv_b, rtol=1e-6, atol=1e-12)
    sol = process(run.imu, run.gnss, cfg)
    native = _native(tmp_path, drive.imu, drive.gnss, cfg)
    assert _max_diff_m(sol.smoothed, native.smoothed) < 1e-3


def test_axes_strings():
    np.testing.assert_array_equal(axes_matrix("forward,right,down"), np.eye(3))
    c = axes_matrix("right,forward,up")
    np.testing.assert_array_equal(c @ [1, 0, 0], [0, 1, 0])     # sensor x is body right
    with pytest.raises(InputError, match="left-handed"):
        axes_matrix("forward,right,up")
    with pytest.raises(InputError, match="along one line"):
        axes_matrix("forward,back,down")
    with pytest.raises(InputError, match="expected three of"):
        axes_matrix("fwd,right,down")


def _gnss_csv(tmp_path, rows, header="t,lat,lon,h,sh,sv"):
    p = tmp_path / "fixes.csv"
    p.write_text(header + "\n" + "\n".join(rows) + "\n")
    return p


GNSS_MAP = {"time": "t", "time_unit": "s", "time_epoch": "gps_week_seconds", "time_zone": "UTC", "gps_week": 2345,
            "delimiter": ",", "lat": "lat", "lon": "lon", "height": "h", "latlon_unit": "deg", "std": None,
            "horizontal_std": "sh", "vertical_std": "sv", "std_unit": "m", "velocity": None, "velocity_std": None}


def test_mapped_gnss_csv_and_its_bad_input(tmp_path):
    p = _gnss_csv(tmp_path, ["100.0,45.0,10.0,100.0,0.7,1.0", "101.0,45.00001,10.0,100.0,0.7,1.0"])
    g, week = read_gnss_columns(p, GNSS_MAP)
    assert week == 2345 and g.std_ned_m[0, 0] == pytest.approx(0.7 / np.sqrt(2))
    with pytest.raises(InputError, match=r"names column 'height'.*did you mean 'h'"):
        read_gnss_columns(p, GNSS_MAP | {"height": "height"})
    swapped = _gnss_csv(tmp_path, ["100.0,10.0,95.0,100.0,0.7,1.0", "101.0,10.0,95.1,100.0,0.7,1.0"],
                        header="t,lon,lat,h,sh,sv")
    with pytest.raises(InputError, match="swapped"):
        read_gnss_columns(swapped, GNSS_MAP)
    back = _gnss_csv(tmp_path, ["100.0,45.0,10.0,100.0,0.7,1.0", "99.0,45.0,10.0,100.0,0.7,1.0"])
    with pytest.raises(InputError, match="time goes backwards") as e:
        read_gnss_columns(back, GNSS_MAP)
    assert e.value.line == 3
    iso = _gnss_csv(tmp_path, ["2026-12-14T01:00:00,45.0,10.0,100.0,0.7,1.0", "2026-12-14T01:00:01,45.0,10.0,100.0,0.7,1.0"])
    g, week = read_gnss_columns(iso, GNSS_MAP | {"time_epoch": "iso8601"})
    from landnav.gpstime import gps_seconds_of_week
    import datetime as dt
    w, sow = gps_seconds_of_week(dt.datetime(2026, 12, 14, 1, 0, 0, tzinfo=dt.timezone.utc))
    assert week == w and g.time_s[0] == pytest.approx(sow)
    g2, _ = read_gnss_columns(iso, GNSS_MAP | {"time_epoch": "iso8601", "time_zone": "Europe/Berlin"})
    assert g2.time_s[0] == pytest.approx(sow - 3600.0)


def test_mapped_imu_csv_bad_input(tmp_path, drive):
    _rotated_csv(tmp_path, drive)
    m = {"time": "t_unix", "time_unit": "s", "time_epoch": "unix", "time_zone": "UTC", "gps_week": -1, "delimiter": ",",
         "gyro": ["wx_dps", "wy_dps", "wz"], "gyro_unit": "deg/s", "accel": ["ax_g", "ay_g", "az_g"], "accel_unit": "g",
         "axes": "right,forward,up"}
    with pytest.raises(InputError, match=r"imu_columns.gyro names column 'wz'.*did you mean 'wz_dps'"):
        read_imu_columns(tmp_path / "imu.csv", m)
    lines = (tmp_path / "imu.csv").read_text().splitlines()
    lines[5], lines[6] = lines[6], lines[5]      # file lines 6 and 7: line 7 now steps back
    (tmp_path / "imu.csv").write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match="must increase") as e:
        read_imu_columns(tmp_path / "imu.csv", m | {"gyro": ["wx_dps", "wy_dps", "wz_dps"]})
    assert e.value.line == 7
    # a blank line before it: the file's own line is named (the core's parser counts lines)
    (tmp_path / "imu.csv").write_text("\n".join(lines[:3] + [""] + lines[3:]) + "\n")
    with pytest.raises(InputError, match="must increase") as e:
        read_imu_columns(tmp_path / "imu.csv", m | {"gyro": ["wx_dps", "wy_dps", "wz_dps"]})
    assert e.value.line == 8


def test_unknown_units_and_typos_in_the_configuration(tmp_path):
    with pytest.raises(InputError, match=r"imu_columns.gyro_unit: 'dps' is not one of.*deg/s") as e:
        _cfg(tmp_path, '[imu_columns]\ngyro_unit = "dps"\n')
    assert e.value.line is not None
    with pytest.raises(InputError, match=r"unknown key imu_columns.gyros; did you mean 'gyro'"):
        _cfg(tmp_path, '[imu_columns]\ngyros = ["a", "b", "c"]\n')
    with pytest.raises(InputError, match="expected 3 column names"):
        _cfg(tmp_path, '[imu_columns]\ngyro = ["a", "b"]\n')
    with pytest.raises(InputError, match=r"unknown section \[exports\]; did you mean 'export'"):
        _cfg(tmp_path, '[exports]\nformats = "kml"\n')


def test_damaged_ubx_is_counted_and_skipped(tmp_path, drive):
    from landnav.io.ubx import read_ubx, write_ubx
    write_ubx(tmp_path / "ok.ubx", drive.gnss, WEEK, None)
    data = bytearray((tmp_path / "ok.ubx").read_bytes())
    # corrupt the checksum of the 3rd message, insert NMEA noise, cut the last message short
    size = 6 + 92 + 2
    data[3 * size - 1] ^= 0xFF
    data = data[:size] + b"$GPGGA,not,ubx*00\r\n" + data[size:-10]
    (tmp_path / "bad.ubx").write_bytes(bytes(data))
    with pytest.warns(DataWarning, match=r"damaged UBX messages skipped \(1 bad checksums, 1 truncated\)"):
        log = read_ubx(tmp_path / "bad.ubx")
    assert len(log.gnss) == len(drive.gnss) - 2
    # the NMEA line, and the damaged message after its sync bytes (searched for the next sync)
    assert log.counts["other_bytes"] == len(b"$GPGGA,not,ubx*00\r\n") + size - 2
    (tmp_path / "text.ubx").write_text("1 2 3\n")
    with pytest.raises(InputError, match="no UBX message"):
        read_ubx(tmp_path / "text.ubx")


def test_unrecognised_layout_says_what_would_map_it(tmp_path, drive):
    _rotated_csv(tmp_path, drive)
    write_gnss(tmp_path / "gnss.txt", drive.gnss)
    cfg = _cfg(tmp_path)
    (tmp_path / "imu.dat").write_text((tmp_path / "imu.csv").read_text())
    with pytest.raises(InputError) as e:
        read_run(cfg, tmp_path / "imu.dat", tmp_path / "gnss.txt")
    msg = str(e.value)
    assert "not recognised" in msg and "t_unix,wx_dps" in msg and "[imu_columns]" in msg and 'imu_format = "csv"' in msg


def test_docs_example_configuration_is_valid(tmp_path):
    """The configuration reference's complete example file loads as it is."""
    from pathlib import Path
    text = (Path(__file__).parents[1] / "docs" / "configuration.md").read_text()
    start = text.index("```toml\n# landnav.toml: a complete example")
    block = text[start + len("```toml\n"):text.index("```", start + 7)]
    (tmp_path / "example.toml").write_text(block)
    cfg = load(tmp_path / "example.toml")
    assert cfg.get("imu_columns", "axes") == "right,forward,up"
    assert cfg.get("export", "formats")


def test_a_mapped_csv_is_found_by_its_header_under_any_name(tmp_path, drive):
    """With its columns mapped and imu_format left "auto", a CSV named .dat is read as the CSV
    it is (its first line a header of names), to the same increments as under .csv."""
    text = _rotated_csv(tmp_path, drive).replace('imu_format = "csv"\n', "").replace("[input]\n", "")
    cfg = _cfg(tmp_path, text)
    write_gnss(tmp_path / "gnss.txt", drive.gnss)
    (tmp_path / "imu.dat").write_text((tmp_path / "imu.csv").read_text())
    a = read_run(cfg, tmp_path / "imu.dat", tmp_path / "gnss.txt")
    b = read_run(cfg, tmp_path / "imu.csv", tmp_path / "gnss.txt")
    np.testing.assert_array_equal(a.imu.dtheta_b, b.imu.dtheta_b)


def test_parquet_imu_and_ubx_speeds(tmp_path, drive):
    import pandas as pd
    from landnav.types import Odometer
    from landnav.io.ubx import read_ubx, write_ubx
    _rotated_csv(tmp_path, drive)
    df = pd.read_csv(tmp_path / "imu.csv", dtype={"t_unix": str})
    df["t_ns"] = [int(a) * 1_000_000_000 + int(b.ljust(9, "0")) for a, b in (x.split(".") for x in df.t_unix)]
    df.drop(columns="t_unix").to_parquet(tmp_path / "imu.parquet")
    m = {"time": "t_ns", "time_unit": "ns", "time_epoch": "unix", "time_zone": "UTC", "gps_week": -1, "delimiter": ",",
         "gyro": ["wx_dps", "wy_dps", "wz_dps"], "gyro_unit": "deg/s", "accel": ["ax_g", "ay_g", "az_g"],
         "accel_unit": "g", "axes": "right,forward,up"}
    imu, week = read_imu_columns(tmp_path / "imu.parquet", m)
    assert week == WEEK
    np.testing.assert_allclose(imu.dv_b, drive.imu.dv_b, rtol=1e-6, atol=1e-12)
    odo = Odometer(drive.gnss.time_s + 0.5, np.linspace(0.0, 12.3456, len(drive.gnss)))
    write_ubx(tmp_path / "odo.ubx", drive.gnss, WEEK, None, odometer=odo)
    log = read_ubx(tmp_path / "odo.ubx")
    np.testing.assert_allclose(log.odometer.speed_m_s, odo.speed_m_s, atol=0.5e-3)
    np.testing.assert_allclose(log.odometer.time_s, odo.time_s, atol=1e-9)


def test_process_command_on_a_ubx_log_with_exports_and_report(tmp_path, drive):
    from typer.testing import CliRunner
    from landnav.cli import app
    from landnav.io.ubx import write_ubx
    write_ubx(tmp_path / "drive.ubx", drive.gnss, WEEK, drive.imu)
    _cfg(tmp_path, '[export]\nformats = "geojson,gpx"\n')
    text = (tmp_path / "run.toml").read_text().replace("[input]\n", '[input]\nimu = "drive.ubx"\ngnss = "drive.ubx"\n')
    (tmp_path / "run.toml").write_text(text)
    r = CliRunner().invoke(app, ["process", "--config", str(tmp_path / "run.toml"), "--out", str(tmp_path / "res"),
                                 "--report"])
    assert r.exit_code == 0, r.output
    for name in ("smoothed.nav", "track.geojson", "track.gpx", "report.html", "track.png"):
        assert (tmp_path / "res" / name).stat().st_size > 1000, name
    import json
    s = json.loads((tmp_path / "res" / "summary.json").read_text())
    assert s["gps_week"] == WEEK and s["reader_notes"]["ubx drive.ubx"]["nav_pvt"] == len(drive.gnss)


def test_simulate_also_writes_receiver_logs(tmp_path):
    from typer.testing import CliRunner
    from landnav.cli import app
    from landnav.io.dgps import read_nmea
    from landnav.io.ubx import read_ubx
    r = CliRunner().invoke(app, ["simulate", "--scenario", "straight", "--grade", "perfect", "--imu-rate", "50",
                                 "--out", str(tmp_path), "--also", "ubx,nmea"])
    assert r.exit_code == 0, r.output
    log = read_ubx(tmp_path / "drive.ubx")
    g = read_nmea(tmp_path / "gnss.nmea")
    assert len(log.gnss) == len(g) and log.imu is not None and len(log.imu) > 10_000
    r = CliRunner().invoke(app, ["simulate", "--scenario", "straight", "--out", str(tmp_path / "x"), "--also", "rinex"])
    assert r.exit_code == 2 and "ubx, nmea or csv" in r.output


def test_numeric_csv_read_by_the_core_names_its_lines(tmp_path):
    rows = [f"{345600 + 0.01 * k:.2f},0.1,0.2,0.3,0.0,0.0,-9.8" for k in range(6)]
    rows[4], rows[5] = rows[5], rows[4]
    (tmp_path / "imu.csv").write_text("t,gx,gy,gz,ax,ay,az\r\n" + "\r\n".join(rows[:2] + [""] + rows[2:]) + "\r\n")
    m = _cfg(tmp_path).values["imu_columns"] | {"time": "t", "time_epoch": "gps_week_seconds", "gyro": ["gx", "gy", "gz"],
                                                "accel": ["ax", "ay", "az"]}
    with pytest.raises(InputError, match="must increase") as e:
        read_imu_columns(tmp_path / "imu.csv", m)
    assert e.value.line == 8       # header 1, rows 2-3, blank 4, rows 5-8: the row stepping back is line 8
    (tmp_path / "imu.csv").write_text("t,gx,gy,gz,ax,ay,az\n" + "\n".join(sorted(rows)) + "\n")
    imu, _week = read_imu_columns(tmp_path / "imu.csv", m)
    np.testing.assert_array_equal(imu.lines, np.arange(2, 8))
    np.testing.assert_allclose(imu.dtheta_b[1:, 0], 0.1 * 0.01)


def test_ubx_axes_is_the_one_axes_key(tmp_path):
    """The sensor's axes have one key for every format: a configuration that still gives
    ubx.axes has it taken as imu_columns.axes, with a warning; giving both, differently, is an
    error naming both."""
    from landnav.errors import DataWarning, InputError
    with pytest.warns(DataWarning, match="ubx.axes is imu_columns.axes now"):
        cfg = _cfg(tmp_path, '\n[ubx]\naxes = "right,forward,up"\n')
    assert cfg.get("imu_columns", "axes") == "right,forward,up"
    with pytest.raises(InputError, match="give it once"):
        _cfg(tmp_path, '\n[ubx]\naxes = "right,forward,up"\n[imu_columns]\naxes = "forward,right,down"\n')
