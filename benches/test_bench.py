"""Speed benchmarks (pytest-benchmark). Run: python3 -m pytest benches --benchmark-only

Not part of the test suite: speed is measured here, never asserted by tests.
"""

from pathlib import Path

import numpy as np
import pytest

import landnav
from landnav import sim
from landnav.io import read_imu, write_imu


@pytest.fixture(scope="module")
def hour():
    return sim.simulate("static", "mems-automotive", 1, duration_s=3600.0)


def test_mechanize_one_hour_200hz(benchmark, hour):
    """720 000 epochs through the Python API (landnav.mechanize)."""
    init = hour.truth.state(0)
    nav = benchmark(landnav.mechanize, hour.imu, init)
    assert len(nav) == 720_001


def test_simulate_long_scenario(benchmark):
    """Simulating the `long` scenario (1 h, 200 Hz, with sensor errors)."""
    s = benchmark.pedantic(sim.simulate, args=("long", "mems-automotive", 1), rounds=2, iterations=1)
    assert s.info["duration_s"] > 3500


def test_read_imu_720000_lines(benchmark, hour, tmp_path_factory):
    """Reading a 720 000-line IMU file (KF-GINS text)."""
    p = tmp_path_factory.mktemp("b") / "imu.txt"
    write_imu(p, hour.imu)
    imu = benchmark.pedantic(read_imu, args=(p,), rounds=3, iterations=1)
    assert len(imu) == 720_000
    np.testing.assert_array_equal(imu.dv_b, hour.imu.dv_b)


@pytest.fixture(scope="module")
def hour_drive():
    """The hour-long drive, mems-automotive IMU at 200 Hz, 1 Hz GNSS."""
    return sim.simulate("long", "mems-automotive", 1, lever_arm_b_m=(0.0, 0.0, -1.0))


def test_gnss_ins_forward_and_smoother_one_hour(benchmark, hour_drive):
    """Forward EKF + RTS over 1 h of 200 Hz IMU with 1 Hz GNSS, through the Python API."""
    from landnav.config import defaults
    from landnav.processing.integrate import process
    g = sim.GRADES["mems-automotive"]
    cfg = defaults(imu_noise=dict(arw_deg_sqrt_h=g.arw_dpsh, vrw_m_s_sqrt_h=g.vrw_mpsph, gyro_bias_std_deg_h=g.gyro_bias_dph,
                                  accel_bias_std_mgal=g.accel_bias_mg * 980.665, gyro_scale_std_ppm=g.gyro_scale_ppm,
                                  accel_scale_std_ppm=g.accel_scale_ppm),
                   gnss=dict(lever_arm_frd_m=[0.0, 0.0, -1.0]))
    sol = benchmark.pedantic(process, args=(hour_drive.imu, hour_drive.gnss, cfg), rounds=3, iterations=1)
    benchmark.extra_info.update(sol.timing_s)
    assert len(sol.smoothed) > 17000


def test_standstill_detector_one_hour(benchmark, hour_drive):
    """The standstill detector over 1 h of 200 Hz IMU with 1 Hz GNSS, the default settings (the
    core's windows over the IMU, then the GNSS speed)."""
    from landnav.processing.standstill import detect_stationary
    still = benchmark.pedantic(detect_stationary, args=(hour_drive.imu, hour_drive.gnss, 1.0, 0.15, np.radians(0.5), 0.3),
                               rounds=5, iterations=1, warmup_rounds=1)
    assert 0 < still.sum() < len(still)


def test_allan_deviation_six_hours_six_axes(benchmark):
    """Overlapping Allan deviation of 6 h of 200 Hz data (4.3 M samples x 6 axes), all octave taus."""
    from landnav import characterize
    imu, _ = sim.static_imu("mems-automotive", 6 * 3600.0, 1)
    a = benchmark.pedantic(characterize.allan, args=(imu,), rounds=3, iterations=1)
    assert len(a.tau_s) == 22   # 2^0 .. 2^21 samples: 5 ms .. 2.9 h


