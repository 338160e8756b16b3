"""The IMU's mounting on the vehicle from the data (``vehicle.mounting_rpy_deg = "auto"``): a
phone in a holder or an undocumented unit is turned against the car by unknown angles, and
the non-holonomic constraint and the odometer need them (NHC with the mounting wrong pulls the
solution towards a car that slides: worse than no constraint at all).

A coarse estimate from the raw data comes first, so that a unit on its side (a phone at 80 deg
of roll) starts the first pass near its attitude: gravity's direction is the mean specific
force over the drive, and the yaw about it the angle that turns the vehicle's acceleration
along and across its track (the fixes' rate of speed, and speed times rate of course) onto the
specific force in the plane normal to gravity (averaged over a second). A hilly drive biases
this (trial02 of wid-car-dev climbs 33 m: 3 deg of pitch, 12 deg of yaw off), so it only
starts the first pass, which runs without the non-holonomic constraint (GNSS, ZUPT and
odometer as configured); its smoothed solution wherever the vehicle moves faster than
``speed_min_m_s`` gives

- **pitch**: the vertical angle of the velocity seen in the IMU's axes (a car moves along its
  forward axis; a heading error enters as its cosine);
- **roll**: the rotation about the forward axis that takes the mean of gravity over the drive
  to the vehicle's down axis (a car is level on average, within the roads' camber);
- **yaw**: the horizontal direction of that velocity in the IMU's levelled axes. This one rests
  on the first pass's heading: on a drive that neither turns nor changes speed much (a
  minute of straight highway) a MEMS filter's attitude can be degrees off while its std says
  half a degree (the comma2k19 segment: 4-7 deg against its camera pose), and the estimate
  with it.

Each std is the jackknife over 10 s blocks (the estimate again without each block) with the
first pass's median attitude std added; the first and second halves of the drive are given
apart, as a check of stability.

The angles mean what ``vehicle.mounting_rpy_deg`` means: the vehicle frame's roll, pitch and
yaw in the IMU's axes, ``C_bv = Rz(yaw) Ry(pitch) Rx(roll)``.
"""

from __future__ import annotations

import math

import numpy as np

from landnav import _core
from landnav.errors import InputError
from landnav.trajectory import Trajectory
from landnav.types import GnssPositions, ImuIncrements

BLOCK_S = 10.0


