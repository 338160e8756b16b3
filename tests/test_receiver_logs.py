"""NMEA as real receivers wrote it (tests/data/receivers: eight receivers from GPSD's regression suite,
BSD-2-Clause) against an independent decoding, and the damage real logs carry."""

import datetime as dt
import math
from pathlib import Path

import numpy as np
import pytest

from landnav.errors import DataWarning, InputError
from landnav.io.nmea import read_nmea, read_nmea_log
from landnav.units import DEG
from nmea_sentences import sentence

DATA = Path(__file__).parent / "data" / "receivers"
GPS_EPOCH = dt.datetime(1980, 1, 6, tzinfo=dt.timezone.utc)



def _independent(path: Path, leap_s: int):
    """GGA fixes decoded by hand, by the NMEA 0183 field layout (not pynmea2): time of day,
    latitude and longitude in degrees, ellipsoidal height; the date from the RMC or ZDA of the
    same time; GPS seconds of week."""
    dates, rows = {}, []
    for line in path.read_text().splitlines():
        if not line.startswith("$"):
            continue
        f = line.split("*")[0].split(",")
        kind = f[0][3:]
        if kind == "RMC" and f[9]:
            dates.setdefault(f[1], dt.date(2000 + int(f[9][4:6]), int(f[9][2:4]), int(f[9][0:2])))
        elif kind == "ZDA":
            dates.setdefault(f[1], dt.date(int(f[4]), int(f[3]), int(f[2])))
        elif kind == "GGA" and f[6] not in ("", "0"):
            lat = (int(f[2][:2]) + float(f[2][2:]) / 60) * (1 if f[3] == "N" else -1)
            lon = (int(f[4][:3]) + float(f[4][3:]) / 60) * (1 if f[5] == "E" else -1)
            rows.append((f[1], lat, lon, float(f[9]) + float(f[11])))
    out = []
    for hms, lat, lon, h in rows:
        d = dates[hms]
        utc = dt.datetime(d.year, d.month, d.day, int(hms[:2]), int(hms[2:4]), tzinfo=dt.timezone.utc) \
            + dt.timedelta(seconds=float(hms[4:]))
        s = (utc - GPS_EPOCH).total_seconds() + leap_s
        out.append((s % 604800.0, lat, lon, h))
    return np.array(out)


# file, fixes, GPS - UTC on its date (IERS Bulletin C), GPS week
LOGS = [("navisys-gr8013w.nmea", 3, 16, 1849), ("globalsat-bu353s4.nmea", 5, 16, 1825),
        ("qstarz-btq818.nmea", 4, 15, 1586), ("garmin-17n.nmea", 2, 13, 1314), ("furuno-gt88.nmea", 2, 18, 2221)]


@pytest.mark.parametrize("name,n,leap,week", LOGS)
def test_real_receiver_logs_equal_an_independent_decoding(name, n, leap, week):
    log = read_nmea_log(DATA / name)
    g = log.segments[0]
    assert len(log.segments) == 1 and len(g) == n and log.week == week and log.leap_s == leap
    ref = _independent(DATA / name, leap)
    np.testing.assert_allclose(g.time_s, ref[:, 0], atol=1e-3, rtol=0)
    np.testing.assert_allclose(g.lat_rad / DEG, ref[:, 1], atol=1e-7, rtol=0)
    np.testing.assert_allclose(g.lon_rad / DEG, ref[:, 2], atol=1e-7, rtol=0)
    np.testing.assert_allclose(g.height_m, ref[:, 3], atol=1e-6)


def test_ublox_log_against_gpsds_decoding():
    """GPSD's own decoding of the u-blox log (gr8013-w.log.chk): positions, heights above the
    ellipsoid, and the GST stds (lat 4.7 m, lon 1.9 m, alt 5.3 m)."""
    g = read_nmea(DATA / "navisys-gr8013w.nmea")
    np.testing.assert_allclose(g.lat_rad / DEG, [52.514809167, 52.514809333, 52.514809667], atol=1e-9 + 5e-10)
    np.testing.assert_allclose(g.lon_rad / DEG, [13.464265167, 13.464264333, 13.464263667], atol=1e-9 + 5e-10)
    np.testing.assert_allclose(g.height_m, [104.7, 104.5, 104.3], atol=1e-9)
    np.testing.assert_allclose(g.std_ned_m, [[4.7, 1.9, 5.3]] * 3)


