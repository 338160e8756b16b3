"""The RGA300CA as it logs: one yaw-rate gyro, three accelerometers, and roll and pitch angle
outputs that the unit derives from gravity (it has no roll or pitch gyro), so that vehicle
acceleration disturbs them: a forward acceleration a tilts the apparent pitch by atan(a/g).
Modelled as the accelerometer-levelled angles through a first-order low-pass of time constant
``tau_s`` plus white noise. ``mounting_rpy_deg`` turns the unit on the vehicle (the study's
unit sat on a seat, not boresighted): a yaw misalignment is what makes a straight run drift
sideways in thesis mode."""

from __future__ import annotations

import numpy as np
from scipy.signal import lfilter

from landnav.io.gyroview import GyroviewLog
from landnav.units import DEG


def gyroview_log(sim_result, tau_s: float = 1.0, angle_noise_deg: float = 0.05, seed: int = 1,
                 zero_time: bool = True, mounting_rpy_deg=(0.0, 0.0, 0.0)) -> GyroviewLog:
    """A Gyroview log from a simulation (its measured increments): time, roll, pitch, yaw
    rate, accelerations. The increments' rates are taken as the sampled outputs, in the
    unit's axes: the vehicle's turned by ``mounting_rpy_deg``, which means what the filter's
    ``vehicle.mounting_rpy_deg`` means (their DCM takes vehicle-frame vectors to the unit's)."""
    from landnav.sim.earth import dcm_from_euler
    imu = sim_result.imu
    dt = imu.dt_s
    r, p, y = (np.array([a]) * DEG for a in mounting_rpy_deg)
    c_sb = dcm_from_euler(r, p, y)[0]
    f = (imu.dv_b / dt[:, None]) @ c_sb.T
    rate_z = (imu.dtheta_b / dt[:, None]) @ c_sb[2]
    roll = np.arctan2(-f[:, 1], -f[:, 2])
    pitch = np.arctan2(f[:, 0], np.hypot(f[:, 1], f[:, 2]))
    alpha = min(1.0, float(np.median(dt)) / tau_s)  # tau below one sample: no smoothing
    b, a = [alpha], [1.0, alpha - 1.0]
    zi = lambda x0: [x0 * (1 - alpha)]  # start settled on the first value
    roll = lfilter(b, a, roll, zi=zi(roll[0]))[0]
    pitch = lfilter(b, a, pitch, zi=zi(pitch[0]))[0]
    rng = np.random.default_rng(seed)
    roll = roll + rng.normal(0, angle_noise_deg * DEG, len(roll))
    pitch = pitch + rng.normal(0, angle_noise_deg * DEG, len(pitch))
    t = imu.time_s - (imu.time_s[0] if zero_time else 0.0)
    return GyroviewLog(t, roll, pitch, rate_z, f, source="simulated Gyroview log")
