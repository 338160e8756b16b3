"""Geometry shared by the runs on real drives and the simulator: where the GNSS antenna is,
given the IMU's position, attitude and the lever arm."""

from __future__ import annotations

import numpy as np

from landnav import _core


def antenna_positions(lat, lon, h, rpy, lever_b):
    """Antenna latitude, longitude, height from the IMU's, with the lever arm in the body frame
    (forward-right-down, m). Exact to 1e-9 m for arms of metres (curvature over the arm is
    negligible)."""
    rpy = np.ascontiguousarray(rpy, dtype=float).reshape(-1, 3)
    c_nb = _core.dcm_from_euler(rpy).reshape(-1, 3, 3)
    d_n = c_nb @ np.asarray(lever_b, dtype=float)
    rm, rn = _core.radii(np.ascontiguousarray(lat, dtype=float))
    return (lat + d_n[:, 0] / (rm + h), lon + d_n[:, 1] / ((rn + h) * np.cos(lat)), h - d_n[:, 2])