def test_garmin_gps_time_from_its_own_pgrmf():
    """The Garmin 17N states GPS time itself ($PGRMF: week 290 of the 1024-week era, 293895 s,
    leap seconds 13 in 2005): the UTC fixes with the table's 13 s equal it."""
    with pytest.warns(DataWarning, match="proprietary"):
        g, week = read_nmea(DATA / "garmin-17n.nmea", with_week=True)
    assert week % 1024 == 290
    np.testing.assert_allclose(g.time_s, [293895.0, 293896.0], atol=1e-6)


def test_proprietary_sentences_are_counted_not_fatal():
    log = read_nmea_log(DATA / "furuno-gt88.nmea")
    assert len(log.skipped["proprietary sentences (not used)"]) == 10
    assert log.sentences["GNGNS"] == 2 and log.sentences["GPZDA"] == 2
    with pytest.warns(DataWarning) as w:
        g = read_nmea(DATA / "furuno-gt88.nmea")
    text = " | ".join(str(x.message) for x in w)
    # its GGA says 00 satellites beside the GNS's 11: the GNS gives the fix (gpsd's rule: no GGA
    # position from fewer than 3 satellites)
    assert "10 proprietary" in text and "2 GGA sentences with fewer than 3 satellites used" in text and len(g) == 2


def _write(tmp_path, bodies, name="log.nmea"):
    p = tmp_path / name
    p.write_text("\r\n".join(sentence(b) if not b.startswith("!") else b[1:] for b in bodies) + "\r\n")
    return p


def _gga(hms, lat="4807.0380", talker="GP", q="1"):
    return f"{talker}GGA,{hms},{lat},N,01131.0000,E,{q},08,0.9,545.4,M,46.9,M,,"


def _rmc(hms, date, talker="GP"):
    return f"{talker}RMC,{hms},A,4807.0380,N,01131.0000,E,0.0,0.0,{date},,,A"


def test_gga_before_the_first_rmc_gets_the_date_of_its_epoch(tmp_path):
    """A GGA before the first RMC of a log was stamped in seconds of the UTC day while the rest
    were in seconds of the week: a silent jump of a day. Now every fix is in one scale, across
    midnight and the leap second of 2016-12-31 (23:59:60 UTC: 2 s of GPS time between the fixes
    at 23:59:59 and 00:00:00)."""
    p = _write(tmp_path, [_gga("235958.00"), _rmc("235958.00", "311216"), _gga("235959.00"), _rmc("235959.00", "311216"),
                          _gga("000000.00"), _gga("000001.00"), _rmc("000001.00", "010117")])
    g, week = read_nmea(p, with_week=True)
    np.testing.assert_allclose(np.diff(g.time_s), [1.0, 2.0, 1.0])
    # 2016-12-31 23:59:58 UTC (a Saturday) + 17 s is 15 s into GPS week 1930
    assert g.time_s[0] == pytest.approx(15.0)
    assert week == 1930


def test_midnight_without_a_date_stays_in_seconds_of_the_day(tmp_path):
    p = _write(tmp_path, [_gga("235959.00"), _gga("000000.00"), _gga("000001.50")])
    log = read_nmea_log(p)
    assert log.week is None and log.time_scale == "seconds of the UTC day"
    np.testing.assert_allclose(log.segments[0].time_s, [86399.0, 86400.0, 86401.5])
    g = read_nmea(p, date=dt.date(2024, 3, 1))      # the date from the configuration
    assert g.time_s[0] == pytest.approx(5 * 86400 + 86399 + 18)     # a Friday


