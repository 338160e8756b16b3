"""The 2004 pipeline's parts: Gyroview and DGPS readers, bias removal, low-pass and wavelet
denoising, thesis-mode mechanization."""

import math

import numpy as np
import pytest

from landnav import DataWarning, InputError
from landnav.processing import dead_reckoning as thesis
from landnav.io.dgps import gps_seconds_of_week, read_nmea, read_trimble_csv
from landnav.io.gyroview import GyroviewLog, read_gyroview, read_gyroview_blocks, write_gyroview
from landnav.processing.preprocess import lowpass_butter, lowpass_fir, remove_bias, wavelet_denoise
from landnav.units import DEG, G0_M_S2
from nmea_sentences import sentence


def test_db4_filters_equal_the_study_printed_coefficients():
    import pywt
    w = pywt.Wavelet("db4")
    printed = {  # the 2004 study, section on wavelet denoising
        "rec_lo": [0.2304, 0.7148, 0.6309, -0.0280, -0.1870, 0.0308, 0.0329, -0.0106],   # lor
        "dec_lo": [-0.0106, 0.0329, 0.0308, -0.1870, -0.0280, 0.6309, 0.7148, 0.2304],   # lod
        "dec_hi": [-0.2304, 0.7148, -0.6309, -0.0280, 0.1870, 0.0308, -0.0329, -0.0106],  # hid
        "rec_hi": [-0.0106, -0.0329, 0.0308, 0.1870, -0.0280, -0.6309, 0.7148, -0.2304],  # hir
    }
    for name, coeffs in printed.items():
        np.testing.assert_array_equal(np.round(getattr(w, name), 4), coeffs)


def _log(n=1320, rate=132.0):
    t = np.arange(n) / rate
    return GyroviewLog(t, np.radians(1.0 + 0.1 * np.sin(t)), np.radians(-2.0 + 0.0 * t), np.radians(0.5 * np.cos(t)),
                       np.column_stack([0.01 * np.sin(t), 0.02 * np.cos(t), -1.0 + 0.001 * t]) * G0_M_S2)


def test_gyroview_round_trip_and_header_variants(tmp_path):
    log = _log()
    p = tmp_path / "a.txt"
    write_gyroview(p, log)
    back = read_gyroview(p)
    np.testing.assert_allclose(back.roll_rad, log.roll_rad, atol=1e-6 * DEG)
    np.testing.assert_allclose(back.f_b, log.f_b, atol=1e-8 * G0_M_S2)
    body = [l.split("\t") for l in p.read_text().splitlines()[1:]]
    variants = {
        "comma.csv": ("time_s,roll_deg,pitch_deg,yaw_rate_deg_s,x_accel_g,y_accel_g,z_accel_g", ",", 1.0),
        "space.txt": ("TIME[ms]  ROLL[deg] PITCH[deg] YawRate[deg/s] XAccel[g] YAccel[g] ZAccel[g]", " ", 1e3),
        "tabs.txt": ("Time (s)\tRoll (Deg)\tPitch (deg)\tYaw Rate (dps)\tX Accel (mg)\tY Accel (mg)\tZ Accel (mg)", "\t", None),
    }
    for name, (header, sep, tscale) in variants.items():
        rows = []
        for r in body:
            v = [float(x) for x in r]
            if tscale:
                v[0] *= tscale
            else:
                v[4:] = [x * 1e3 for x in v[4:]]
            rows.append(sep.join(f"{x:.6f}" for x in v))
        (tmp_path / name).write_text(header + "\n" + "\n".join(rows) + "\n")
        b = read_gyroview(tmp_path / name)
        np.testing.assert_allclose(b.time_s, log.time_s, atol=1e-6)
        np.testing.assert_allclose(b.f_b, log.f_b, atol=2e-6 * G0_M_S2, err_msg=name)


