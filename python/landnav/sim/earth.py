"""WGS84 earth model for the simulator, in numpy.

Deliberately a second implementation, independent of the Rust core, from the same published
constants (NIMA TR8350.2): the simulator must not share code with what it tests.
"""

from __future__ import annotations

import numpy as np

A_M = 6378137.0
F = 1.0 / 298.257223563
E2 = F * (2.0 - F)
B_M = A_M * (1.0 - F)
OMEGA_IE = 7.292115e-5
GM = 3.986004418e14
GAMMA_E = 9.7803253359
GAMMA_P = 9.8321849378
K = B_M * GAMMA_P / (A_M * GAMMA_E) - 1.0
M = OMEGA_IE**2 * A_M**2 * B_M / GM


def radii(lat_rad):
    """Meridian and prime-vertical radii of curvature (m)."""
    w2 = 1.0 - E2 * np.sin(lat_rad) ** 2
    return A_M * (1.0 - E2) / w2**1.5, A_M / np.sqrt(w2)


def gravity(lat_rad, height_m):
    """Somigliana normal gravity with the second-order height term (m/s^2)."""
    s2 = np.sin(lat_rad) ** 2
    g0 = GAMMA_E * (1.0 + K * s2) / np.sqrt(1.0 - E2 * s2)
    h = height_m
    return g0 * (1.0 - 2.0 / A_M * (1.0 + F + M - 2.0 * F * s2) * h + 3.0 * h * h / A_M**2)


def omega_ie_n(lat_rad):
    """Earth rate in NED, shape (n, 3) (rad/s)."""
    lat = np.asarray(lat_rad)
    return np.stack([OMEGA_IE * np.cos(lat), np.zeros_like(lat), -OMEGA_IE * np.sin(lat)], axis=-1)


def omega_en_n(lat_rad, height_m, v_n):
    """Transport rate in NED, shape (n, 3) (rad/s)."""
    rm, rn = radii(lat_rad)
    vn, ve = v_n[..., 0], v_n[..., 1]
    return np.stack([ve / (rn + height_m), -vn / (rm + height_m),
                     -ve * np.tan(lat_rad) / (rn + height_m)], axis=-1)


def dcm_from_euler(roll, pitch, yaw):
    """C_nb = Rz(yaw) Ry(pitch) Rx(roll), shape (n, 3, 3)."""
    sr, cr = np.sin(roll), np.cos(roll)
    sp, cp = np.sin(pitch), np.cos(pitch)
    sy, cy = np.sin(yaw), np.cos(yaw)
    return np.stack([
        np.stack([cp * cy, sr * sp * cy - cr * sy, cr * sp * cy + sr * sy], -1),
        np.stack([cp * sy, sr * sp * sy + cr * cy, cr * sp * sy - sr * cy], -1),
        np.stack([-sp, sr * cp, cr * cp], -1),
    ], -2)
