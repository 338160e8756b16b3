"""A comma2k19 segment (``input.format = "comma2k19"``): its folder as the dataset ships it
(``processed_log/IMU``, ``processed_log/GNSS``, ``processed_log/CAN``, ``global_pose``: numpy
arrays ``t`` and ``value`` without an extension) or a folder of their CSV copies
(``accelerometer.csv``, ``gyro.csv``, ``gnss_ublox.csv``, ``can_speed.csv``, ``pose.csv``).

- One boot clock for every stream. GPS time is boot time plus the constant offset of the camera
  pose's GPS times (``frame_gps_times - frame_times``); without the pose, the u-blox fixes'
  UTC times less their boot stamps, which carry their 0.2 s of delivery latency (warned).
- A fix is placed at its own UTC time (``utc_ms``), not at its arrival stamp.
- The IMU is forward-right-down already (the camera device frame); accelerometer and gyro share
  their instants. The live fixes carry no std (NaN: the noise model gives them ``drive.gnss_std_ned_m``), and
  their speed and bearing give a horizontal velocity with ``drive.gnss_speed_std_m_s``.
- The CAN speed (the mean of the four wheel speeds) is the odometer.
- :func:`read_pose` gives the camera pose as a reference trajectory (its own lever arm and
  mounting: the IMU is not at the camera, and its axes are 3.8 deg off the direction of travel).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from landnav.errors import InputError, warn_data
from landnav.gpstime import GPS_EPOCH_UNIX_S, WEEK_S, leap_seconds
from landnav.io.recorded import drop_held, no_std, positions
from landnav.io.formats import RunInputs
from landnav.trajectory import Trajectory
from landnav.types import ImuIncrements, Odometer

NPY = {"accel": "processed_log/IMU/accelerometer", "gyro": "processed_log/IMU/gyro",
       "gnss": "processed_log/GNSS/live_gnss_ublox", "can": "processed_log/CAN/speed"}
CSV = {"accel": "accelerometer.csv", "gyro": "gyro.csv", "gnss": "gnss_ublox.csv", "can": "can_speed.csv"}


def _segment(path: Path) -> tuple[Path, str]:
    """The folder holding the segment and its layout ("npy" or "csv")."""
    for root in (path, *sorted(path.glob("*/*")), path / "csv"):
        if (root / NPY["accel"] / "t").exists():
            return root, "npy"
        if (root / CSV["accel"]).exists():
            return root, "csv"
    raise InputError("not a comma2k19 segment: no processed_log/IMU/accelerometer/t (or accelerometer.csv) here",
                     source=path)


def _series(root: Path, layout: str, kind: str) -> tuple[np.ndarray, np.ndarray]:
    """(t, value) of one stream; value 2-D."""
    if layout == "npy":
        d = root / NPY[kind] if kind in NPY else root / kind
        try:
            t, v = np.load(d / "t"), np.load(d / "value")
        except (OSError, ValueError) as e:
            raise InputError(f"not a readable numpy array: {e}", source=d) from None
    else:
        p = root / (CSV[kind] if kind in CSV else f"{kind}.csv")
        try:
            a = np.loadtxt(p, delimiter=",", skiprows=1, ndmin=2)
        except (OSError, ValueError) as e:
            raise InputError(f"not a readable CSV table: {e}", source=p) from None
        t, v = a[:, 0], a[:, 1:]
    v = v.reshape(len(v), -1)
    if len(t) != len(v) or not len(t):
        raise InputError(f"{kind}: {len(t)} times and {len(v)} values", source=root)
    if not (np.isfinite(t).all() and np.isfinite(v).all()):
        raise InputError(f"{kind}: a value is not finite (row {int(np.argmax(~np.isfinite(v).all(axis=1)))})", source=root)
    return t, v


def _gnss_columns(layout: str, v: np.ndarray) -> dict[str, np.ndarray]:
    # npy: [lat, lon, speed, utc_ms, altitude, bearing]; csv: lat, lon, height, speed, bearing, utc_ms
    idx = {"lat": 0, "lon": 1, "speed": 2, "utc_ms": 3, "h": 4, "bearing": 5} if layout == "npy" else \
          {"lat": 0, "lon": 1, "h": 2, "speed": 3, "bearing": 4, "utc_ms": 5}
    return {k: v[:, i] for k, i in idx.items()}


def _pose_offset(root: Path, layout: str) -> tuple[float, int] | None:
    """(GPS time of week - boot time, GPS week) from the camera pose, or None without it."""
    try:
        if layout == "npy":
            bt, gps = np.load(root / "global_pose/frame_times"), np.load(root / "global_pose/frame_gps_times")
            week, tow = gps[:, 0], gps[:, 1]
        else:
            a = np.loadtxt(root / "pose.csv", delimiter=",", skiprows=1, ndmin=2)
            bt, week, tow = a[:, 0], a[:, 1], a[:, 2]
    except OSError:
        return None
    d = tow - bt
    if np.ptp(d) > 1e-3:
        raise InputError(f"the pose's GPS time less its boot time varies by {np.ptp(d):.3g} s: not one clock", source=root)
    return float(np.median(d)), int(week[0])


def read_comma2k19(path: Path, cfg) -> RunInputs:
    v = cfg.values
    root, layout = _segment(path)
    notes: dict = {"format": f"comma2k19 ({layout})"}
    ta, acc = _series(root, layout, "accel")
    tg, gyr = _series(root, layout, "gyro")
    if len(ta) != len(tg) or np.abs(ta - tg).max() > 1e-6:
        raise InputError("the accelerometer and gyro times differ (comma2k19 stamps them together)", source=root)
    tf, gv = _series(root, layout, "gnss")
    g = _gnss_columns(layout, gv)
    leap = leap_seconds(v["time"]["leap_seconds"], unix_s=float(g["utc_ms"][0]) / 1e3)
    fix_gps = g["utc_ms"] / 1e3 - GPS_EPOCH_UNIX_S + leap
    link = _pose_offset(root, layout)
    if link is None:
        week = int(fix_gps[0] // WEEK_S)
        off = float(np.median(fix_gps - week * WEEK_S - tf))
        warn_data("no camera pose (global_pose): the fixes link the boot clock to GPS time, and their arrival "
                  "stamps are about 0.2 s late, so the IMU is that early against them", root)
        notes["clock_link"] = {"from": "fixes' utc_ms less arrival", "gps_tow_minus_boot_s": off}
    else:
        off, week = link
        notes["clock_link"] = {"from": "global_pose frame_gps_times - frame_times", "gps_tow_minus_boot_s": off}
    t_fix = fix_gps - week * WEEK_S
    notes["gnss_arrival_latency_s"] = float(np.median(tf + off - t_fix))
    imu = ImuIncrements.from_rates(ta + off, gyr, acc, str(root / (NPY["gyro"] if layout == "npy" else CSV["gyro"])))
    keep = drop_held(t_fix, g["lat"], g["lon"], str(root), notes)
    order_ok = np.diff(t_fix[keep]) > 0
    if not order_ok.all():
        raise InputError("the fixes' UTC times do not increase", source=root)
    crs = np.radians(g["bearing"])
    v_n = np.stack([g["speed"] * np.cos(crs), g["speed"] * np.sin(crs), np.zeros(len(crs))], -1)
    d = v["drive"]
    v_std = np.tile([d["gnss_speed_std_m_s"], d["gnss_speed_std_m_s"], d["gnss_vertical_speed_std_m_s"]], (len(crs), 1))
    std = no_std(len(crs), "the live u-blox fixes carry no std", notes)
    gnss = positions(t_fix[keep], g["lat"][keep], g["lon"][keep], g["h"][keep], std[keep], str(root),
                     v_n[keep], v_std[keep])
    odo = None
    try:
        tc, sp = _series(root, layout, "can")
        odo = Odometer(tc + off, sp[:, 0], str(root / (NPY["can"] if layout == "npy" else CSV["can"])))
    except InputError:
        notes["odometer"] = "no CAN speed"
    return RunInputs(imu, gnss, odo, week, notes)


def read_pose(path: Path) -> Trajectory:
    """The camera pose (20 Hz) as a trajectory on GPS time, attitude that of the camera's
    forward-right-down axes."""
    import pymap3d

    from landnav import _core
    root, layout = _segment(Path(path))
    if layout == "npy":
        gp = root / "global_pose"
        gps, xyz, vel, q = (np.load(gp / n) for n in ("frame_gps_times", "frame_positions", "frame_velocities",
                                                       "frame_orientations"))
    else:
        a = np.loadtxt(root / "pose.csv", delimiter=",", skiprows=1, ndmin=2)
        gps, xyz, vel, q = a[:, 1:3], a[:, 3:6], a[:, 6:9], a[:, 9:13]
    lat, lon, h = pymap3d.ecef2geodetic(xyz[:, 0], xyz[:, 1], xyz[:, 2], deg=False)
    vn, ve, vd = pymap3d.ecef2nedv(vel[:, 0], vel[:, 1], vel[:, 2], lat, lon, deg=False)
    w, x, y, z = q.T
    c_eb = np.stack([np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
                     np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
                     np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1)], -2)
    sl, cl, so, co = np.sin(lat), np.cos(lat), np.sin(lon), np.cos(lon)
    c_en = np.stack([np.stack([-sl * co, -so, -cl * co], -1), np.stack([-sl * so, co, -cl * so], -1),
                     np.stack([cl, np.zeros_like(cl), -sl], -1)], -2)
    c_nb = np.einsum("kji,kjl->kil", c_en, c_eb)
    rpy = _core.euler_from_dcm(np.ascontiguousarray(c_nb.reshape(-1, 9)))
    state = np.column_stack([lat, lon, h, vn, ve, vd, rpy])
    return Trajectory.from_rows(gps[:, 1], state, week=int(gps[0, 0]), source=f"{root} (camera pose)")