def test_gyroview_bad_files(tmp_path):
    p = tmp_path / "b.txt"
    write_gyroview(p, _log(50))
    lines = p.read_text().splitlines()
    (tmp_path / "missing.txt").write_text("\n".join([lines[0].replace("\tZ Accel (g)", "")] +
                                                    ["\t".join(l.split("\t")[:-1]) for l in lines[1:]]) + "\n")
    with pytest.raises(InputError, match="header lacks accel_z") as ei:
        read_gyroview(tmp_path / "missing.txt")
    assert ei.value.line == 1
    (tmp_path / "unit.txt").write_text("\n".join([lines[0].replace("(deg/s)", "(rpm)")] + lines[1:]) + "\n")
    with pytest.raises(InputError, match="unknown unit 'rpm' for yaw rate"):
        read_gyroview(tmp_path / "unit.txt")
    (tmp_path / "trunc.txt").write_text("\n".join(lines[:-1] + [lines[-1][:15]]))
    with pytest.warns(DataWarning, match="1 truncated last line left out: line 51"):
        assert len(read_gyroview(tmp_path / "trunc.txt")) == 49
    (tmp_path / "restart.txt").write_text("\n".join(lines + lines) + "\n")
    with pytest.warns(DataWarning, match="2 logging blocks"):
        assert len(read_gyroview_blocks(tmp_path / "restart.txt")) == 2
    with pytest.warns(DataWarning), pytest.raises(InputError, match="2 logging blocks"):
        read_gyroview(tmp_path / "restart.txt")
    big = lines[:10] + [lines[10].split("\t")[0] + "\t1\t1\t150\t0\t0\t-1"] + lines[11:]
    (tmp_path / "range.txt").write_text("\n".join(big) + "\n")
    with pytest.raises(InputError, match="yaw rate 150 deg/s is beyond the range 100 deg/s") as ei:
        read_gyroview(tmp_path / "range.txt")
    assert ei.value.line == 11



def test_nmea_gga_rmc(tmp_path):
    lines = []
    for k in range(5):
        ss = f"{10 + k:02d}"
        lines.append(sentence(f"GPRMC,1200{ss}.00,A,0301.8000,N,10142.5000,E,5.0,90.0,011204,,,D"))
        lines.append(sentence(f"GPGGA,1200{ss}.00,0301.8000,N,10142.5{k}00,E,2,08,1.2,40.0,M,5.0,M,,"))
    lines.insert(3, lines[3][:-2] + "00")                          # a bad checksum
    lines.append(sentence("GPGGA,120020.00,,,,,0,00,,,M,,M,,"))    # no fix
    p = tmp_path / "d.nmea"
    p.write_text("\n".join(lines) + "\n")
    with pytest.warns(DataWarning) as w:
        g = read_nmea(p)
    text = " ".join(str(x.message) for x in w)
    assert "1 NMEA sentences with a bad checksum" in text and "1 GGA sentences without a fix" in text
    assert len(g) == 5
    # GPS - UTC was 13 s in 2004 (not today's 18)
    week, sow = gps_seconds_of_week(__import__("datetime").datetime(2004, 12, 1, 12, 0, 10, tzinfo=__import__("datetime").timezone.utc), 13)
    assert g.time_s[0] == pytest.approx(sow) and week == 1299
    assert g.lat_rad[0] == pytest.approx((3 + 1.8 / 60) * DEG)
    assert g.height_m[0] == pytest.approx(45.0) and np.isnan(g.std_ned_m).all() and g.hdop[0] == 1.2
    from landnav.config import defaults
    from landnav.processing.gnss_noise import completed
    g = completed(g, defaults(readers_only=True, drive={"gnss_uere_m": 0.5}), {})
    assert g.std_ned_m[0].tolist() == pytest.approx([0.6, 0.6, 0.9])
    (tmp_path / "nofix.nmea").write_text(sentence("GPGGA,120020.00,,,,,0,00,,,M,,M,,") + "\n")
    with pytest.raises(InputError, match="no GGA, GNS, RMC or GLL sentence with a fix.*1 GGA sentences without a fix"):
        read_nmea(tmp_path / "nofix.nmea")