def test_thesis_pipeline_one_hour_132hz(benchmark):
    """Bias removal, low-pass, db4 wavelet and thesis mechanization over 1 h at 132 Hz (475 200 samples)."""
    from landnav.processing import dead_reckoning as thesis
    from landnav.io.gyroview import GyroviewLog
    from landnav.processing.preprocess import lowpass_butter, wavelet_denoise
    n = 475_200
    rng = np.random.default_rng(1)
    t = np.arange(n) / 132.0
    log = GyroviewLog(t, rng.normal(0, 0.01, n), rng.normal(0, 0.01, n), rng.normal(0, 0.01, n), rng.normal(0, 0.1, (n, 3)))

    def pipeline():
        thesis.mechanize(log, denoise=lambda a: lowpass_butter(a, 132.0, 5.0))
        return thesis.mechanize(log, denoise=wavelet_denoise)
    s = benchmark.pedantic(pipeline, rounds=5, iterations=1, warmup_rounds=1)
    assert len(s.pos_m) == n


@pytest.fixture(scope="module")
def hour_results(hour_drive, tmp_path_factory):
    """The hour-long drive processed and written as a results folder (18 000 epochs at 5 Hz)."""
    from landnav.config import config_for_grade
    from landnav.io.formats import RunInputs
    from landnav.output.results import read_results, write_run
    from landnav.processing.pipeline import run
    out = tmp_path_factory.mktemp("hour")
    sim.write(hour_drive, out / "data")
    cfg = config_for_grade(sim.GRADES["mems-automotive"])
    sol = run(RunInputs(hour_drive.imu, hour_drive.gnss, week=hour_drive.info["week"]), cfg)
    write_run(sol, out)
    return read_results(out), out


def test_write_updates_csv_one_hour(benchmark, hour_results, tmp_path_factory):
    """Writing the hour's updates.csv (every GNSS, NHC, ZUPT and ZARU update: time, kind, innovations, NIS, flags, unit; %.12g, formatted in the core)."""
    res, _ = hour_results
    out = tmp_path_factory.mktemp("updates") / "updates.csv"
    benchmark.pedantic(res.updates.write_csv, args=(out,), rounds=7, iterations=1, warmup_rounds=1)
    benchmark.extra_info["rows"] = len(res.updates)
    assert out.stat().st_size > 0


def test_export_all_formats_one_hour(benchmark, hour_results, tmp_path_factory):
    """GeoJSON, KML, GPX, Parquet and CSV of the smoothed hour."""
    from landnav.output.export import FORMATS, export
    res, _ = hour_results
    out = tmp_path_factory.mktemp("exp")
    paths = benchmark.pedantic(export, args=(res, out, FORMATS), rounds=3, iterations=1)
    assert len(paths) == 5


def test_plots_and_report_one_hour(benchmark, hour_results, tmp_path_factory):
    """Every figure (with the truth) and report.html of the hour."""
    from landnav.output.report import write_report
    res, folder = hour_results
    out = tmp_path_factory.mktemp("rep")
    p = benchmark.pedantic(write_report, args=(res, out / "report.html"), kwargs={"truth_path": folder / "data" / "truth.nav"},
                           rounds=2, iterations=1)
    assert p.stat().st_size > 100_000


def test_turntable_experiment(benchmark):
    """The study's turntable experiment on its log (rest-based bias, scale factor, standard errors), 132 Hz."""
    from landnav.thesis import experiments as te
    from landnav.thesis.logs import TURNTABLE_ANGLES_DEG, turntable_log
    log = turntable_log(1, 0.015, -0.08, 2.25, rest_s=20.0)
    _table, fit = benchmark(te.turntable, log, TURNTABLE_ANGLES_DEG)
    assert abs(fit["scale_factor"] - 0.015) < 0.0015


