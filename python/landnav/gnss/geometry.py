"""Receiver-to-satellite geometry in ECEF: the range with the Earth's rotation during the
signal's travel (Sagnac), the line of sight, azimuth and elevation."""

from __future__ import annotations

import numpy as np

C_M_S = 299792458.0            # the speed of light, for every module of the package
OMEGA_E = 7.2921151467e-5      # WGS84 Earth rate (rad/s)


def ranges(sat_ecef: np.ndarray, rx_ecef: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The geometric ranges (m, (n,)) from ``rx_ecef`` (3,), or one receiver position per
    satellite (n, 3), to each satellite position ``sat_ecef`` (n, 3) at transmission, with the
    Sagnac term (the receiver turns with the Earth while the signal travels: omega_e (x_s y_r -
    y_s x_r) / c), and the unit lines of sight."""
    rx = np.asarray(rx_ecef, dtype=float)
    d = np.asarray(sat_ecef, dtype=float) - rx
    r = np.linalg.norm(d, axis=1)
    sagnac = OMEGA_E * (sat_ecef[:, 0] * rx[..., 1] - sat_ecef[:, 1] * rx[..., 0]) / C_M_S
    return r + sagnac, d / r[:, None]


def azimuth_elevation(lat_rad: float, lon_rad: float, los: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Azimuth (from north, east positive) and elevation (rad) of unit ECEF lines of sight
    ``los`` (n, 3) at a receiver at ``lat_rad``, ``lon_rad``."""
    sl, cl, so, co = np.sin(lat_rad), np.cos(lat_rad), np.sin(lon_rad), np.cos(lon_rad)
    e = -so * los[:, 0] + co * los[:, 1]
    n = -sl * co * los[:, 0] - sl * so * los[:, 1] + cl * los[:, 2]
    u = cl * co * los[:, 0] + cl * so * los[:, 1] + sl * los[:, 2]
    return np.remainder(np.arctan2(e, n), 2 * np.pi), np.arcsin(np.clip(u, -1.0, 1.0))