def test_damage_is_counted_and_the_good_fixes_kept(tmp_path):
    bodies = [_rmc("120000.00", "010624"), _gga("120000.00"),
              _gga("120000.00", talker="GN"),                   # the same epoch from a second talker
              _gga("120001.00", lat="48x7.0380"),              # a malformed coordinate
              "!$GPGGA,120002.00,4807.0380,N,01131.0000,E,1,08,0.9,545.4,M,46.9,M,,*00",   # bad checksum
              _gga("120003.00", q="0"),                         # no fix
              "PUBX,00,120004.00,4807.0380,N",                  # proprietary
              "!garbage \x00\xff", _gga("120005.00"), "GPXXX,1,2,3"]
    p = _write(tmp_path, bodies)
    with pytest.warns(DataWarning) as w:
        g = read_nmea(p)
    text = " | ".join(str(x.message) for x in w)
    for what in ("1 repeated GGA", "1 sentences with a malformed field", "1 NMEA sentences with a bad checksum",
                 "1 GGA sentences without a fix", "1 proprietary", "1 lines that are not NMEA"):
        assert what in text, (what, text)
    np.testing.assert_allclose(g.time_s - g.time_s[0], [0.0, 5.0])


def test_a_restarted_log_is_split_at_the_jump(tmp_path):
    first = [b for k in range(5) for b in (_rmc(f"1200{k:02d}.00", "010624"), _gga(f"1200{k:02d}.00"))]
    again = [b for k in range(3) for b in (_rmc(f"1100{k:02d}.00", "010624"), _gga(f"1100{k:02d}.00"))]
    p = _write(tmp_path, first + again)
    with pytest.warns(DataWarning, match="1 restarts of the log"):
        g = read_nmea(p)
    assert len(g) == 5
    with pytest.warns(DataWarning):
        both = read_nmea(p, segments="all")            # the captures do not overlap: joined in time order
    assert len(both) == 8 and np.all(np.diff(both.time_s) > 0)


def test_a_log_without_fixes_is_one_error(tmp_path):
    p = _write(tmp_path, [_rmc("120000.00", "010624").replace(",A,", ",V,", 1), "GPGSV,1,1,00"])
    with pytest.raises(InputError, match="no GGA, GNS, RMC or GLL sentence with a fix"):
        read_nmea(p)


def test_rmc_and_gll_positions_are_2d_fixes_where_no_gga_gives_one(tmp_path):
    """gpsd reports an RMC or GLL position as a fix (mode 2): so does landnav, with no height and
    no DOP, counted; an epoch with a GGA keeps the GGA's. A GGA with empty HDOP and altitude
    (a Saab R4's) is a 2-D fix without a DOP; a sentence without a checksum is taken, counted."""
    p = _write(tmp_path, [_rmc("120000.00", "010624"), _gga("120000.00"),
                          _rmc("120001.00", "010624").replace("4807.0380", "4807.0390"),
                          "GPGLL,4807.0400,N,01131.0000,E,120002.00,A,A",
                          "GPGLL,4807.0410,N,01131.0000,E,120003.00,V,N",
                          "GPGGA,120004.00,4807.0420,N,01131.0000,E,2,,,,,,,",
                          "!$GPGGA,120005.00,4807.0430,N,01131.0000,E,1,08,0.9,545.4,M,46.9,M,,"])
    with pytest.warns(DataWarning) as w:
        g = read_nmea(p)
    text = " | ".join(str(x.message) for x in w)
    assert "2 epochs with no GGA or GNS fix, their RMC position taken" not in text
    assert "1 epochs with no GGA or GNS fix, their RMC position taken as a 2-D fix" in text
    assert "1 epochs with no GGA or GNS fix, their GLL position taken as a 2-D fix" in text
    assert "1 NMEA sentences without a checksum, taken unverified" in text
    assert "1 2-D fixes (no altitude)" in text
    minutes = (g.lat_rad / DEG - 48) * 60
    np.testing.assert_allclose(minutes, [7.038, 7.039, 7.040, 7.042, 7.043], atol=1e-9)
    np.testing.assert_allclose(g.height_m, [545.4 + 46.9, np.nan, np.nan, np.nan, 545.4 + 46.9])
    np.testing.assert_allclose(g.hdop, [0.9, np.nan, np.nan, np.nan, 0.9])
    from landnav.config import defaults
    from landnav.processing.gnss_noise import NO_HEIGHT_STD_M, completed
    cfg = defaults(readers_only=True)
    c = completed(g, cfg, notes := {})
    np.testing.assert_allclose(c.height_m, [592.3] * 5)
    np.testing.assert_allclose(c.std_ned_m[1:4, :2], [cfg.values["drive"]["gnss_std_ned_m"][:2]] * 3)
    assert (c.std_ned_m[1:4, 2] == NO_HEIGHT_STD_M).all() and "position_std" in notes["gnss_noise"]


