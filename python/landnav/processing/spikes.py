"""IMU glitches: samples whose rate no land vehicle reaches (``input.spike_gyro_deg_s``,
``input.spike_accel_m_s2``: 300 deg/s and 100 m/s^2 by default, far beyond a car's 1 rad/s of
yaw rate and 1 g of braking, and beyond what road impacts of a few samples give). A run of at
most ``input.spike_max_samples`` such samples is a glitch of the sensor or its driver (the city
phone drive: two samples of 20 rad/s among 0.001 rad/s at a standstill); it is replaced by
the straight line between the good samples either side, and every run is reported with its
time. A longer run is not a glitch: the run stops with an error naming it. Nothing is folded
into the attitude unsaid."""

from __future__ import annotations

import numpy as np

from landnav.errors import InputError, warn_counted
from landnav.processing.standstill import runs_of
from landnav.types import ImuIncrements


def repair_spikes(imu: ImuIncrements, gyro_max_rad_s: float, accel_max_m_s2: float,
                  max_samples: int, interior: tuple[int, int] | None = None,
                  warn: bool = True) -> tuple[ImuIncrements, list[dict]]:
    """The increments with glitch runs replaced (see the module docstring) and the runs found.
    ``interior``: a chunk of a longer drive with margins either side (processing/stream.py):
    only the runs starting in ``imu[lo:hi]`` are judged and reported (the margins are
    another chunk's), and an end of ``imu`` is the data's end only where the margin is empty."""
    dt = imu.dt_s[:, None]
    # every axis within range / sqrt(3) at the shortest interval: no norm can exceed the range
    # (the usual case; NaN compares False and takes the full look)
    short = float(dt.min()) / np.sqrt(3.0)
    if (max(imu.dtheta_b.max(), -imu.dtheta_b.min()) <= gyro_max_rad_s * short
            and max(imu.dv_b.max(), -imu.dv_b.min()) <= accel_max_m_s2 * short):
        return imu, []
    w, f = imu.dtheta_b / dt, imu.dv_b / dt
    bad = (np.linalg.norm(w, axis=1) > gyro_max_rad_s) | (np.linalg.norm(f, axis=1) > accel_max_m_s2)
    if not bad.any():
        return imu, []
    lo, hi = interior or (0, len(imu))
    found = []
    for a, b in runs_of(bad):
        if not lo <= a < hi:
            continue
        found.append({"time_s": float(imu.time_s[a]), "samples": int(b - a),
                      "max_rate_rad_s": float(np.linalg.norm(w[a:b], axis=1).max()),
                      "max_specific_force_m_s2": float(np.linalg.norm(f[a:b], axis=1).max())})
        if b - a > max_samples or a == 0 or b == len(imu):
            raise InputError(f"{b - a} IMU samples from {imu.time_s[a]:.3f} s exceed {np.degrees(gyro_max_rad_s):g} deg/s "
                             f"or {accel_max_m_s2:g} m/s^2 (up to {found[-1]['max_rate_rad_s']:.3g} rad/s): more than a "
                             f"glitch of input.spike_max_samples = {max_samples}, or at the end of the data",
                             source=imu.source, line=None if imu.lines is None else int(imu.lines[a]))
    if not bad[lo:hi].any():    # only in the margins: another chunk's to repair
        return imu, []
    # only the glitch samples change: the others keep their bits (rate x dt would not)
    good = ~bad
    t = imu.time_s
    dtheta, dv = imu.dtheta_b.copy(), imu.dv_b.copy()
    for i in range(3):
        dtheta[bad, i] = np.interp(t[bad], t[good], w[good, i]) * dt[bad, 0]
        dv[bad, i] = np.interp(t[bad], t[good], f[good, i]) * dt[bad, 0]
    if warn and found:
        warn_glitches(found, imu.source)
    return ImuIncrements(t, dtheta, dv, imu.source, imu.lines, imu.first_dt_s), found


def warn_glitches(found: list[dict], source: str) -> None:
    """The one counted warning about the glitch runs repaired."""
    warn_counted("IMU glitch runs beyond what a land vehicle does, replaced by the line between their neighbours",
                 [f"{r['time_s']:.3f} s ({r['samples']} samples, {r['max_rate_rad_s']:.3g} rad/s)" for r in found],
                 source)
