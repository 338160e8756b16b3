"""Solution types: a trajectory (position, velocity, attitude over time), one navigation
state, the filter's IMU error estimates and its state stds. Each checks itself on
construction (see landnav.checks)."""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from landnav.checks import _check_columns, check_finite, _check_geodetic, _float_array, _lengths_agree, check_time, where
from landnav.errors import InputError
from landnav.units import DEG


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """Angles (rad) into [-pi, pi)."""
    return (a + np.pi) % (2 * np.pi) - np.pi


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Position, velocity and attitude over time (a nav file, a truth, a solution).

    Attributes
    ----------
    time_s : ndarray, shape (n,)
    lat_rad, lon_rad, height_m : ndarray, shape (n,)
    v_n : ndarray, shape (n, 3)
        Velocity north, east, down (m/s).
    rpy_rad : ndarray, shape (n, 3)
        Roll, pitch, yaw (rad), Euler ZYX.
    week : int, optional
        GNSS week of ``time_s`` (seconds of week), when known.
    pos_std_ned_m, vel_std_ned_m_s, att_std_rpy_rad : ndarray, shape (n, 3), optional
        Standard deviations, when the producer has them.
    """

    time_s: np.ndarray
    lat_rad: np.ndarray
    lon_rad: np.ndarray
    height_m: np.ndarray
    v_n: np.ndarray
    rpy_rad: np.ndarray
    week: int | None = None
    pos_std_ned_m: np.ndarray | None = None
    vel_std_ned_m_s: np.ndarray | None = None
    att_std_rpy_rad: np.ndarray | None = None
    source: str = "<array>"
    lines: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        src = self.source
        for name in ("time_s", "lat_rad", "lon_rad", "height_m"):
            object.__setattr__(self, name, _float_array(name, getattr(self, name), (), src))
        for name in ("v_n", "rpy_rad", "pos_std_ned_m", "vel_std_ned_m_s", "att_std_rpy_rad"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, _float_array(name, getattr(self, name), (3,), src))
        n = len(self.time_s)
        if n == 0:
            raise InputError("no trajectory records", source=src)
        _lengths_agree(src, n, lat_rad=self.lat_rad, lon_rad=self.lon_rad, height_m=self.height_m,
                       v_n=self.v_n, rpy_rad=self.rpy_rad, lines=self.lines)
        check_time(self.time_s, src, self.lines)
        for name in ("lat_rad", "lon_rad", "height_m", "v_n", "rpy_rad"):
            check_finite(name, getattr(self, name), src, self.lines)
        _check_geodetic(self.lat_rad, self.lon_rad, src, self.lines)

    def __len__(self) -> int:
        return len(self.time_s)

    @classmethod
    def from_rows(cls, time_s: np.ndarray, rows: np.ndarray, week: int | None = None,
                  source: str = "<array>") -> Trajectory:
        """From rows of lat, lon, h, vn, ve, vd, roll, pitch, yaw (rad, m, m/s), as the core
        returns them, with checks done once on the whole block (the columns stay views)."""
        rows = np.asarray(rows, dtype=np.float64)
        time_s = np.asarray(time_s, dtype=np.float64)
        if rows.ndim != 2 or rows.shape != (len(time_s), 9):
            raise InputError(f"rows: expected shape ({len(time_s)}, 9), got {rows.shape}", source=source)
        check_time(time_s, source, None)
        check_finite("state", rows, source, None)
        _check_geodetic(rows[:, 0], rows[:, 1], source, None)
        t = object.__new__(cls)
        for name, value in (("time_s", time_s), ("lat_rad", rows[:, 0]), ("lon_rad", rows[:, 1]),
                            ("height_m", rows[:, 2]), ("v_n", rows[:, 3:6]), ("rpy_rad", rows[:, 6:9]),
                            ("week", week), ("pos_std_ned_m", None), ("vel_std_ned_m_s", None),
                            ("att_std_rpy_rad", None), ("source", source), ("lines", None)):
            object.__setattr__(t, name, value)
        return t

    def at(self, t: np.ndarray) -> Trajectory:
        """The trajectory at times ``t`` (all inside its span), interpolated linearly (the yaw
        unwrapped first)."""
        ref = self
        i = np.clip(np.searchsorted(ref.time_s, t, side="right") - 1, 0, len(ref) - 2)
        if len(ref) == 1:
            i = np.zeros(len(t), dtype=int)
            w = np.zeros(len(t))
            j = i
        else:
            j = i + 1
            w = (t - ref.time_s[i]) / (ref.time_s[j] - ref.time_s[i])
            w[np.isclose(t, ref.time_s[i], rtol=0, atol=1e-9)] = 0.0

        def lerp(a: np.ndarray) -> np.ndarray:
            wa = w.reshape((-1,) + (1,) * (a.ndim - 1))
            out: np.ndarray = a[i] + (a[j] - a[i]) * wa
            return out
        rpy = ref.rpy_rad.copy()
        rpy[:, 2] = np.unwrap(rpy[:, 2])
        att = lerp(rpy)
        att[:, 2] = wrap_angle(att[:, 2])
        return Trajectory(t, lerp(ref.lat_rad), lerp(ref.lon_rad), lerp(ref.height_m), lerp(ref.v_n), att,
                          week=ref.week, source=ref.source)

    def state(self, i: int) -> NavState:
        """The state of record ``i``."""
        return NavState(float(self.time_s[i]), float(self.lat_rad[i]), float(self.lon_rad[i]),
                        float(self.height_m[i]), self.v_n[i].copy(), self.rpy_rad[i].copy())


@dataclass(frozen=True, eq=False)
class NavState:
    """One position-velocity-attitude state, checked for physical range.

    The ranges are those of a land vehicle: latitude within +-90 deg, longitude within
    [-180, 360] deg, height within [-1000, 20000] m, speed below 200 m/s, roll within +-180 deg,
    pitch within +-90 deg, yaw within [-360, 360] deg.
    """

    time_s: float
    lat_rad: float
    lon_rad: float
    height_m: float
    v_n: np.ndarray
    rpy_rad: np.ndarray
    source: str = "initial state"

    def __post_init__(self) -> None:
        v = np.asarray(self.v_n, dtype=np.float64).reshape(-1)
        a = np.asarray(self.rpy_rad, dtype=np.float64).reshape(-1)
        object.__setattr__(self, "v_n", v)
        object.__setattr__(self, "rpy_rad", a)
        if v.shape != (3,) or a.shape != (3,):
            raise InputError("velocity and attitude need 3 values each", source=self.source)
        vals = [self.time_s, self.lat_rad, self.lon_rad, self.height_m, *v, *a]
        if not all(math.isfinite(x) for x in vals):
            raise InputError(f"values must be finite, got {vals}", source=self.source)
        checks = (
            ("latitude", self.lat_rad / DEG, -90, 90, "deg"),
            ("longitude", self.lon_rad / DEG, -180, 360, "deg"),
            ("height", self.height_m, -1000, 20000, "m"),
            ("speed", float(np.linalg.norm(v)), 0, 200, "m/s"),
            ("roll", a[0] / DEG, -180, 180, "deg"),
            ("pitch", a[1] / DEG, -90, 90, "deg"),
            ("yaw", a[2] / DEG, -360, 360, "deg"),
        )
        for name, val, lo, hi, unit in checks:
            if not lo - 1e-9 <= val <= hi + 1e-9:
                raise InputError(f"{name} {val:.10g} {unit} is outside [{lo}, {hi}] {unit}",
                                 source=self.source)

    @classmethod
    def from_degrees(cls, time_s: float, values: Iterable[float], source: str = "initial state") -> NavState:
        """From ``lat, lon (deg), h (m), vn, ve, vd (m/s), roll, pitch, yaw (deg)``."""
        vals = [float(x) for x in values]
        if len(vals) != 9:
            raise InputError(f"expected 9 values lat,lon,h,vn,ve,vd,roll,pitch,yaw, got {len(vals)}",
                             source=source)
        return cls(time_s, vals[0] * DEG, vals[1] * DEG, vals[2], np.array(vals[3:6]),
                   np.array(vals[6:9]) * DEG, source)

    def as_array(self) -> np.ndarray:
        """lat, lon, h, vn, ve, vd, roll, pitch, yaw (rad, m, m/s) as the core takes it."""
        return np.array([self.lat_rad, self.lon_rad, self.height_m, *self.v_n, *self.rpy_rad])


@dataclass(frozen=True, eq=False)
class ImuErrors:
    """Estimated IMU errors over time (the ``imu_err.txt`` content), SI units inside.

    Attributes
    ----------
    time_s : ndarray, shape (n,)
    gyro_bias_rad_s, accel_bias_m_s2 : ndarray, shape (n, 3)
    gyro_scale, accel_scale : ndarray, shape (n, 3)
        Scale-factor errors as ratios (1e-6 = 1 ppm).
    """

    time_s: np.ndarray
    gyro_bias_rad_s: np.ndarray
    accel_bias_m_s2: np.ndarray
    gyro_scale: np.ndarray
    accel_scale: np.ndarray
    source: str = "<array>"
    lines: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        _check_columns(self, ("gyro_bias_rad_s", "accel_bias_m_s2", "gyro_scale", "accel_scale"))


@dataclass(frozen=True, eq=False)
class StateStd:
    """Standard deviations of the filter states over time (the ``std.txt`` content).

    Attributes
    ----------
    time_s : ndarray, shape (n,)
    pos_ned_m, vel_ned_m_s, att_rpy_rad : ndarray, shape (n, 3)
    gyro_bias_rad_s, accel_bias_m_s2, gyro_scale, accel_scale : ndarray, shape (n, 3)
    """

    time_s: np.ndarray
    pos_ned_m: np.ndarray
    vel_ned_m_s: np.ndarray
    att_rpy_rad: np.ndarray
    gyro_bias_rad_s: np.ndarray
    accel_bias_m_s2: np.ndarray
    gyro_scale: np.ndarray
    accel_scale: np.ndarray
    source: str = "<array>"
    lines: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        _check_columns(self, ("pos_ned_m", "vel_ned_m_s", "att_rpy_rad", "gyro_bias_rad_s",
                              "accel_bias_m_s2", "gyro_scale", "accel_scale"))
        for name in ("pos_ned_m", "vel_ned_m_s", "att_rpy_rad"):
            a = getattr(self, name)
            if (a < 0).any():
                i = int(np.argmax((a < 0).any(axis=1)))
                raise InputError(f"{name} {a[i].tolist()}: a standard deviation is negative",
                                 **where(self.source, self.lines, i))

    def at(self, time_s: np.ndarray) -> StateStd:
        """The stds at ``time_s``, linear between the rows (the first and last held outside)."""
        t = np.asarray(time_s, dtype=float)

        def at(a: np.ndarray) -> np.ndarray:
            return np.column_stack([np.interp(t, self.time_s, a[:, j]) for j in range(3)])
        return StateStd(t, at(self.pos_ned_m), at(self.vel_ned_m_s), at(self.att_rpy_rad), at(self.gyro_bias_rad_s),
                        at(self.accel_bias_m_s2), at(self.gyro_scale), at(self.accel_scale), source=self.source)


@dataclass
class Passes:
    """Both passes of a solution: trajectories, state stds and IMU error estimates, forward and
    smoothed; the stds and IMU errors at the trajectories' times, or (a results folder written
    at the IMU rate) at the covariance epochs."""

    forward: Trajectory
    smoothed: Trajectory
    forward_std: StateStd
    smoothed_std: StateStd
    forward_imu_errors: ImuErrors
    smoothed_imu_errors: ImuErrors