def test_leap_seconds_by_date():
    from landnav.gpstime import leap_seconds_on
    assert [leap_seconds_on(dt.date(y, m, d)) for y, m, d in
            ((1980, 1, 6), (2005, 12, 31), (2006, 1, 1), (2016, 12, 31), (2017, 1, 1), (2026, 12, 15))] == \
        [0, 13, 14, 17, 18, 18]
    assert math.isfinite(leap_seconds_on(dt.date.today()))


def _real_f9r_bytes() -> list[bytes]:
    lines = [x for x in (DATA / "ublox-f9r-esf.hex").read_text().splitlines() if not x.startswith("#")]
    return [bytes.fromhex(x) for x in lines]


def _retagged(msg: bytes, dt_ms: int) -> bytes:
    """The real ESF-MEAS with its time tags (the first and the calibTtag) moved by dt_ms, the
    checksum recomputed by the UBX rule (Fletcher-8 over class..payload)."""
    import struct
    body = bytearray(msg[2:-2])
    tag = struct.unpack_from("<I", body, 4)[0]
    struct.pack_into("<I", body, 4, tag + dt_ms)
    struct.pack_into("<I", body, len(body) - 4, (tag + dt_ms) | (body[-1] << 24))
    a = b = 0
    for x in body:
        a = (a + x) & 0xFF
        b = (b + a) & 0xFF
    return b"\xb5\x62" + bytes(body) + bytes([a, b])


def test_real_f9r_esf_meas_gyro_and_accel_apart(tmp_path):
    """A ZED-F9R's gyro (z, y, x and temperature) and accelerometer messages, 5 ms apart with
    NMEA between them (pyubx2's test data; its decoding: gyro fields 1741 (type 14),
    16776932 (13), 16775683 (5); accelerometer 16776523 (16), 576 (17), 10275 (18)). Two
    messages cannot make an IMU: one clear error. Repeated at 10 ms with their time tags
    moved, the reader pairs them on the gyro's time tags."""
    from landnav.io.ubx import read_ubx
    gyro, accel, nmea = _real_f9r_bytes()
    (tmp_path / "pair.ubx").write_bytes(gyro + accel + nmea)
    with pytest.warns(DataWarning), pytest.raises(InputError, match="fewer than two gyro samples"):
        read_ubx(tmp_path / "pair.ubx")
    (tmp_path / "run.ubx").write_bytes(b"".join(_retagged(gyro, 10 * k) + _retagged(accel, 10 * k) + nmea for k in range(4)))
    with pytest.warns(DataWarning, match="1 gyro samples outside the accelerometer's span"):
        log = read_ubx(tmp_path / "run.ubx")
    imu = log.imu
    np.testing.assert_allclose(imu.time_s, [514.167, 514.177, 514.187])     # inside the accelerometer's span
    w = imu.dtheta_b / imu.dt_s[:, None] / DEG
    a = imu.dv_b / imu.dt_s[:, None]
    lsb_w, lsb_a = 2.0 ** -12, 2.0 ** -10
    np.testing.assert_allclose(w, [[1741 * lsb_w, (16776932 - 2 ** 24) * lsb_w, (16775683 - 2 ** 24) * lsb_w]] * 3, atol=1e-12)
    np.testing.assert_allclose(a, [[(16776523 - 2 ** 24) * lsb_a, 576 * lsb_a, 10275 * lsb_a]] * 3, atol=1e-12)
    assert log.counts["gyro_outside_accel"] == 1


