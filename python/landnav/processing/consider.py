"""What the filter does not estimate but should not forget: the uncertainty of a value it is
given as exact (an estimated mounting, above all), carried into the solution's std as a
*consider* covariance (Schmidt 1966; Bierman 1977, ch. VIII).

The filter takes the mounting as known. NHC then pins the lateral velocity in the vehicle's
axes, so a yaw mounting error of d becomes a heading error of d that no update can see, and
in a GNSS gap the track walks off sideways by the distance times d while the std, which never
heard of d, shrinks. To first order the solution's error from a constant parameter error of
std sigma is ``S sigma``, S the solution's sensitivity to the parameter; the run again with
the parameter moved by sigma gives ``S sigma`` exactly to first order (the same inputs, the
same epochs), and its square is added to each state's variance: the consider covariance's
diagonal. Parameters are taken as independent of each other and of the filter's own errors.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pymap3d

from landnav.trajectory import StateStd, Trajectory


def deviation(nominal: Trajectory, moved: Trajectory) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``moved - nominal`` at the nominal's epochs: position (NED m about the nominal),
    velocity NED (m/s) and roll, pitch, yaw (rad, wrapped)."""
    if not np.array_equal(nominal.time_s, moved.time_s):
        moved = moved.at(nominal.time_s)
    n, e, d = pymap3d.geodetic2ned(moved.lat_rad, moved.lon_rad, moved.height_m,
                                   nominal.lat_rad, nominal.lon_rad, nominal.height_m, deg=False)
    dp = np.stack([np.asarray(n, float), np.asarray(e, float), np.asarray(d, float)], -1)
    da = (moved.rpy_rad - nominal.rpy_rad + np.pi) % (2 * np.pi) - np.pi
    return dp, moved.v_n - nominal.v_n, da


def widened(std: StateStd, nominal: Trajectory, moved: list[Trajectory]) -> StateStd:
    """``std`` with each moved run's deviation from ``nominal`` added in quadrature (position,
    velocity, attitude; the IMU error states are left as the filter has them). The moved runs'
    epochs are the nominal's; ``std`` may be at other times (interpolated there)."""
    if not moved:
        return std
    var = [np.zeros((len(nominal.time_s), 3)) for _ in range(3)]
    for m in moved:
        for v, d in zip(var, deviation(nominal, m)):
            v += d * d
    same = np.array_equal(std.time_s, nominal.time_s)

    def at(v: np.ndarray) -> np.ndarray:
        return v if same else np.column_stack([np.interp(std.time_s, nominal.time_s, v[:, j]) for j in range(3)])
    p, v, a = (at(x) for x in var)
    return replace(std, pos_ned_m=np.sqrt(std.pos_ned_m ** 2 + p), vel_ned_m_s=np.sqrt(std.vel_ned_m_s ** 2 + v),
                   att_rpy_rad=np.sqrt(std.att_rpy_rad ** 2 + a))
