"""Where the vehicle stands still: the standstill detector (specific-force spread, angular
rate and GNSS speed over a window), GNSS speed from the fixes, and the runs of a mask."""

from __future__ import annotations

import numpy as np

from landnav import _core
from landnav.types import GnssPositions, ImuIncrements


def gnss_speed(gnss: GnssPositions, channel: str = "velocity") -> tuple[np.ndarray, np.ndarray]:
    """Horizontal speed and course (rad) from the velocity column when the file has one and
    ``channel`` is "velocity", else from central differences of the positions."""
    if gnss.v_n is not None and channel == "velocity":
        v = gnss.v_n
        return np.hypot(v[:, 0], v[:, 1]), np.arctan2(v[:, 1], v[:, 0])
    if len(gnss) < 2:
        return np.zeros(len(gnss)), np.zeros(len(gnss))
    rm, rn = _core.radii(np.ascontiguousarray(gnss.lat_rad))
    t = gnss.time_s
    vn = np.gradient(gnss.lat_rad, t) * (rm + gnss.height_m)
    ve = np.gradient(np.unwrap(gnss.lon_rad), t) * (rn + gnss.height_m) * np.cos(gnss.lat_rad)
    # a difference across an outage is no speed
    gap = np.diff(t) > 1.5 * np.median(np.diff(t))
    bad = np.zeros(len(t), dtype=bool)
    bad[1:] |= gap
    bad[:-1] |= gap
    speed = np.where(bad, np.nan, np.hypot(vn, ve))
    return speed, np.arctan2(ve, vn)


def detect_stationary(imu: ImuIncrements, gnss: GnssPositions | None, window_s: float, accel_std_max: float,
                      gyro_max_rad_s: float, gnss_speed_max: float, delay_s: float = 1.0) -> np.ndarray:
    """True where the vehicle stands still: over every centred window around the sample no
    specific-force axis varies by more than ``accel_std_max`` and the mean angular rate is small; where GNSS
    fixes exist nearby (within one fix interval), their speed must be small too. The first
    ``delay_s`` of each standstill are left out: the end of a smooth stop is quiet before the
    wheels stop, and a zero-velocity update there pins a wrong velocity with a tiny std."""
    dt = imu.dt_s
    w = max(2, int(round(window_s / np.median(dt))))
    # over every window no specific-force axis spreads by more than accel_std_max (the std of
    # each axis, not of |f|: a steady braking turns f far more than it changes its size) and
    # the mean rate is small; then the erosion: a sample is still only if every window holding
    # it is quiet, which keeps the ZUPT off the last and first moments of motion, when a smooth
    # stop looks quiet already (the Rust core: one pass per axis, no arrays of the drive's size)
    still = _core.still_mask(np.ascontiguousarray(imu.dtheta_b), np.ascontiguousarray(imu.dv_b), dt, w,
                             accel_std_max, gyro_max_rad_s)
    if gnss is not None and len(gnss) > 1:
        # the nearest fix within one fix interval vetoes where it moves (a NaN speed, across
        # an outage, counts as moving); the core walks the IMU and GNSS times together
        speed, _c = gnss_speed(gnss)
        moving = ~(speed < np.maximum(gnss_speed_max, _still_speed_noise(gnss)))
        tol = 1.5 * np.median(np.diff(gnss.time_s))
        still &= ~_core.fix_veto(np.ascontiguousarray(imu.time_s), np.ascontiguousarray(gnss.time_s), moving, tol)
    return drop_run_starts(still, imu.time_s, delay_s)


def _still_speed_noise(gnss: GnssPositions) -> np.ndarray:
    """Per fix, the horizontal speed that a vehicle at rest exceeds with probability 1e-3 by
    GNSS noise alone (Rayleigh): a 0.5 m fix noise makes 1.3 m/s of central-difference speed,
    and a fixed threshold below that would veto every standstill."""
    if gnss.v_n is not None and gnss.v_std_ned is not None:
        sv = np.hypot(gnss.v_std_ned[:, 0], gnss.v_std_ned[:, 1]) / np.sqrt(2)
    else:
        dt = float(np.median(np.diff(gnss.time_s)))
        sv = np.hypot(gnss.std_ned_m[:, 0], gnss.std_ned_m[:, 1]) / np.sqrt(2) / (np.sqrt(2) * dt)
    return sv * np.sqrt(-2 * np.log(1e-3))


def runs_of(mask: np.ndarray) -> list[tuple[int, int]]:
    """The runs of True in ``mask`` as (start, end) sample indices, end exclusive."""
    d = np.diff(np.r_[0, np.asarray(mask).astype(np.int8), 0])
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))


def drop_run_starts(mask: np.ndarray, t: np.ndarray, delay_s: float) -> np.ndarray:
    """``mask`` without the first ``delay_s`` of each run of True."""
    if delay_s <= 0 or not mask.any():
        return mask
    out = mask.copy()
    for a, b in runs_of(mask):
        out[a:min(b, int(np.searchsorted(t, t[a] + delay_s)))] = False
    return out
