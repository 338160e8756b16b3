"""landnav.sim: a truth simulator independent of the mechanization it tests.

``simulate(scenario, grade, seed)`` builds a drive from segments on the WGS84 ellipsoid, computes
the exact IMU increments of ideal sensors, corrupts them with a grade's error models and makes
GNSS antenna fixes; ``write(sim, out_dir)`` saves them in the KF-GINS text formats:

- ``imu.txt`` (increments), ``gnss.txt`` (fixes), ``truth.nav`` (the IMU's true state at every
  IMU epoch), ``imu_err_truth.txt`` (the true IMU errors at 1 Hz, in the imu_err format) and
  ``scenario.json`` (everything needed to reproduce the run, and the drawn sensor errors).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from landnav.io import write_gnss, write_imu, write_imu_errors, write_nav
from landnav.types import GnssPositions, ImuErrors, ImuIncrements, Trajectory
from landnav.units import DEG
from landnav.sim.gnss import simulate_gnss
from landnav.sim.motion import Profile, Segment
from landnav.sim.scenarios import SCENARIOS
from landnav.sim.sensors import GRADES, Grade, SensorRealisation, apply_errors, grade as get_grade
from landnav.sim.truth import true_increments, true_trajectory

__all__ = ["simulate", "with_raw_gnss", "write_raw_gnss", "scenario_span_s", "static_imu", "write", "Simulation", "GRADES", "SCENARIOS", "Grade", "Profile", "Segment"]

DEFAULT_START = (45.0, 10.0, 100.0)   # lat (deg), lon (deg), ellipsoidal height (m)
DEFAULT_WEEK = 2345
DEFAULT_SOW0 = 345600.0               # Thursday 00:00 of the GNSS week


@dataclass
class Simulation:
    imu: ImuIncrements
    gnss: GnssPositions
    truth: Trajectory
    imu_errors: ImuErrors
    sensors: SensorRealisation
    info: dict = field(default_factory=dict)


def scenario_span_s(scenario: str, rate_hz: float = 200.0) -> float:
    """The length of a named scenario's drive (s), as simulate lays it out at ``rate_hz``
    (each segment a whole number of IMU intervals), without simulating it."""
    if scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario {scenario!r}; choose one of {', '.join(SCENARIOS)}")
    return Profile(SCENARIOS[scenario](), 1.0 / rate_hz).total_s


def simulate(scenario: str | Sequence[Segment] = "city", grade: str | Grade = "rga300ca", seed: int = 1, *,
             rate_hz: float = 200.0, gnss_rate_hz: float = 1.0,
             gnss_std_ned_m: Sequence[float] = (0.5, 0.5, 1.0), lever_arm_b_m: Sequence[float] = (0.0, 0.0, -1.0),
             outages_s: Sequence[tuple[float, float]] = (), n_outliers: int = 0,
             outlier_m: tuple[float, float] = (5.0, 50.0), start: Sequence[float] = DEFAULT_START,
             heading_deg: float = 30.0, week: int = DEFAULT_WEEK, sow0: float = DEFAULT_SOW0,
             duration_s: float | None = None, progress: Callable[[int], None] | None = None) -> Simulation:
    """Simulate a drive. Times are GNSS seconds of week from ``sow0``; ``outages_s`` are windows
    in seconds from the start; ``duration_s`` sets the length of the ``static`` and ``long``
    scenarios."""
    if isinstance(scenario, str):
        if scenario not in SCENARIOS:
            raise ValueError(f"unknown scenario {scenario!r}; choose one of {', '.join(SCENARIOS)}")
        sized = scenario in ("static", "long") and duration_s
        segs = SCENARIOS[scenario](duration_s) if sized else SCENARIOS[scenario]()
        name = scenario
    else:
        segs, name = list(scenario), "custom"
    g = get_grade(grade) if isinstance(grade, str) else grade
    ratio = rate_hz / gnss_rate_hz
    if abs(ratio - round(ratio)) > 1e-9:
        raise ValueError(f"the IMU rate {rate_hz} Hz must be a whole multiple of the GNSS rate {gnss_rate_hz} Hz")
    dt = 1.0 / rate_hz
    profile = Profile(segs, dt, heading_deg)
    lat0, lon0, h0 = start[0] * DEG, start[1] * DEG, float(start[2])
    t_rel, lat, lon, h, v_n, rpy = true_trajectory(profile, lat0, lon0, h0)
    dtheta_true, dv_true = true_increments(profile, t_rel, lat, h, progress)
    rng = np.random.default_rng(seed)
    dts = np.diff(t_rel)
    dtheta, dv, real = apply_errors(g, dtheta_true, dv_true, dts, rng)

    t = sow0 + t_rel
    truth = Trajectory(t, lat, lon, h, v_n, rpy, week=week, source="simulator truth")
    imu = ImuIncrements(t[1:], dtheta, dv, source="simulator", first_dt_s=dt)
    step = int(round(ratio))
    idx = np.arange(0, len(t), step)
    keep, glat, glon, gh, outliers = simulate_gnss(
        t_rel[idx], lat[idx], lon[idx], h[idx], rpy[idx], lever_b=lever_arm_b_m, std_ned_m=gnss_std_ned_m,
        outages=outages_s, n_outliers=n_outliers, outlier_m=outlier_m, rng=rng)
    std = np.tile(np.asarray(gnss_std_ned_m, dtype=float), (int(keep.sum()), 1))
    gnss = GnssPositions(t[idx][keep], glat[keep], glon[keep], gh[keep], std, source="simulator")

    every = max(1, int(round(rate_hz)))   # true IMU errors at 1 Hz
    sel = np.arange(0, len(dts), every)
    ones = np.ones((len(sel), 1))
    imu_errors = ImuErrors(t[1:][sel], real.gyro_bias_rad_s + real.gyro_bias_gm_rad_s[sel],
                           real.accel_bias_m_s2 + real.accel_bias_gm_m_s2[sel],
                           real.gyro_scale * ones, real.accel_scale * ones, source="simulator")
    info = {
        "scenario": name, "grade": g.as_dict(), "seed": seed, "imu_rate_hz": rate_hz,
        "gnss_rate_hz": gnss_rate_hz, "gnss_std_ned_m": list(gnss_std_ned_m),
        "lever_arm_b_m": list(lever_arm_b_m), "outages_s": [list(o) for o in outages_s],
        "outliers": outliers, "start_deg_m": list(start), "heading_deg": heading_deg,
        "week": week, "sow0": sow0, "duration_s": profile.total_s,
        "distance_m": float(np.sum(np.linalg.norm(0.5 * (v_n[1:] + v_n[:-1]), axis=1) * dts)),
        "sensor_errors": real.summary(), "segments": profile.describe(),
    }
    return Simulation(imu, gnss, truth, imu_errors, real, info)


def with_raw_gnss(res: Simulation, systems: str = "GEC", scenes: Sequence = (), seed: int = 1, errors=None,
                  carrier: bool = False):
    """The drive's raw GNSS (``sim.raw_gnss``, with ``errors``, a ``RawErrors``, or its defaults;
    with the carrier phase where ``carrier``)
    from a generated Walker constellation, and the drive with its receiver fixes left out where
    fewer than four satellites were received (a receiver gives no fix there). Returns
    (simulation, RawSimulation, Ephemerides)."""
    from landnav.sim.constellation import walker
    from landnav.sim.raw_gnss import RawErrors, satellites_seen, simulate_raw
    t0 = res.truth.week * 604800.0 + res.truth.time_s[0]
    eph = walker(systems, t0, t0 + res.truth.time_s[-1] - res.truth.time_s[0], np.random.default_rng(seed + 7919))
    raw = simulate_raw(res.truth, eph, seed=seed, lever_b=tuple(res.info["lever_arm_b_m"]), scenes=list(scenes),
                       systems=systems, rate_hz=res.info["gnss_rate_hz"], errors=errors or RawErrors(), carrier=carrier)
    seen = satellites_seen(raw)
    fix_t = res.truth.week * 604800.0 + res.gnss.time_s
    n_at = np.interp(fix_t, raw.epoch_gps_s, seen, left=0, right=0)
    keep = n_at >= 4
    g = res.gnss
    gnss = GnssPositions(g.time_s[keep], g.lat_rad[keep], g.lon_rad[keep], g.height_m[keep], g.std_ned_m[keep],
                         source=g.source)
    info = dict(res.info) | {"raw_gnss": raw.info | {"fixes_without_four_satellites": int((~keep).sum()),
                                                       "satellites_per_epoch_median": float(np.median(seen))}}
    return Simulation(res.imu, gnss, res.truth, res.imu_errors, res.sensors, info), raw, eph


def write_raw_gnss(raw, eph, out_dir: str | Path) -> dict[str, Path]:
    """``obs.rnx`` and ``nav.rnx`` (RINEX 3.04), ``raw.ubx`` (the same as a u-blox receiver's
    RXM-RAWX and RXM-SFRBX: GPS ephemerides only) and ``raw_truth.csv`` (per epoch: true GPS
    seconds since 1980-01-06, the antenna's ECEF position and velocity, the receiver clock in m
    and its drift in m/s, satellites received)."""
    from landnav.io.rinex_write import write_rinex_nav, write_rinex_obs
    from landnav.sim.raw_gnss import KLOBUCHAR, satellites_seen
    out = Path(out_dir)
    from landnav.io.ubx_raw import write_ubx_raw
    paths = {"observations": out / "obs.rnx", "navigation": out / "nav.rnx", "raw_ubx": out / "raw.ubx",
             "raw_truth": out / "raw_truth.csv"}
    write_rinex_obs(paths["observations"], raw.observations, "landnav simulate")
    write_ubx_raw(paths["raw_ubx"], raw.observations, eph, KLOBUCHAR, 18)
    write_rinex_nav(paths["navigation"], eph, {"GPS": KLOBUCHAR}, 18, "landnav simulate")
    rows = np.column_stack([raw.epoch_gps_s, raw.antenna_ecef_m, raw.antenna_velocity_ecef_m_s, raw.clock_m,
                            raw.drift_m_s, satellites_seen(raw)])
    np.savetxt(paths["raw_truth"], rows, delimiter=",", fmt=["%.6f"] + ["%.4f"] * 3 + ["%.5f"] * 3 + ["%.4f", "%.5f", "%d"],
               header="gps_s,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,clock_m,drift_m_s,satellites", comments="")
    return paths


def static_imu(grade: str | Grade, duration_s: float, seed: int = 1, *, rate_hz: float = 200.0,
               lat_deg: float = 45.0, height_m: float = 100.0, rpy_deg: Sequence[float] = (0.0, 0.0, 0.0),
               sow0: float = DEFAULT_SOW0) -> tuple[ImuIncrements, SensorRealisation]:
    """A parked unit's log, fast for many hours: at rest the true increments are constant
    (Earth rate and the reaction to gravity in the body frame), so no trajectory is integrated."""
    from landnav.sim import earth
    g = get_grade(grade) if isinstance(grade, str) else grade
    n = int(round(duration_s * rate_hz))
    dt = 1.0 / rate_hz
    lat = lat_deg * DEG
    c_bn = earth.dcm_from_euler(*(np.radians(np.asarray(rpy_deg, float)))).T
    w_b = c_bn @ earth.omega_ie_n(lat)
    f_b = c_bn @ np.array([0.0, 0.0, -float(earth.gravity(lat, height_m))])
    dts = np.full(n, dt)
    dtheta, dv, real = apply_errors(g, np.tile(w_b * dt, (n, 1)), np.tile(f_b * dt, (n, 1)), dts,
                                    np.random.default_rng(seed))
    t = sow0 + dt * np.arange(1, n + 1)
    return ImuIncrements(t, dtheta, dv, source=f"simulated static {g.name}", first_dt_s=dt), real


def write(sim: Simulation, out_dir: str | Path) -> dict[str, Path]:
    """Write the simulation's files into ``out_dir`` (created if needed)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {k: out / v for k, v in (("imu", "imu.txt"), ("gnss", "gnss.txt"), ("truth", "truth.nav"),
                                     ("imu_errors", "imu_err_truth.txt"), ("scenario", "scenario.json"))}
    write_imu(paths["imu"], sim.imu)
    write_gnss(paths["gnss"], sim.gnss)
    write_nav(paths["truth"], sim.truth)
    write_imu_errors(paths["imu_errors"], sim.imu_errors)
    paths["scenario"].write_text(json.dumps(sim.info, indent=1, default=_json_default) + "\n")
    return paths