def test_f9r_style_log_processes_as_the_native_files(tmp_path):
    """A simulated drive written as an F9R writes it (gyro and accelerometer in separate
    messages 5 ms apart, NMEA interleaved on the same port) against the same drive's native
    KF-GINS files: the smoothed trajectories within 5 cm."""
    from landnav import sim
    from landnav.config import config_for_grade, with_overrides
    from landnav.evaluate import compare
    from landnav.io.ubx import quantized, read_ubx, write_ubx
    from landnav.processing.integrate import process
    d = sim.simulate("city", "mems-automotive", 2, rate_hz=100.0, duration_s=300.0, week=2345)
    write_ubx(tmp_path / "f9r.ubx", d.gnss, 2345, d.imu, accel_lag_s=0.005, nmea=True)
    with pytest.warns(DataWarning, match="1 gyro samples outside"):   # the first, 5 ms before the first accelerometer one
        log = read_ubx(tmp_path / "f9r.ubx")
    cfg = with_overrides(config_for_grade(sim.GRADES["mems-automotive"]), {"input": {"imu_rate_hz": 100.0}}, "test")
    f9r = process(log.imu, log.gnss, cfg)
    native = process(quantized(d.imu), log.gnss, cfg)
    assert len(log.imu) == len(d.imu) - 1
    err = compare(f9r.smoothed, native.smoothed).horizontal_m
    assert err.max() < 0.05, err.max()
    assert compare(f9r.smoothed, d.truth).horizontal_m.mean() < 0.5


