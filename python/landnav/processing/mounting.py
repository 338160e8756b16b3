"""The IMU's mounting on the vehicle from the data (``vehicle.mounting_rpy_deg = "auto"``): a
phone in a holder or an undocumented unit is turned against the car by unknown angles, and
the non-holonomic constraint and the odometer need them (NHC with the mounting wrong pulls the
solution towards a car that slides: worse than no constraint at all).

A first pass runs without the non-holonomic constraint (GNSS, ZUPT and odometer as
configured). Its smoothed velocity, seen in the IMU's axes wherever the vehicle moves faster
than ``speed_min_m_s``, is the vehicle's forward axis (a car moves along it): that gives the
mounting's yaw and pitch. Its roll is the rotation about that axis that takes the mean of
gravity over the drive to the vehicle's down axis (a car is level on average, within the roads'
camber). The std of each angle is the spread of 10 s block means over the root of their
number; the first and second half of the drive are given apart, as a check of stability.

The angles mean what ``vehicle.mounting_rpy_deg`` means: the vehicle frame's roll, pitch and
yaw in the IMU's axes, ``C_bv = Rz(yaw) Ry(pitch) Rx(roll)``.
"""

from __future__ import annotations

import numpy as np

from landnav import _core
from landnav.errors import InputError
from landnav.trajectory import Trajectory

BLOCK_S = 10.0


def _angles(fwd_b: np.ndarray, down_b: np.ndarray) -> np.ndarray:
    """Mounting roll, pitch, yaw (rad) from the vehicle's forward and (rough) down axes in b."""
    x = fwd_b / np.linalg.norm(fwd_b)
    z = down_b - x * (down_b @ x)
    z /= np.linalg.norm(z)
    c_bv = np.stack([x, np.cross(z, x), z], -1)
    return _core.euler_from_dcm(np.ascontiguousarray(c_bv.reshape(1, 9)))[0]


def estimate_mounting(tr: Trajectory, speed_min_m_s: float = 3.0) -> dict:
    """{"rpy_deg", "std_deg", "halves_deg", "epochs"} from a pass without NHC (see above)."""
    speed = np.hypot(tr.v_n[:, 0], tr.v_n[:, 1])
    c_nb = _core.dcm_from_euler(np.ascontiguousarray(tr.rpy_rad)).reshape(-1, 3, 3)
    v_b = np.einsum("kji,kj->ki", c_nb, tr.v_n)
    down_b = c_nb[:, 2, :]                       # C_bn [0, 0, 1]: the third row of C_nb
    fast = speed > speed_min_m_s
    if fast.sum() < 20:
        raise InputError(f"vehicle.mounting_rpy_deg = \"auto\" needs the vehicle to move faster than {speed_min_m_s:g} m/s "
                         "for a while; give the mounting angles", source=tr.source)
    unit = v_b[fast] / np.linalg.norm(v_b[fast], axis=1)[:, None]
    t = tr.time_s[fast]
    rpy = _angles(unit.mean(axis=0), down_b.mean(axis=0))
    blocks = np.floor((t - t[0]) / BLOCK_S).astype(int)
    per = np.array([_angles(unit[blocks == b].mean(axis=0), down_b[fast][blocks == b].mean(axis=0))
                    for b in np.unique(blocks) if (blocks == b).sum() >= 5])
    d = np.angle(np.exp(1j * (per - rpy)))
    std = d.std(axis=0, ddof=1) / np.sqrt(len(per)) if len(per) > 1 else np.full(3, np.nan)
    half = len(unit) // 2
    halves = [_angles(unit[s].mean(axis=0), down_b[fast][s].mean(axis=0)) for s in (slice(None, half), slice(half, None))]
    return {"rpy_deg": np.degrees(rpy).tolist(), "std_deg": np.degrees(std).tolist(),
            "halves_deg": [np.degrees(h).tolist() for h in halves], "epochs": int(fast.sum()),
            "blocks": int(len(per)), "speed_min_m_s": speed_min_m_s}