def test_static_drift_experiment(benchmark):
    """The study's static drift experiment (Table 3) on a 110 s rest log at 100 Hz: drift per duration, three denoisers, standard errors."""
    from landnav.thesis import experiments as te
    from landnav.thesis.logs import static_log
    log = static_log(1)
    table = benchmark(te.static_drift, log)
    assert len(table) == 5


def test_straight_run_experiment(benchmark):
    """The study's straight-run experiment (Table 8) on the simulated survey (ten runs, 132 Hz): DGPS distance with its standard error, three denoisers."""
    from landnav.thesis import experiments as te
    from landnav.thesis.logs import survey
    log, d = survey(1)
    table = benchmark(te.straight_runs, log, d.gnss)
    assert len(table) == 10


def test_six_position_calibration(benchmark):
    """Six-position accelerometer calibration with standard errors, 30 s per position at 100 Hz."""
    from landnav import characterize as ch
    from landnav.sim.calibration import six_position_log
    imu, _real, gamma = six_position_log(sim.Grade("cal", "bench", accel_bias_mg=30.0, vrw_mpsph=0.15), 1)
    r = benchmark(ch.six_position, imu, gamma)
    assert abs(r["bias_m_s2"]).max() > 0


def test_rotation_calibration(benchmark):
    """Gyro calibration from six rotations and seven 20 s rests at 100 Hz."""
    from landnav import characterize as ch
    from landnav.sim.calibration import rotation_log
    angles = [90, -90, 180, -180, 360, -360]
    imu = rotation_log(angles, 1, 0.01, np.radians(0.1), 2.25)
    r = benchmark(ch.rotation_calibration, imu, angles)
    assert abs(r["z"]["scale"] - 0.01) < 0.0005


def test_poses_at_the_imu_rate_one_hour(benchmark, hour_drive):
    """The hour's forward and smoothed trajectories at every IMU record (765 000 times, the Rust core's poses)."""
    from landnav.config import config_for_grade
    from landnav.io.formats import RunInputs
    from landnav.processing.pipeline import run
    from landnav.processing.poses import at_times, output_times
    sol = run(RunInputs(hour_drive.imu, hour_drive.gnss), config_for_grade(sim.GRADES["mems-automotive"]), nominal=True)
    t = output_times(sol, hour_drive.imu.time_s, "imu")
    p = benchmark.pedantic(at_times, args=(sol, t), kwargs={"states": False}, rounds=3, iterations=1)
    assert len(p.smoothed) == len(t)


def test_write_results_at_the_imu_rate_one_hour(benchmark, hour_drive, tmp_path_factory):
    """Writing the hour's results folder at the IMU rate (forward.nav and smoothed.nav of 765 000 lines, 217 MB, poses and text block by block, formatted in the core; the stds and IMU errors at the 5 Hz epochs)."""
    from landnav.config import config_for_grade
    from landnav.io.formats import RunInputs
    from landnav.output.results import write_run
    from landnav.processing.pipeline import run
    from landnav.processing.poses import output_times
    sol = run(RunInputs(hour_drive.imu, hour_drive.gnss), config_for_grade(sim.GRADES["mems-automotive"]), nominal=True)
    t = output_times(sol, hour_drive.imu.time_s, "imu")
    out = tmp_path_factory.mktemp("imu_rate")
    benchmark.pedantic(write_run, args=(sol, out), kwargs={"times": t}, rounds=2, iterations=1)


def test_convert_imu_one_hour_200hz(benchmark, hour, tmp_path_factory):
    """landnav convert of the hour's IMU (720 000 KF-GINS lines) to KF-GINS text: read and write."""
    from typer.testing import CliRunner
    from landnav.cli import app
    from landnav.io import write_imu
    d = tmp_path_factory.mktemp("convert")
    write_imu(d / "imu.txt", hour.imu)
    r = benchmark.pedantic(CliRunner().invoke, args=(app, ["convert", str(d / "imu.txt"), "--kind", "imu", "--out",
                                                         str(d / "out")]), rounds=2, iterations=1)
    assert r.exit_code == 0, r.output


