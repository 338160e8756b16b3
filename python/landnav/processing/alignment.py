"""The automatic initial alignment: roll and pitch from a standstill, heading from the GNSS
course, position and velocity from GNSS."""

from __future__ import annotations

import math

import numpy as np

from landnav import _core
from landnav.errors import InputError
from landnav.processing.standstill import gnss_speed
from landnav.types import GnssPositions, ImuIncrements, NavState
from landnav.units import DEG


def auto_align(imu: ImuIncrements, gnss: GnssPositions, stationary: np.ndarray, speed_min: float,
               lever_b: np.ndarray, mounting_yaw_rad: float) -> tuple[NavState, np.ndarray]:
    """Initial state from the data: roll and pitch from the mean specific force of the first
    standstill (levelling), heading from the GNSS course at the first fix faster than
    ``speed_min`` (a MEMS gyro cannot find north), position and velocity from GNSS there.

    Returns the state at the IMU record nearest that fix and the attitude std (rad) it
    justifies.
    """
    speed, course = gnss_speed(gnss)
    fast = np.flatnonzero(speed > speed_min)
    if not len(fast):
        raise InputError(f"automatic initialisation: GNSS speed never exceeds {speed_min:g} m/s, so the heading "
                         "cannot be found; give init.mode = \"config\" with the attitude", source=gnss.source)
    g = int(fast[0])
    k = int(np.argmin(np.abs(imu.time_s - gnss.time_s[g])))
    # levelling on the first standstill of at least one second before the start
    still = np.flatnonzero(stationary[:k])
    if len(still) >= 1.0 / np.median(imu.dt_s):
        first = still[: np.argmax(np.diff(np.r_[still, still[-1] + 2]) > 1) + 1]
        f = imu.dv_b[first].sum(axis=0) / imu.dt_s[first].sum()
        roll, pitch = math.atan2(-f[1], -f[2]), math.atan2(f[0], math.hypot(f[1], f[2]))
        att_std = np.array([0.5, 0.5, 0.0]) * DEG
    else:
        roll, pitch = 0.0, 0.0
        att_std = np.array([3.0, 3.0, 0.0]) * DEG
    yaw = course[g] - mounting_yaw_rad
    # the course is noisy in proportion to GNSS noise over speed
    sig_h = float(np.hypot(*gnss.std_ned_m[g, :2]))
    att_std[2] = max(1.0 * DEG, math.atan2(2.0 * sig_h, speed[g]))
    c_nb = _core.dcm_from_euler(np.array([[roll, pitch, yaw]])).reshape(3, 3)
    l_n = c_nb @ lever_b
    rm, rn = (float(x[0]) for x in _core.radii(np.array([gnss.lat_rad[g]])))
    lat = gnss.lat_rad[g] - l_n[0] / (rm + gnss.height_m[g])
    lon = gnss.lon_rad[g] - l_n[1] / ((rn + gnss.height_m[g]) * math.cos(lat))
    h = gnss.height_m[g] + l_n[2]
    v = np.array([speed[g] * math.cos(course[g]), speed[g] * math.sin(course[g]), 0.0])
    if gnss.v_n is not None:
        v = gnss.v_n[g].copy()
    yaw = (yaw + math.pi) % (2 * math.pi) - math.pi
    return NavState(float(imu.time_s[k]), float(lat), float(lon), float(h), v, np.array([roll, pitch, yaw]),
                    source="automatic initialisation"), att_std
