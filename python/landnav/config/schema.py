"""The configuration schema: every section and key with its type, default, range and unit, and
how KF-GINS YAML keys map onto it. One schema checks both dialects."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

VEC3 = "vec3"
STR3 = "str3"   # three column names
AXES = "axes"   # per sensor axis (forward, right, down): three numbers, or one for all three


@dataclass(frozen=True)
class Key:
    kind: type | str
    default: Any
    lo: float = -math.inf
    hi: float = math.inf
    unit: str = ""
    required: bool = False
    choices: tuple = ()


def _c(default: str, *choices: str) -> Key:
    """A string key that must be one of ``choices``."""
    return Key(str, default, choices=(default, *choices))


TIME_KEYS = {
    "time": Key(str, ""),
    "time_unit": _c("s", "ms", "us", "ns"),
    "time_epoch": _c("gps_week_seconds", "gps", "unix", "iso8601"),
    "time_zone": Key(str, "UTC"),
    "gps_week": Key(int, -1, -1, 10000, "week; needed to date seconds of week (ISO times in exports)"),
    "delimiter": Key(str, ","),
}


def _v(default, lo=-math.inf, hi=math.inf, unit="", required=False):
    return Key(VEC3, default, lo, hi, unit, required)


SCHEMA: dict[str, dict[str, Key]] = {
    "input": {
        "imu": Key(str, ""), "gnss": Key(str, ""), "odometer": Key(str, ""),
        # RINEX navigation files for raw GNSS (gnss.coupling = "tight"), separated by commas
        "gnss_nav": Key(str, ""),
        "gps_week": Key(int, -1, -1, 10000, "GPS week of files that carry none (KF-GINS text); -1 = unknown"),
        "imu_format": _c("auto", "kfgins", "csv", "parquet", "ubx", "gyroview"),
        "gnss_format": _c("auto", "kfgins", "csv", "parquet", "ubx", "nmea"),
        "imu_rate_hz": Key(float, 200.0, 1.0, 10000.0, "Hz"),
        "start_s": Key(float, 0.0, 0.0, 604800.0, "s of week; 0 = the start of the data"),
        "end_s": Key(float, -1.0, -1.0, 604800.0, "s of week; -1 = the end of the data"),
        "output": Key(str, ""),
        # a recorded drive read whole by a preset (landnav.io.drives): its folder or file
        "format": _c("", "nsr", "comma2k19", "wid"),
        "drive": Key(str, ""),
        # rates no land vehicle reaches: a short run of such samples is a glitch, repaired and reported
        "spike_gyro_deg_s": Key(float, 300.0, 1.0, 1e5, "deg/s"),
        "spike_accel_m_s2": Key(float, 100.0, 1.0, 1e5, "m/s^2"),
        "spike_max_samples": Key(int, 5, 0, 1000, "samples; a longer run is an error"),
    },
    # defaults of the drive presets for what a logger leaves out
    "drive": {
        "gnss_std_ned_m": _v([1.5, 1.5, 3.0], 1e-4, 1e4, "m; fixes without a std, placeholder columns"),
        "gnss_speed_std_m_s": Key(float, 0.3, 1e-4, 100.0, "m/s"),
        "gnss_vertical_speed_std_m_s": Key(float, 1.0, 1e-4, 100.0, "m/s; phones give no vertical speed"),
        "gnss_uere_m": Key(float, 1.0, 0.01, 1000.0, "m; position std = HDOP x this (vertical 1.5x) where no GST gives one"),
    },
    "init": {
        "mode": Key(str, "auto"),
        "position_deg_deg_m": _v(None, -1000.0, 20000.0, "deg, deg, m"),
        "velocity_ned_m_s": _v([0.0, 0.0, 0.0], -200.0, 200.0, "m/s"),
        "attitude_rpy_deg": _v(None, -360.0, 360.0, "deg"),
        "gyro_bias_deg_h": _v([0.0] * 3, -1e5, 1e5, "deg/h"),
        "accel_bias_mgal": _v([0.0] * 3, -1e6, 1e6, "mGal"),
        "gyro_scale_ppm": _v([0.0] * 3, -1e5, 1e5, "ppm"),
        "accel_scale_ppm": _v([0.0] * 3, -1e5, 1e5, "ppm"),
        "position_std_ned_m": _v([1.0, 1.0, 2.0], 1e-6, 1e4, "m"),
        "velocity_std_ned_m_s": _v([0.1, 0.1, 0.1], 1e-6, 100.0, "m/s"),
        "attitude_std_rpy_deg": _v([1.0, 1.0, 5.0], 1e-6, 45.0, "deg"),
        "gyro_bias_std_deg_h": _v(None, 0.0, 1e5, "deg/h"),
        "accel_bias_std_mgal": _v(None, 0.0, 1e6, "mGal"),
        "gyro_scale_std_ppm": _v(None, 0.0, 1e5, "ppm"),
        "accel_scale_std_ppm": _v(None, 0.0, 1e5, "ppm"),
        "auto_speed_m_s": Key(float, 5.0, 0.5, 100.0, "m/s; heading_from = \"course\" waits for this speed"),
        "heading_from": _c("track", "course"),
        "track_min_m": Key(float, 1.0, 0.01, 1000.0, "m; the shortest chord of the GNSS track for the heading"),
    },
    "imu_noise": {
        "arw_deg_sqrt_h": Key(AXES, None, 1e-6, 100.0, "deg/sqrt(h)", True),
        "vrw_m_s_sqrt_h": Key(AXES, None, 1e-6, 10.0, "m/s/sqrt(h)", True),
        "gyro_bias_std_deg_h": Key(AXES, None, 0.0, 1e5, "deg/h", True),
        "accel_bias_std_mgal": Key(AXES, None, 0.0, 1e6, "mGal", True),
        "gyro_scale_std_ppm": Key(AXES, None, 0.0, 1e5, "ppm", True),
        "accel_scale_std_ppm": Key(AXES, None, 0.0, 1e5, "ppm", True),
        "corr_time_h": Key(float, 1.0, 1e-4, 1000.0, "h"),
    },
    "gnss": {
        "lever_arm_frd_m": _v([0.0, 0.0, 0.0], -50.0, 50.0, "m"),
        "use_velocity": Key(bool, True),
        # the fixes' errors are correlated over this long (processing/gnss_noise.py); 0: white
        "error_correlation_s": Key(float, 0.0, 0.0, 3600.0, "s"),
        # "tight": each satellite's pseudorange and Doppler in the filter (input.gnss raw GNSS)
        "coupling": _c("loose", "tight"),
        # tight: a range bias state per satellite for the atmosphere the models miss, which
        # stays over a satellite's pass (engine tight.rs); false: it is taken as white
        "satellite_biases": Key(bool, False),
        "satellite_bias_corr_time_s": Key(float, 1800.0, 1.0, 1e6, "s; the biases' Gauss-Markov correlation time"),
        # tight: the code's errors (multipath) correlated over this long: each pseudorange's
        # (white) variance widened by it over the epoch interval (engine tight.rs); 0: white.
        # 15 s: the simulator's multipath time, chosen over white on its orchard drive
        "code_correlation_s": Key(float, 15.0, 0.0, 3600.0, "s"),
    },
    # the tightly coupled filter's receiver clock (Brown and Hwang's two-state model; the
    # defaults are a TCXO's h0 = 2e-19, h-2 = 2e-20 times c^2)
    "clock": {
        "bias_psd_m2_s": Key(float, 2e-19 / 2 * 299792458.0 ** 2, 0.0, 1e8, "m^2/s"),
        "drift_psd_m2_s3": Key(float, 2 * math.pi ** 2 * 2e-20 * 299792458.0 ** 2, 0.0, 1e8, "m^2/s^3"),
        "isb_psd_m2_s": Key(float, 1e-4, 0.0, 1e4, "m^2/s; the inter-system biases' random walk"),
        "init_std_m": Key(float, 100.0, 1e-3, 1e7, "m; a clock state set from its first satellites"),
        "drift_init_std_m_s": Key(float, 10.0, 1e-4, 1e5, "m/s"),
        "reset_m": Key(float, 1e4, 1.0, 1e9, "m; all pseudoranges this far off: the receiver stepped its clock"),
    },
    "vehicle": {
        "mounting_rpy_deg": Key(VEC3, [0.0, 0.0, 0.0], -180.0, 180.0, "deg, or \"auto\": estimated (processing/mounting.py)",
                                choices=("auto",)),
        "reference_point_frd_m": _v([0.0, 0.0, 0.0], -50.0, 50.0, "m"),
        # how well a given mounting is known: its pitch and yaw std are carried into the
        # solution's std (processing/consider.py); "auto" uses its estimate's std instead
        "mounting_std_deg": _v([0.0, 0.0, 0.0], 0.0, 90.0, "deg"),
    },
    "nhc": {"enabled": Key(bool, True), "std_m_s": Key(float, 0.1, 1e-4, 10.0, "m/s"),
            "vertical_std_m_s": Key(float, None, 1e-4, 1e4, "m/s; default std_m_s")},
    "zupt": {
        "enabled": Key(bool, True),
        "std_m_s": Key(float, 0.01, 1e-5, 1.0, "m/s"),
        "zaru_std_deg_s": Key(float, 0.01, 1e-6, 10.0, "deg/s"),
        "window_s": Key(float, 1.0, 0.05, 60.0, "s"),
        "delay_s": Key(float, 1.0, 0.0, 60.0, "s"),
        "accel_std_max_m_s2": Key(float, 0.15, 1e-4, 10.0, "m/s^2"),
        "gyro_max_deg_s": Key(float, 0.5, 1e-4, 50.0, "deg/s"),
        "gnss_speed_max_m_s": Key(float, 0.3, 1e-3, 10.0, "m/s"),
        "speed_max_m_s": Key(float, 0.5, 1e-3, 10.0, "m/s"),
    },
    # a unit with an inclinometer and one yaw gyro (the RGA300CA): see landnav.processing.reduced_set
    "inclinometer": {
        "std_deg": Key(float, 0.2, 1e-4, 10.0, "deg"),
        "moving_std_deg": Key(float, 0.0, 0.0, 90.0, "deg; 0: used at standstill only"),
        "settle_s": Key(float, 4.0, 0.0, 600.0, "s after a stop"),
        "zupt_speed_max_m_s": Key(float, 2.0, 1e-3, 10.0, "m/s; replaces zupt.speed_max_m_s"),
        "tilt_rate_noise_deg_sqrt_h": Key(float, 10.0, 0.0, 1e4, "deg/sqrt(h)"),
        "unsensed_gyro_bias_std_deg_h": Key(float, 20.0, 0.0, 1e5, "deg/h"),
        "unsensed_zaru_std_deg_h": Key(float, 1.0, 1e-3, 1e5, "deg/h"),
        "estimate_mounting": Key(bool, True),
    },
    # generic CSV / Parquet files: which column is what (docs/configuration.md: the complete example)
    # imu_columns.axes: where each of the sensor's axes points on the vehicle, for every format
    # that has sensor axes (CSV, Parquet, UBX ESF, a phone, a WID trial; KF-GINS text is
    # forward-right-down by definition); vehicle.mounting_rpy_deg is the small rotation left
    "imu_columns": TIME_KEYS | {
        "gyro": Key(STR3, None), "gyro_unit": _c("rad/s", "deg/s", "rad", "deg"),
        "accel": Key(STR3, None), "accel_unit": _c("m/s^2", "g", "mg", "m/s"),
        "axes": Key(str, "forward,right,down"),
    },
    "gnss_columns": TIME_KEYS | {
        "lat": Key(str, ""), "lon": Key(str, ""), "height": Key(str, ""), "latlon_unit": _c("deg", "rad"),
        "std": Key(STR3, None), "horizontal_std": Key(str, ""), "vertical_std": Key(str, ""),
        "std_unit": _c("m", "mm"), "velocity": Key(STR3, None), "velocity_std": Key(STR3, None),
    },
    "ubx": {
        "sensor_time_offset_s": Key(float, 0.0, -1e9, 1e9, "s; GPS time of week = ESF time tag + this"),
        "min_fix_type": Key(int, 2, 1, 5, "NAV-PVT or NAV-SOL fix type: 2 = 2-D (no height), 3 = 3-D"),
        "wheel_tick_m": Key(float, 0.0, 0.0, 10.0, "m per tick; 0: ticks unused"),
        "esf_raw_tick_s": Key(float, 0.0, 0.0, 1.0, "s per ESF-RAW time-tag tick; 0: ESF-RAW unused"),
    },
    "nmea": {
        "date": Key(str, "", unit="YYYY-MM-DD: the UTC date of a log without RMC or ZDA dates"),
        "segments": _c("longest", "all"),
    },
    # how a Gyroview log (the RGA300CA's roll/pitch outputs, yaw gyro, accelerometers) is run,
    # and when a long drive is streamed (processing/stream.py)
    "processing": {
        "mechanization": _c("full", "thesis"),
        "thesis_denoiser": _c("lowpass", "wavelet", "none"),
        "thesis_gain_m_s2": Key(float, 9.8071, 9.0, 10.5, "m/s^2"),
        "stream": _c("auto", "on", "off"),
        "stream_above_mb": Key(float, 256.0, 0.0, 1e7, "MB of KF-GINS IMU text (about 2.5 h at 200 Hz) above which auto streams"),
        "stream_chunk_s": Key(float, 600.0, 60.0, 86400.0, "s of IMU data per chunk"),
        "stream_memory_mb": Key(float, 64.0, 0.0, 1e7, "MB of smoother records kept in memory; beyond, all go to a scratch file"),
    },
    "time": {"leap_seconds": Key(int, -1, -1, 100, "s, GPS - UTC; -1 = by the data's date (IERS table: 18 since 2017-01-01)"),
             # fixes stamped late against the IMU clock (a phone's delivery stamps): see processing/timing.py
             "gnss_lag_s": Key(float, 0.0, -5.0, 5.0, "s; the fixes are this late: moved earlier by it"),
             # how well a configured gnss_lag_s is known (a unit's lag measured on its other drives,
             # the fallback where this drive's estimate fails): carried into the std (processing/consider.py)
             "gnss_lag_std_s": Key(float, 0.0, 0.0, 5.0, "s; 0: the configured lag is exact"),
             "estimate_gnss_lag": Key(bool, False)},
    "export": {
        "formats": Key(str, "", unit="comma-separated: geojson, kml, gpx, parquet, csv"),
        "solution": _c("smoothed", "forward"),
        "report": Key(bool, False),
    },
    # the solution's output times: the covariance epochs (0) or every IMU record at that rate
    "output": {"rate_hz": Key(float, 0.0, 0.0, 10000.0, "Hz; 0 = the covariance epochs; the IMU rate or a divisor of it"),
               # the stds and IMU errors too (4 more files at the rate, 3.5x the bytes of the two nav files)
               "states_at_rate": Key(bool, False)},
    "odometer": {"scale_factor": Key(float, 0.0, -0.5, 0.5, "ratio"), "std_m_s": Key(float, 0.1, 1e-4, 10.0, "m/s")},
    "filter": {
        "covariance_rate_hz": Key(float, 5.0, 0.1, 1000.0, "Hz"),
        # the vehicle constraints (NHC, ZUPT, ZARU) count as one independent measurement per
        # this interval, whatever the covariance rate (Config.settings)
        "constraint_interval_s": Key(float, 0.2, 1e-3, 60.0, "s"),
        "gate_probability": Key(float, 0.9999, 0.5, 1.0, "probability; 1 disables gating"),
        "divergence_sigma": Key(float, 100.0, 3.0, 1e6, "sigma"),
        "divergence_s": Key(float, 10.0, 0.1, 1e5, "s"),
        "gnss_reject_limit": Key(int, 5, 0, 1000, "fixes in a row; 0 = never force"),
        "check_covariance": Key(bool, False),
    },
}

# KF-GINS YAML keys -> (section, key, factor to landnav's key units)
KFGINS_KEYS: dict[str, tuple[str, str]] = {
    "imupath": ("input", "imu"), "gnsspath": ("input", "gnss"), "outputpath": ("input", "output"),
    "imudatarate": ("input", "imu_rate_hz"), "starttime": ("input", "start_s"), "endtime": ("input", "end_s"),
    "initpos": ("init", "position_deg_deg_m"), "initvel": ("init", "velocity_ned_m_s"),
    "initatt": ("init", "attitude_rpy_deg"), "initgyrbias": ("init", "gyro_bias_deg_h"),
    "initaccbias": ("init", "accel_bias_mgal"), "initgyrscale": ("init", "gyro_scale_ppm"),
    "initaccscale": ("init", "accel_scale_ppm"), "initposstd": ("init", "position_std_ned_m"),
    "initvelstd": ("init", "velocity_std_ned_m_s"), "initattstd": ("init", "attitude_std_rpy_deg"),
    "initbgstd": ("init", "gyro_bias_std_deg_h"), "initbastd": ("init", "accel_bias_std_mgal"),
    "initsgstd": ("init", "gyro_scale_std_ppm"), "initsastd": ("init", "accel_scale_std_ppm"),
    "antlever": ("gnss", "lever_arm_frd_m"),
}
KFGINS_NOISE = {"arw": "arw_deg_sqrt_h", "vrw": "vrw_m_s_sqrt_h", "gbstd": "gyro_bias_std_deg_h",
                "abstd": "accel_bias_std_mgal", "gsstd": "gyro_scale_std_ppm", "asstd": "accel_scale_std_ppm",
                "corrtime": "corr_time_h"}
KFGINS_REQUIRED = ("imudatarate", "initpos", "initvel", "initatt", "initposstd", "initvelstd", "initattstd",
                   "imunoise", "antlever")


# keys that have moved: read from their old place with a warning (a file giving both is an error)
# old place -> (new place, why): an old key is taken with a warning
MOVED = {("ubx", "axes"): ("imu_columns", "axes", "one key for the sensor's axes in every format"),
         ("nmea", "uere_m"): ("drive", "gnss_uere_m", "the GNSS noise model's keys are in [drive]")}