def test_inspect_and_convert_on_real_and_f9r_logs(tmp_path):
    """inspect: the format, counts per sentence or message type, spans and the skipped counts;
    convert: to KF-GINS text, equal to what the reader gives; bad input: exit 2 and one line."""
    import json

    from typer.testing import CliRunner

    from landnav import sim
    from landnav.cli import app
    from landnav.io import read_gnss, read_imu
    from landnav.io.ubx import read_ubx, write_ubx
    runner = CliRunner()
    r = runner.invoke(app, ["inspect", str(DATA / "garmin-17n.nmea"), "--json"])
    assert r.exit_code == 0, r.output
    info = json.loads(r.stdout)
    assert info["format"] == "nmea" and info["sentences"]["PGRMF"] == 2 and info["sentences"]["GPGGA"] == 2
    assert info["skipped"]["proprietary sentences (not used)"] == 10 and info["leap_seconds"] == 13
    assert info["segments"][0]["records"] == 2 and info["segments"][0]["rate_hz"] == pytest.approx(1.0)
    d = sim.simulate("static", "mems-automotive", 1, rate_hz=50.0, duration_s=5.0, week=2345)
    write_ubx(tmp_path / "f9r.ubx", d.gnss, 2345, d.imu, accel_lag_s=0.005, nmea=True)
    r = runner.invoke(app, ["inspect", str(tmp_path / "f9r.ubx"), "--json"])
    info = json.loads(r.stdout)
    assert info["format"] == "ubx" and info["imu"]["records"] == len(d.imu) - 1 and info["warning_count"] == 1
    r = runner.invoke(app, ["convert", str(tmp_path / "f9r.ubx"), "--kind", "imu", "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    with pytest.warns(DataWarning):
        imu = read_ubx(tmp_path / "f9r.ubx").imu
    np.testing.assert_allclose(read_imu(tmp_path / "imu.txt").dtheta_b, imu.dtheta_b, rtol=1e-9, atol=1e-15)
    r = runner.invoke(app, ["convert", str(DATA / "navisys-gr8013w.nmea"), "--kind", "gnss", "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    g = read_gnss(tmp_path / "gnss.txt")
    np.testing.assert_allclose(g.lat_rad / DEG, [52.514809167, 52.514809333, 52.514809667], atol=1e-9)
    (tmp_path / "bad.nmea").write_text("$GPRMC,1,2\n")
    r = runner.invoke(app, ["inspect", str(tmp_path / "bad.nmea")])
    assert r.exit_code == 2 and r.output.count("\n") == 1 and "Traceback" not in r.output
    assert r.output.startswith(f"error: {tmp_path / 'bad.nmea'}: no GGA, GNS, RMC or GLL sentence")


def test_receivers_fused_solution_as_the_reference(tmp_path):
    """An F9R logs its own fused solution: NAV-PVAT (position, velocity, vehicle attitude), or
    NAV-PVT with NAV-ATT. Read back as a reference it equals the trajectory written, to the
    messages' resolution; `landnav evaluate --reference drive.ubx` compares a solution with it."""
    from pyubx2 import GET, UBXMessage
    from typer.testing import CliRunner

    from landnav import sim
    from landnav.cli import app
    from landnav.evaluate import compare
    from landnav.io import write_nav
    from landnav.io.ubx import read_ubx, write_ubx
    d = sim.simulate("city", "mems-automotive", 1, rate_hz=50.0, duration_s=60.0, week=2345)
    truth = d.truth
    pick = np.arange(0, len(truth), 5)                  # 10 Hz of the 50 Hz truth
    from landnav.trajectory import Trajectory
    ref = Trajectory(truth.time_s[pick], truth.lat_rad[pick], truth.lon_rad[pick], truth.height_m[pick],
                     truth.v_n[pick], truth.rpy_rad[pick])
    write_ubx(tmp_path / "f9r.ubx", d.gnss, 2345, None, reference=ref)
    log = read_ubx(tmp_path / "f9r.ubx")
    assert log.counts["NAV-PVAT"] == len(ref) and "NAV-PVAT" in log.reference.source
    c = compare(log.reference, ref)
    assert c.horizontal_m.max() < 0.02 and np.degrees(np.abs(c.att_rpy_rad)).max() < 2e-5
    write_nav(tmp_path / "truth.nav", truth)
    r = CliRunner().invoke(app, ["evaluate", "--nav", str(tmp_path / "truth.nav"), "--reference", str(tmp_path / "f9r.ubx"),
                                 "--json"])
    assert r.exit_code == 0, r.output
    import json
    assert json.loads(r.stdout)["horizontal_m"]["max"] < 0.02
    # NAV-PVT positions with NAV-ATT attitudes of the same iTOW
    write_ubx(tmp_path / "pvt.ubx", d.gnss, 2345, None)
    att = b"".join(UBXMessage("NAV", "NAV-ATT", GET, iTOW=int(round(t * 1000)), roll=1.5, pitch=-0.5, heading=350.0)
                   .serialize() for t in d.gnss.time_s)
    (tmp_path / "pvt_att.ubx").write_bytes((tmp_path / "pvt.ubx").read_bytes() + att)
    ref2 = read_ubx(tmp_path / "pvt_att.ubx").reference
    assert len(ref2) == len(d.gnss) and "NAV-PVT + attitude" in ref2.source
    np.testing.assert_allclose(np.degrees(ref2.rpy_rad[0]), [1.5, -0.5, -10.0], atol=1e-5)
    r = CliRunner().invoke(app, ["evaluate", "--nav", str(tmp_path / "truth.nav"), "--reference", str(tmp_path / "pvt.ubx")])
    assert r.exit_code == 2 and "no fused solution" in r.output


def test_sensor_time_far_from_gps_time_is_named(tmp_path):
    """ESF time tags are the receiver's sensor time (the real F9R pair: 514.157 s, sent beside
    an RMC of 10:36:07 UTC, 556585 s of GPS week): a log whose tags are far from GPS time gets
    a warning with the offset the stream order shows (GPS time of each fix minus the tag sent
    last before it), to within the output latency; with the offset set, none."""
    from landnav import sim
    from landnav.io.ubx import read_ubx, write_ubx
    d = sim.simulate("static", "mems-automotive", 1, rate_hz=50.0, duration_s=10.0, week=2345)
    write_ubx(tmp_path / "boot.ubx", d.gnss, 2345, d.imu, sensor_time_offset_s=345000.0)
    with pytest.warns(DataWarning, match=r"ESF time tags are not GPS time.*is 345000\.0\d\d s"):
        log = read_ubx(tmp_path / "boot.ubx")
    assert log.counts["gps_minus_sensor_time_s"] == pytest.approx(345000.0, abs=0.03)
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fixed = read_ubx(tmp_path / "boot.ubx", {"sensor_time_offset_s": 345000.0})
    np.testing.assert_allclose(fixed.imu.time_s, d.imu.time_s, atol=1e-6)


# GPSD's logs kept whole, with the TPV reports of their .chk (mode, lat, lon, alt, time where
# GPSD gives one), and how closely GPSD's coordinates follow the sentences it reports: the RMC's,
# rounded to 1e-4 minutes (1.7e-6 deg), or the GGA's to 1e-9 deg; GPS - UTC on the log's date
# (IERS Bulletin C)
GPSD_LOGS = [("magellan-ac12.log", 1.7e-6, 14), ("sirf-trig-beidou-gb.log", 1e-8, 16)]


@pytest.mark.parametrize("name,atol_deg,leap", GPSD_LOGS)
def test_a_gpsd_log_as_gpsd_keeps_it_against_gpsds_own_output(tmp_path, name, atol_deg, leap):
    """GPSD's logs whole (a .log name, a '#' header; the SiRF's NMEA lines end in CR LF and hold
    a GP GGA and a GN GNS of each epoch): `landnav convert` with neither --kind nor a
    configuration finds every epoch GPSD reports a fix at, at GPSD's time, position and
    ellipsoidal height."""
    import json

    from typer.testing import CliRunner

    from landnav.cli import app
    from landnav.io import read_gnss
    log = DATA / name
    r = CliRunner().invoke(app, ["convert", str(log), "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    g = read_gnss(tmp_path / "gnss.txt")
    week = int(r.output.split("GPS week ")[1].split(")")[0])
    want = [x for x in json.loads(log.with_suffix(".tpv.json").read_text()) if x["mode"] >= 2]
    assert len(g) == len(want)
    for x, sow in zip(want, g.time_s):
        if "time" in x:
            utc = dt.datetime.fromisoformat(x["time"].replace("Z", "+00:00"))
            d = utc - GPS_EPOCH       # whole seconds apart from the microseconds: exact to the ms
            assert sow == pytest.approx(d.days * 86400 + d.seconds + leap - 604800 * week + d.microseconds / 1e6, abs=1e-9)
    np.testing.assert_allclose(g.lat_rad / DEG, [x["lat"] for x in want], atol=atol_deg, rtol=0)
    np.testing.assert_allclose(g.lon_rad / DEG, [x["lon"] for x in want], atol=atol_deg, rtol=0)
    three_d = [i for i, x in enumerate(want) if x["mode"] == 3 and "alt" in x]
    if name != "magellan-ac12.log":      # the AC12's TPV alt is above mean sea level (no geoid separation given)
        np.testing.assert_allclose(g.height_m[three_d], [want[i]["alt"] for i in three_d], atol=0.01)


def test_a_receivers_simulation_is_no_fix():
    """GPSD's Garmin Geko 201 log in demo mode ("no actual fixes", its header says): its GGA
    quality 8 is a simulation, so the log holds no fix, and the error says why."""
    with pytest.raises(InputError, match="2 GGA sentences of the receiver's simulation \\(quality 8\\): no GNSS fix"):
        read_nmea(DATA / "garmin-geko201-demo.log")