def _json_default(o):
    if isinstance(o, float) and math.isinf(o):
        return None
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(f"cannot serialise {type(o)}")


def write_receiver_logs(res, out: str | Path, formats: str) -> dict[str, Path]:
    """The drive as receiver logs too: ``ubx`` (drive.ubx: NAV-PVT + ESF-MEAS), ``nmea``
    (gnss.nmea: RMC, GGA, GST) and/or ``csv`` (imu.csv: Unix time, gyro in deg/s and
    accelerometer in g on a sensor whose axes point forward, left, up), comma-separated."""
    from landnav.errors import InputError
    out = Path(out)
    paths: dict[str, Path] = {}
    for fmt in [f.strip() for f in formats.split(",") if f.strip()]:
        if fmt == "ubx":
            from landnav.io.ubx import write_ubx
            paths["ubx"] = out / "drive.ubx"
            write_ubx(paths["ubx"], res.gnss, res.info["week"], res.imu)
        elif fmt == "nmea":
            from landnav.io.dgps import write_nmea
            paths["nmea"] = out / "gnss.nmea"
            write_nmea(paths["nmea"], res.gnss, res.info["week"])
        elif fmt == "csv":
            paths["csv"] = out / "imu.csv"
            _write_imu_csv(paths["csv"], res.imu, res.info["week"])
        else:
            raise InputError(f"--also {fmt!r}: ubx, nmea or csv")
    return paths


def _write_imu_csv(path: Path, imu: ImuIncrements, week: int) -> None:
    """The IMU as a logger's CSV: a header of names, Unix time (s), rates in deg/s and specific
    force in g, on a sensor mounted forward, left, up (imu_columns.axes = "forward,left,up")."""
    from landnav.gpstime import GPS_EPOCH_UNIX_S, WEEK_S, leap_seconds
    from landnav.units import G0_M_S2
    t = imu.time_s[1:]
    dt = np.diff(imu.time_s)[:, None]
    flu = np.array([1.0, -1.0, -1.0])          # forward-right-down to forward-left-up
    w = imu.dtheta_b[1:] / dt * flu / DEG
    f = imu.dv_b[1:] / dt * flu / G0_M_S2
    unix = GPS_EPOCH_UNIX_S + week * WEEK_S + t - leap_seconds(-1, week)
    rows = np.column_stack([unix, w, f])
    np.savetxt(path, rows, delimiter=",", fmt=["%.6f"] + ["%.9g"] * 6, comments="",
               header="time_unix_s,gyro_x_dps,gyro_y_dps,gyro_z_dps,acc_x_g,acc_y_g,acc_z_g")