def _c_bv(x: np.ndarray, down: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw (rad) of the vehicle axes whose forward is ``x`` and down about ``down`` (b)."""
    x = x / np.linalg.norm(x)
    z = down - x * (down @ x)
    z /= np.linalg.norm(z)
    c_bv = np.stack([x, np.cross(z, x), z], -1)
    return _core.euler_from_dcm(np.ascontiguousarray(c_bv.reshape(1, 9)))[0]


class _Epochs:
    """What the fine estimate needs at each epoch faster than the limit (see the docstring)."""

    def __init__(self, tr: Trajectory, speed_min_m_s: float):
        t = tr.time_s
        rp0 = np.ascontiguousarray(np.c_[tr.rpy_rad[:, :2], np.zeros(len(t))])
        level = _core.dcm_from_euler(rp0).reshape(-1, 3, 3)      # levelled IMU axes from b
        speed = np.hypot(tr.v_n[:, 0], tr.v_n[:, 1])
        keep = speed > speed_min_m_s
        self.t = t[keep]
        # the velocity's horizontal direction in the levelled axes (C_Lb C_bn = Rz(yaw)^T): its
        # course less the yaw
        self.fit = ((tr.v_n[:, 0] + 1j * tr.v_n[:, 1]) * np.exp(-1j * tr.rpy_rad[:, 2]) / np.maximum(speed, 1e-9))[keep]
        self.climb = np.arctan2(-tr.v_n[:, 2], speed)[keep]
        self.level = level[keep]
        self.down_b = level[keep, 2, :]           # the levelled down axis in b: C_bn [0, 0, 1]

    def angles(self, m: np.ndarray | slice = slice(None)) -> np.ndarray:
        gamma = np.angle(self.fit[m].sum())
        c = self.climb[m]
        x_l = np.stack([np.cos(gamma) * np.cos(c), np.sin(gamma) * np.cos(c), -np.sin(c)], -1)
        x_b = np.einsum("kji,kj->ki", self.level[m], x_l).sum(axis=0)
        return _c_bv(x_b, self.down_b[m].sum(axis=0))


def coarse_mounting(imu: ImuIncrements, gnss: GnssPositions, speed_min_m_s: float = 3.0) -> np.ndarray:
    """Roll, pitch, yaw (rad) of the mounting from the raw data (see the module docstring)."""
    from landnav.processing.standstill import gnss_speed
    f_mean = imu.dv_b.sum(axis=0) / imu.dt_s.sum()
    down = -f_mean / np.linalg.norm(f_mean)
    speed, course = gnss_speed(gnss)
    t = gnss.time_s
    ok = np.isfinite(speed) & (np.nan_to_num(speed) > speed_min_m_s) & (t > imu.time_s[0] + 1) & (t < imu.time_s[-1] - 1)
    if ok.sum() < 10:
        raise _too_little_motion(speed_min_m_s, gnss.source)
    sp = np.nan_to_num(speed)
    a_v = np.gradient(sp, t) + 1j * sp * np.gradient(np.unwrap(course), t)
    n = max(1, int(round(1.0 / np.median(imu.dt_s))))
    f = np.stack([np.convolve(imu.dv_b[:, i] / imu.dt_s, np.ones(n) / n, mode="same") for i in range(3)], -1)
    a_b = np.stack([np.interp(t[ok], imu.time_s, f[:, i]) for i in range(3)], -1) + np.linalg.norm(f_mean) * down
    e1 = np.cross(down, [0.0, 0.0, 1.0] if abs(down[2]) < 0.9 else [1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(down, e1)
    fit = np.sum((a_b @ e1 + 1j * (a_b @ e2)) * np.conj(a_v[ok]))
    gamma = np.angle(fit)
    x = np.cos(gamma) * e1 + np.sin(gamma) * e2
    c_bv = np.stack([x, np.cross(down, x), down], -1)
    return _core.euler_from_dcm(np.ascontiguousarray(c_bv.reshape(1, 9)))[0]


def _too_little_motion(speed_min_m_s: float, source: str) -> InputError:
    return InputError(f"vehicle.mounting_rpy_deg = \"auto\" needs the vehicle to move faster than {speed_min_m_s:g} m/s "
                      "for a while; give the mounting angles", source=source)


def estimate_mounting(tr: Trajectory, att_std_rad: np.ndarray | None = None, speed_min_m_s: float = 3.0) -> dict:
    """{"rpy_deg", "std_deg", "halves_deg", ...} from a pass without NHC (see above);
    ``att_std_rad`` (n, 3), the pass's attitude std, is added to the jackknife's (its median)."""
    e = _Epochs(tr, speed_min_m_s)
    if len(e.t) < 20:
        raise _too_little_motion(speed_min_m_s, tr.source)
    rpy = e.angles()
    blocks = np.floor((e.t - e.t[0]) / BLOCK_S).astype(int)
    ids = np.unique(blocks)
    n = len(ids)
    if n > 2:
        jack = np.array([np.angle(np.exp(1j * (e.angles(blocks != b) - rpy))) for b in ids])
        std = np.sqrt((n - 1) / n * np.sum((jack - jack.mean(axis=0)) ** 2, axis=0))
    else:
        std = np.full(3, np.nan)
    if att_std_rad is not None:
        std = np.hypot(std, np.median(att_std_rad, axis=0))
    h = len(e.t) // 2
    halves = [e.angles(s) for s in (slice(None, h), slice(h, None))]
    return {"rpy_deg": np.degrees(rpy).tolist(), "std_deg": np.degrees(std).tolist(),
            "halves_deg": [np.degrees(x).tolist() for x in halves], "epochs": int(len(e.t)), "blocks": int(n),
            "speed_min_m_s": speed_min_m_s}


def yaw_from_velocity(tr: Trajectory, speed_min_m_s: float = 2.0) -> float:
    """Mounting yaw (deg) of a unit that gives its own roll and pitch (the reduced sensor set,
    processing/reduced_set.py): the direction of the trajectory's velocity in the unit's axes,
    averaged where the vehicle moves faster than ``speed_min_m_s`` (a car moves along its own
    forward axis). Unlevelled, unlike :func:`estimate_mounting`: that unit's levelling is
    its own."""
    fast = np.linalg.norm(tr.v_n[:, :2], axis=1) > speed_min_m_s
    if fast.sum() < 10:
        raise InputError(f"the mounting estimate needs motion faster than {speed_min_m_s:g} m/s", source=tr.source)
    c_nb = _core.dcm_from_euler(np.ascontiguousarray(tr.rpy_rad[fast])).reshape(-1, 3, 3)
    v_b = np.einsum("kji,kj->ki", c_nb, tr.v_n[fast]).mean(axis=0)
    return math.degrees(math.atan2(v_b[1], v_b[0]))
