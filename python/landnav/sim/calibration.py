"""Simulated calibration logs with known truth: a unit in six static positions (each axis up
and down, 30 deg/s turns between them) and a single-axis rate table (rotations of known angle
between rests)."""

from __future__ import annotations

import numpy as np

from landnav.sim import earth
from landnav.sim.motion import stand, turn
from landnav.sim.sensors import Grade, SensorRealisation, apply_errors
from landnav.types import ImuIncrements
from landnav.units import DEG

SIX_POSITIONS_RPY_DEG = ((0, 0, 0), (180, 0, 0), (90, 0, 0), (-90, 0, 0), (0, 90, 0), (0, -90, 0))


def six_position_log(grade: Grade, seed: int, rate_hz: float = 100.0, dwell_s: float = 30.0,
                     lat_deg: float = 45.0, height_m: float = 200.0) -> tuple[ImuIncrements, SensorRealisation, float]:
    """The log, the sensor errors drawn for it and the local normal gravity (m/s^2)."""
    lat = lat_deg * DEG
    gamma = float(earth.gravity(lat, height_m))
    dtheta, dv = [], []
    for rpy in SIX_POSITIONS_RPY_DEG:
        c_bn = earth.dcm_from_euler(*np.radians(rpy)).T
        n = int(dwell_s * rate_hz)
        dtheta.append(np.tile(c_bn @ earth.omega_ie_n(lat) / rate_hz, (n, 1)))
        dv.append(np.tile(c_bn @ [0, 0, -gamma] / rate_hz, (n, 1)))
        m = int(3 * rate_hz)   # turning to the next position: 30 deg/s about x, gravity swinging
        ang = np.linspace(0, np.pi / 2, m)
        dtheta.append(np.tile([np.radians(30) / rate_hz, 0, 0], (m, 1)))
        dv.append(np.stack([np.zeros(m), np.sin(ang), -np.cos(ang)], -1) * gamma / rate_hz)
    n_all = sum(map(len, dv))
    th, v, real = apply_errors(grade, np.vstack(dtheta), np.vstack(dv), np.full(n_all, 1 / rate_hz),
                               np.random.default_rng(seed))
    return ImuIncrements(345600 + np.arange(1, n_all + 1) / rate_hz, th, v, "simulated six-position log"), real, gamma


def rotation_log(angles_deg, seed: int, scale: float, bias_rad_s: float, arw_dpsh: float,
                 rate_dps: float = 30.0, rest_s: float = 20.0, rate_hz: float = 100.0) -> ImuIncrements:
    """Yaw rotations of ``angles_deg`` at ``rate_dps`` between rests, the z gyro given a scale
    factor error (ratio), a bias (rad/s, on top of the Earth's rate it senses) and white noise."""
    from landnav.sim import simulate
    segs = [stand(rest_s)]
    for ang in angles_deg:
        segs += [turn(abs(ang) / rate_dps, ang), stand(rest_s)]
    s = simulate(segs, "perfect", 1, rate_hz=rate_hz)
    rng = np.random.default_rng(seed)
    dt = s.imu.dt_s
    th = s.imu.dtheta_b.copy()
    th[:, 2] = th[:, 2] * (1 + scale) + bias_rad_s * dt + rng.normal(0, arw_dpsh * DEG / 60 * np.sqrt(dt))
    return ImuIncrements(s.imu.time_s, th, s.imu.dv_b, "simulated rotation log")