def test_inspect_imu_one_hour_200hz(benchmark, hour, tmp_path_factory):
    """landnav inspect of the hour's IMU file (720 000 KF-GINS lines)."""
    from landnav.io import write_imu
    from landnav.io.inspect import inspect_file
    d = tmp_path_factory.mktemp("inspect")
    write_imu(d / "imu.txt", hour.imu)
    info = benchmark.pedantic(inspect_file, args=(d / "imu.txt",), rounds=2, iterations=1)
    assert info["records"]["records"] == len(hour.imu)


def test_read_ubx_ten_minutes_f9r(benchmark, tmp_path_factory):
    """Reading 10 min of an F9R-style UBX log (200 Hz gyro and accelerometer in separate ESF-MEAS messages, 1 Hz NAV-PVT; 240 000 messages)."""
    import warnings
    from landnav.io.ubx import read_ubx, write_ubx
    d = sim.simulate("static", "mems-automotive", 1, duration_s=600.0)
    p = tmp_path_factory.mktemp("ubx") / "f9r.ubx"
    write_ubx(p, d.gnss, 2345, d.imu, accel_lag_s=0.005)

    def read():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return read_ubx(p)
    log = benchmark.pedantic(read, rounds=3, iterations=1)
    assert len(log.imu) == len(d.imu) - 1


SHARED = Path(__file__).resolve().parents[1].parent / "shared" / "data"


def _drive(fmt: str, path: Path):
    """Read and process a recorded drive as `landnav process --format` does (no writing)."""
    import warnings

    from landnav.errors import DataWarning
    from landnav.processing.pipeline import load, run
    if not path.exists():
        pytest.skip(f"the real drives are not here ({SHARED})")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        cfg, inputs = load(None, fmt=fmt, drive=path)
        return run(inputs, cfg)


def test_city_phone_drive(benchmark):
    """The 26 min city phone drive (79 000 IMU records at 50 Hz): read, pair, link the clocks, find the lag, estimate the mounting (its own pass), forward EKF + RTS, and the std's consider runs (the mounting's pitch and yaw, the lag: three more passes)."""
    _drive("nsr", SHARED / "nsr-phone-drives" / "20201121_152755_city")
    benchmark.pedantic(_drive, args=("nsr", SHARED / "nsr-phone-drives" / "20201121_152755_city"), rounds=3)


def _drive_tight(path: Path):
    """The city phone drive tightly coupled: `_drive` with gnss.coupling = "tight" (its .nex read
    and its satellites built too)."""
    import warnings

    from landnav.errors import DataWarning
    from landnav.processing.pipeline import load, run
    if not path.exists():
        pytest.skip(f"the real drives are not here ({SHARED})")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        cfg, inputs = load(None, fmt="nsr", drive=path, overrides={"gnss": {"coupling": "tight"}})
        return run(inputs, cfg)


def test_city_phone_drive_tight(benchmark):
    """The 26 min city phone drive tightly coupled: as the loosely coupled row, and the .nex read (1579 epochs, 58 000 measurements, the ephemerides decoded), the satellites' table built, and every pass with 11 satellites an epoch (pseudorange and Doppler each, 23 states)."""
    _drive_tight(SHARED / "nsr-phone-drives" / "20201121_152755_city")
    benchmark.pedantic(_drive_tight, args=(SHARED / "nsr-phone-drives" / "20201121_152755_city",), rounds=3)