def test_trimble_csv_with_a_column_map(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("GPS Time,Latitude,Longitude,HAE\n100.0,3.03,101.7,45.1\n101.0,3.03001,101.7,45.2\n")
    g = read_trimble_csv(p, {"time": "GPS Time", "lat": "Latitude", "lon": "Longitude", "height": "HAE"})
    assert len(g) == 2 and g.height_m[1] == 45.2
    with pytest.raises(InputError, match="no column 'height' for height"):
        read_trimble_csv(p, {"time": "GPS Time", "lat": "Latitude", "lon": "Longitude"})


def test_filters_and_bias():
    fs = 132.0
    t = np.arange(20000) / fs
    slow, fast = np.sin(2 * np.pi * 0.5 * t), 0.5 * np.sin(2 * np.pi * 30 * t)
    x = np.column_stack([slow + fast + 0.3, slow])
    for y in (lowpass_butter(x, fs, 5.0), lowpass_fir(x, fs, 5.0, 5.0, 201)):
        core = slice(1000, -1000)
        assert np.abs(y[core, 0] - 0.3 - slow[core]).max() < 0.01     # zero phase: no delay, 30 Hz gone
    assert abs(remove_bias(x)[:, 0].mean()) < 1e-12 and remove_bias(x, slice(0, 100))[:100, 1].mean() == pytest.approx(0, abs=1e-12)
    # causal Butterworth delays: the zero-phase version does not
    yc = lowpass_butter(x[:, 1], fs, 5.0, zero_phase=False)
    assert np.abs(yc[1000:-1000] - slow[1000:-1000]).max() > 0.05
    noisy = slow + np.random.default_rng(1).normal(0, 0.2, len(t))
    for thr in ("universal", "sure"):
        d = wavelet_denoise(noisy, threshold=thr)
        assert len(d) == len(noisy)
        assert np.sqrt(np.mean((d - slow) ** 2)) < 0.5 * np.sqrt(np.mean((noisy - slow) ** 2)), thr


def test_thesis_mechanization_closed_forms():
    rate = 132.0
    t = np.arange(int(20 * rate)) / rate
    n = len(t)
    # constant acceleration along x, level, raw values: x = a t^2 / 2 exactly (trapezoids);
    # the file holds a / 9.8071 in g, which thesis mode multiplies by its gain 9.8071
    a = 0.05
    f_g = np.column_stack([np.full(n, a / thesis.THESIS_GAIN_M_S2), np.zeros(n), np.zeros(n)])
    s = thesis.mechanize(GyroviewLog(t, np.zeros(n), np.zeros(n), np.zeros(n), f_g * G0_M_S2), bias_window=False)
    np.testing.assert_allclose(s.pos_m[1:, 0], 0.5 * a * t[1:] ** 2, rtol=1e-9)
    # a rest-to-rest run with a 30 mg bias and gravity on z: the whole-log mean removes both
    T, A = 20.0, 1.0
    acc = A * np.sin(2 * np.pi * t / T)
    f = np.column_stack([acc / thesis.THESIS_GAIN_M_S2 + 0.03, np.full(n, 0.01), np.full(n, -1.0)]) * G0_M_S2
    s = thesis.mechanize(GyroviewLog(t, np.zeros(n), np.zeros(n), np.full(n, 0.001), f))
    assert s.pos_m[-1, 0] == pytest.approx(A * T ** 2 / (2 * np.pi), rel=2e-3)
    assert abs(s.pos_m[-1, 1]) < 0.05 and abs(s.yaw_rad[-1]) < 1e-12
    # yaw from the yaw rate rotates the track
    s = thesis.mechanize(GyroviewLog(t, np.zeros(n), np.zeros(n), np.full(n, np.radians(90) / t[-1]),
                                     np.column_stack([np.full(n, 0.01), np.zeros(n), np.zeros(n)]) * G0_M_S2),
                         bias_window=False)
    assert s.yaw_rad[-1] == pytest.approx(math.pi / 2) and s.pos_m[-1, 1] > 0


def _turntable_log(scale=0.02, bias_deg_s=0.05):
    from landnav import sim
    from landnav.sim.gyroview import gyroview_log
    from landnav.sim.motion import stand, turn
    segs = [stand(10)]
    for a in (15, 30, 45, 60, 75, 90):
        segs += [turn(a / 15, a), stand(10)]
    g = gyroview_log(sim.simulate(segs, "perfect", 1, rate_hz=132.0))
    return GyroviewLog(g.time_s, g.roll_rad, g.pitch_rad, g.yaw_rate_rad_s * (1 + scale) + np.radians(bias_deg_s), g.f_b)


def test_turntable_recovers_scale_factor_and_bias(tmp_path):
    from landnav.thesis import experiments as te
    table, fit = te.turntable(_turntable_log(), [15, 30, 45, 60, 75, 90])
    assert fit["scale_factor"] == pytest.approx(0.02, rel=0.10)
    assert fit["bias_deg_s"] == pytest.approx(0.05, rel=0.10)
    assert list(table.study_measured_deg) == [14.095, 28.865, 43.738, 58.6, 73.517, 88.41]
    from typer.testing import CliRunner
    from landnav.cli import app
    write_gyroview(tmp_path / "tt.txt", _turntable_log())
    r = CliRunner().invoke(app, ["thesis", "turntable", str(tmp_path / "tt.txt"), "--out", str(tmp_path / "tt")])
    assert r.exit_code == 0, r.output
    assert "scale factor 1.99" in r.output or "scale factor 2.0" in r.output


def test_simulated_inclinometer_sees_acceleration():
    """The unit's pitch output leans by atan(a/g) under a forward acceleration."""
    from landnav import sim
    from landnav.sim.gyroview import gyroview_log
    from landnav.sim.motion import accelerate, cruise, stand
    s = sim.simulate([stand(5), accelerate(10, 36.0), cruise(5)], "perfect", 1, rate_hz=100.0)
    g = gyroview_log(s, tau_s=0.1, angle_noise_deg=0.0)
    k = np.searchsorted(g.time_s, 10.0)   # mid-acceleration: a = 2 m/s^2
    assert np.degrees(g.pitch_rad[k]) == pytest.approx(np.degrees(np.arctan2(2.0, 9.806)), abs=0.1)


def test_static_drift_table(tmp_path):
    from landnav import sim
    from landnav.thesis import experiments as te
    from landnav.sim.gyroview import gyroview_log
    log = gyroview_log(sim.simulate("static", "rga300ca", 1, rate_hz=132.0, duration_s=110.0))
    t = te.static_drift(log)
    assert list(t.duration_s) == [10, 30, 50, 70, 100]
    assert (t[["none_m", "lowpass_m", "wavelet_m"]] > 0).all().all()
    with pytest.raises(InputError, match="shorter than 200"):
        te.static_drift(log, [200])


def test_straight_run_experiment(tmp_path):
    """Simulated second survey: ten rest-to-rest runs, DGPS at 1 Hz; thesis-mode errors per run."""
    from landnav import sim
    from landnav.thesis import experiments as te
    from landnav.io import write_gnss
    from landnav.sim.gyroview import gyroview_log
    s = sim.simulate("straight", "rga300ca", 1, rate_hz=132.0, gnss_std_ned_m=(0.3, 0.3, 0.5), lever_arm_b_m=(0, 0, -0.9))
    log = gyroview_log(s, zero_time=False)
    t = te.straight_runs(log, s.gnss)
    assert len(t) == 10
    np.testing.assert_allclose(t.gps_distance_m, np.arange(10, 101, 10), atol=1.0)
    assert (t.lowpass_dx_m.abs() < 5.0).all()
    write_gyroview(tmp_path / "survey.txt", log)
    write_gnss(tmp_path / "dgps.txt", s.gnss)
    from typer.testing import CliRunner
    from landnav.cli import app
    r = CliRunner().invoke(app, ["thesis", "straight", "--imu", str(tmp_path / "survey.txt"), "--gnss",
                                 str(tmp_path / "dgps.txt"), "--out", str(tmp_path / "s")])
    assert r.exit_code == 0, r.output
    with pytest.raises(InputError, match="no Gyroview samples"):
        te.straight_runs(gyroview_log(s, zero_time=True), s.gnss)