@pytest.fixture(scope="module")
def hour_satellites(hour_drive):
    """The hour-long drive's raw GNSS (GPS + Galileo, 10 satellites an epoch above the mask) as
    the tightly coupled filter takes it."""
    import pymap3d

    from landnav.gnss import tight
    from landnav.sim.constellation import walker
    from landnav.sim.raw_gnss import KLOBUCHAR, simulate_raw
    h = hour_drive
    t0 = h.truth.week * 604800.0 + h.truth.time_s[0]
    eph = walker("GE", t0, t0 + 3600.0, np.random.default_rng(2))
    raw = simulate_raw(h.truth, eph, seed=3, systems="GE")
    x, y, z = pymap3d.geodetic2ecef(h.gnss.lat_rad, h.gnss.lon_rad, h.gnss.height_m, deg=False)
    return tight.satellites(raw.observations, eph, KLOBUCHAR, h.gnss.time_s + h.truth.week * 604800.0,
                            np.column_stack([x, y, z]))


def _hour_config():
    from landnav.config import defaults
    g = sim.GRADES["mems-automotive"]
    return defaults(imu_noise=dict(arw_deg_sqrt_h=g.arw_dpsh, vrw_m_s_sqrt_h=g.vrw_mpsph, gyro_bias_std_deg_h=g.gyro_bias_dph,
                                   accel_bias_std_mgal=g.accel_bias_mg * 980.665, gyro_scale_std_ppm=g.gyro_scale_ppm,
                                   accel_scale_std_ppm=g.accel_scale_ppm),
                    gnss=dict(lever_arm_frd_m=[0.0, 0.0, -1.0]))


def test_gnss_ins_tight_one_hour(benchmark, hour_drive, hour_satellites):
    """Forward EKF + RTS over the same hour tightly coupled: 10 satellites an epoch at 1 Hz (36 000 pseudoranges and as many Dopplers, each its own gated update), 23 states (the clock, its drift and Galileo's bias). Each round follows an untimed loosely coupled run of the hour; the ratio of their medians is in extra_info."""
    import time

    from landnav.processing.integrate import process
    cfg = _hour_config()
    loose: list[float] = []

    def loose_first():
        # untimed, before each timed round: the two alternate on the same machine state
        t = time.perf_counter()
        process(hour_drive.imu, hour_drive.gnss, cfg)
        loose.append(time.perf_counter() - t)

    sol = benchmark.pedantic(process, args=(hour_drive.imu, hour_drive.gnss, cfg), kwargs={"satellites": hour_satellites},
                             setup=loose_first, rounds=5, iterations=1)
    tight_s = list(benchmark.stats.stats.data)
    benchmark.extra_info.update({"loose_median_s": float(np.median(loose)), "tight_median_s": float(np.median(tight_s)),
                                 "tight_over_loose": float(np.median(tight_s) / np.median(loose))})
    assert (sol.updates.kind == "pseudorange").sum() > 30000


def test_wid_trial(benchmark):
    """A WID trial (trial02, 134 s at 100 Hz): read, find the time scale and the lag, estimate the mounting, forward EKF + RTS, and the std's consider runs (three more passes)."""
    _drive("wid", SHARED / "wid-car-dev" / "trial02")
    benchmark.pedantic(_drive, args=("wid", SHARED / "wid-car-dev" / "trial02"), rounds=5)


@pytest.fixture(scope="module")
def rinex_day(tmp_path_factory):
    """A day of 1 Hz RINEX 3 observations: 10 GPS and 10 BeiDou satellites, four codes each
    (1.73 million satellite lines, 121 MB), as RTKLIB's converter writes them."""
    import datetime as dt
    rng = np.random.default_rng(1)
    sats = [f"G{k:02d}" for k in range(1, 11)] + [f"C{k:02d}" for k in range(1, 11)]
    head = [f"{'     3.04':9}{'':11}{'OBSERVATION DATA':20}{'M: Mixed':20}RINEX VERSION / TYPE",
            f"{'G    4 C1C L1C D1C S1C':60}SYS / # / OBS TYPES", f"{'C    4 C2I L2I D2I S2I':60}SYS / # / OBS TYPES",
            f"{'  2019     4    28     0     0    0.0000000     GPS':60}TIME OF FIRST OBS", f"{'':60}END OF HEADER"]
    parts = ["\n".join(head) + "\n"]
    pr = rng.uniform(2e7, 2.5e7, 20)
    start = dt.datetime(2019, 4, 28)
    for e in range(86400):
        w = start + dt.timedelta(seconds=e)
        parts.append(f"> {w.year:4d} {w.month:2d} {w.day:2d} {w.hour:2d} {w.minute:2d}{w.second:11.7f}  0 20\n")
        parts.append("".join(f"{s}{p + 100.0 * e:14.3f}  {5.25 * p:14.3f}3 {-1234.567:14.3f}  {40.0:14.3f}  \n"
                             for s, p in zip(sats, pr)))
    path = tmp_path_factory.mktemp("rinex") / "day.obs"
    path.write_text("".join(parts))
    return path


def test_read_rinex_observations_one_day_1hz(benchmark, rinex_day):
    """A day of 1 Hz RINEX 3 observations read into landnav's Observations (epoch lines in
    Python, the values' columns by numpy)."""
    from landnav.io.rinex_obs import read_rinex_obs
    obs = benchmark.pedantic(read_rinex_obs, args=(rinex_day,), rounds=3, iterations=1)
    assert len(obs) == 86400 * 20 and np.isfinite(obs.values["C1C"][obs.sat == "G01"]).all()


@pytest.fixture(scope="module")
def raw_city():
    """The simulated city drive's raw GNSS: 20 min at 1 Hz, GPS + Galileo + BeiDou, 24 satellites
    an epoch, a city canyon over the middle 10 minutes."""
    from landnav.sim.constellation import walker
    from landnav.sim.raw_gnss import city_canyon, simulate_raw
    s = sim.simulate("city", "tactical", seed=1, rate_hz=50)
    t0 = s.truth.week * 604800.0 + s.truth.time_s[0]
    eph = walker("GEC", t0, t0 + s.truth.time_s[-1] - s.truth.time_s[0], np.random.default_rng(2))
    return simulate_raw(s.truth, eph, seed=3, scenes=[city_canyon(300, 900)]), eph


def test_spp_simulated_city_20_min(benchmark, raw_city):
    """Single-point fixes of the simulated 20-minute city drive (1157 epochs, GPS + Galileo + BeiDou, 15-26 satellites an epoch): Doppler smoothing, per epoch weighted least squares with chi-square exclusion, Doppler velocity."""
    from landnav.gnss import spp
    from landnav.sim.raw_gnss import KLOBUCHAR
    raw, eph = raw_city
    fixes, counts = benchmark.pedantic(spp.solve, args=(raw.observations, eph, KLOBUCHAR), rounds=3, iterations=1)
    assert counts["solved"] > 1100
    benchmark.extra_info["epochs"] = counts["epochs"]


def test_spp_kinematic_simulated_city_20_min(benchmark, raw_city):
    """The same drive's kinematic fixes (`landnav spp --kinematic`): per epoch the satellites at transmission, the single-point test, the prediction, each satellite's gate and one update of 11 states, then the RTS smoother over the epochs."""
    from landnav.gnss import kinematic
    from landnav.sim.raw_gnss import KLOBUCHAR
    raw, eph = raw_city
    fixes, counts = benchmark.pedantic(kinematic.solve, args=(raw.observations, eph, KLOBUCHAR), rounds=3, iterations=1)
    assert counts["solved"] > 1100
    benchmark.extra_info["epochs"] = counts["epochs"]


def test_read_phone_nex_city_drive(benchmark):
    """The phone's 26-minute raw GNSS log (.nex, 2.9 MB, 9283 messages): framing, 58 000 measurements, GPS, Galileo and BeiDou subframes decoded."""
    from landnav.io.nex import read_nex
    path = SHARED / "nsr-phone-drives" / "20201121_152755_city" / "20201121_152755_GNSS_raw.nex"
    if not path.exists():
        pytest.skip("../shared/data is not here")
    import warnings

    def read():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return read_nex(path)
    log = benchmark.pedantic(read, rounds=3, iterations=1)
    assert log.counts["epochs"] == 1579
