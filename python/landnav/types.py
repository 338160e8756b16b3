"""Sensor data types: IMU increments, GNSS positions, odometer and inclinometer samples.
The solution types (Trajectory, NavState, ImuErrors, StateStd) are in landnav.trajectory
and importable from here too.

Each type checks itself on construction (shapes, finite values, time strictly increasing,
ranges) and raises :class:`~landnav.errors.InputError` naming the file line (when the data came
from a file) or the sample index. Arrays are float64, SI units and radians.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike

from landnav.checks import check_finite, _check_geodetic, _float_array, _lengths_agree, check_time, where  # noqa: F401
from landnav.errors import InputError
from landnav.trajectory import ImuErrors, NavState, StateStd, Trajectory  # noqa: F401
from landnav.units import DEG


@dataclass(frozen=True, eq=False)
class ImuIncrements:
    """IMU increments in the body frame (forward-right-down).

    Record ``k`` covers the interval that ends at ``time_s[k]`` and starts at the previous
    record's time; the first record's interval starts one nominal interval earlier unless
    ``first_dt_s`` says otherwise.

    Attributes
    ----------
    time_s : ndarray, shape (n,)
        End of each interval (s), strictly increasing.
    dtheta_b : ndarray, shape (n, 3)
        Angle increments (rad).
    dv_b : ndarray, shape (n, 3)
        Velocity increments (m/s).
    source : str
        Where the data came from (file name), for messages.
    lines : ndarray of int, shape (n,), optional
        The file line of each record, for messages.
    """

    time_s: np.ndarray
    dtheta_b: np.ndarray
    dv_b: np.ndarray
    source: str = "<array>"
    lines: np.ndarray | None = field(default=None, repr=False)
    first_dt_s: float | None = None

    def __post_init__(self) -> None:
        src = self.source
        object.__setattr__(self, "time_s", _float_array("time", self.time_s, (), src))
        object.__setattr__(self, "dtheta_b", _float_array("dtheta_b", self.dtheta_b, (3,), src))
        object.__setattr__(self, "dv_b", _float_array("dv_b", self.dv_b, (3,), src))
        n = len(self.time_s)
        if n == 0:
            raise InputError("no IMU records", source=src)
        _lengths_agree(src, n, dtheta_b=self.dtheta_b, dv_b=self.dv_b, lines=self.lines)
        check_time(self.time_s, src, self.lines)
        check_finite("delta-theta", self.dtheta_b, src, self.lines)
        check_finite("delta-v", self.dv_b, src, self.lines)
        if self.first_dt_s is not None and not self.first_dt_s > 0:
            raise InputError(f"first interval {self.first_dt_s} s is not positive", source=src)

    def __len__(self) -> int:
        return len(self.time_s)

    @cached_property   # the arrays are fixed (frozen): a median over an hour once, not per use
    def nominal_dt_s(self) -> float:
        """Median sample interval (s); robust to gaps."""
        if len(self) < 2:
            if self.first_dt_s is None:
                raise InputError("one IMU record and no interval length", source=self.source)
            return self.first_dt_s
        return float(np.median(np.diff(self.time_s)))

    @property
    def dt_s(self) -> np.ndarray:
        """Length of each record's interval (s)."""
        first = self.first_dt_s if self.first_dt_s is not None else self.nominal_dt_s
        return np.concatenate(([first], np.diff(self.time_s)))

    def gaps(self, factor: float = 5.0) -> np.ndarray:
        """Indices of records whose interval exceeds ``factor`` nominal intervals."""
        d = np.diff(self.time_s)
        return np.flatnonzero(d > factor * self.nominal_dt_s) + 1

    def check_range(self, gyro_range_rad_s: float, accel_range_m_s2: float) -> None:
        """Raise if a mean rate over an interval exceeds the sensor's range."""
        dt = self.dt_s
        for name, inc, lim, unit, scale in (
            ("angular rate", self.dtheta_b, gyro_range_rad_s, "deg/s", 1 / DEG),
            ("specific force", self.dv_b, accel_range_m_s2, "m/s^2", 1.0),
        ):
            # every increment within the range at the shortest interval: nothing to look at
            shortest = lim * (1 + 1e-9) * dt.min()
            if inc.max() <= shortest and -inc.min() <= shortest:    # NaN compares False: checked below
                continue
            # the largest axis against the range times the interval: no (n, 3) division
            limit = lim * (1 + 1e-9) * dt
            over = np.abs(inc).max(axis=1) > limit
            if over.any():
                i = int(np.argmax(over))
                axis = int(np.argmax(np.abs(inc[i]) > limit[i]))
                raise InputError(
                    f"{name} {abs(inc[i, axis]) / dt[i] * scale:.6g} {unit} on axis {'xyz'[axis]} is beyond "
                    f"the sensor range {lim * scale:.6g} {unit}", **where(self.source, self.lines, i))

    @classmethod
    def from_rates(cls, time_s: ArrayLike, omega_b_rad_s: ArrayLike, f_b_m_s2: ArrayLike,
                   source: str = "<array>") -> ImuIncrements:
        """Increments from sampled rates with the true sample intervals (trapezoid rule).

        ``n`` samples give ``n - 1`` increments, at ``time_s[1:]``.
        """
        t = _float_array("time", time_s, (), source)
        w = _float_array("omega_b", omega_b_rad_s, (3,), source)
        f = _float_array("f_b", f_b_m_s2, (3,), source)
        _lengths_agree(source, len(t), omega_b=w, f_b=f)
        check_time(t, source, None)
        check_finite("angular rate", w, source, None)
        check_finite("specific force", f, source, None)
        if len(t) < 2:
            raise InputError("need at least two rate samples to form an increment", source=source)
        dt = np.diff(t)[:, None]
        return cls(t[1:], 0.5 * (w[1:] + w[:-1]) * dt, 0.5 * (f[1:] + f[:-1]) * dt, source,
                   first_dt_s=float(dt[0, 0]))


@dataclass(frozen=True, eq=False)
class GnssPositions:
    """GNSS antenna positions with their standard deviations (optionally velocities).

    Attributes
    ----------
    time_s : ndarray, shape (n,)
    lat_rad, lon_rad, height_m : ndarray, shape (n,)
        Geodetic latitude, longitude (rad) and ellipsoidal height (m) of the antenna; the
        height NaN where the receiver gave none (a 2-D fix).
    std_ned_m : ndarray, shape (n, 3)
        Position standard deviation north, east, down (m), > 0; NaN where the receiver gave
        none.
    v_n, v_std_ned : ndarray, shape (n, 3), optional
        Velocity NED (m/s) and its standard deviation (m/s); NaN where not measured (a phone's
        vertical speed, a fix without a course) or not reported.
    speed_std_m_s, course_std_m_s : ndarray, shape (n,), optional
        The receiver's own speed accuracy and its course accuracy as a cross-track speed (1
        sigma, >= 0), where it reports these instead of ``v_std_ned``.
    hdop : ndarray, shape (n,), optional
        The receiver's horizontal dilution of precision (> 0), where it gives a DOP and no std
        (an NMEA fix without a GST).

    A reader reports what the receiver said and leaves what it did not say NaN; the GNSS
    noise model (:mod:`landnav.processing.gnss_noise`) makes the fixes complete, once, before
    any run (:attr:`complete`).
    """

    time_s: np.ndarray
    lat_rad: np.ndarray
    lon_rad: np.ndarray
    height_m: np.ndarray
    std_ned_m: np.ndarray
    v_n: np.ndarray | None = None
    v_std_ned: np.ndarray | None = None
    source: str = "<array>"
    lines: np.ndarray | None = field(default=None, repr=False)
    speed_std_m_s: np.ndarray | None = None
    course_std_m_s: np.ndarray | None = None
    hdop: np.ndarray | None = None

    def __post_init__(self) -> None:
        src = self.source
        for name in ("time_s", "lat_rad", "lon_rad", "height_m"):
            object.__setattr__(self, name, _float_array(name, getattr(self, name), (), src))
        for name in ("speed_std_m_s", "course_std_m_s", "hdop"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, _float_array(name, getattr(self, name), (), src))
        object.__setattr__(self, "std_ned_m", _float_array("std_ned_m", self.std_ned_m, (3,), src))
        for name in ("v_n", "v_std_ned"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, _float_array(name, getattr(self, name), (3,), src))
        n = len(self.time_s)
        if n == 0:
            raise InputError("no GNSS records", source=src)
        _lengths_agree(src, n, lat_rad=self.lat_rad, lon_rad=self.lon_rad, height_m=self.height_m,
                       std_ned_m=self.std_ned_m, v_n=self.v_n, v_std_ned=self.v_std_ned,
                       lines=self.lines, speed_std_m_s=self.speed_std_m_s, course_std_m_s=self.course_std_m_s,
                       hdop=self.hdop)
        check_time(self.time_s, src, self.lines)
        for name in ("lat_rad", "lon_rad"):
            check_finite(name, getattr(self, name), src, self.lines)
        for name in ("height_m", "std_ned_m", "v_n", "v_std_ned", "speed_std_m_s", "course_std_m_s", "hdop"):
            # NaN: not reported; an infinity is no value at all
            a = getattr(self, name)
            if a is not None and np.isinf(a).any():
                i = int(np.argmax(np.isinf(a).reshape(n, -1).any(axis=1)))
                raise InputError(f"{name}: an infinite value", **where(src, self.lines, i))
        _check_geodetic(self.lat_rad, self.lon_rad, src, self.lines)
        for name, low in (("std_ned_m", 0), ("v_std_ned", 0), ("speed_std_m_s", -1), ("course_std_m_s", -1), ("hdop", 0)):
            # a receiver's own accuracies may be 0 (a course accuracy at standstill): the noise
            # model floors and adds them; the filter's stds must be > 0
            a = getattr(self, name)
            if a is not None and ((a <= 0) if low == 0 else (a < 0)).any():
                bad = (a <= 0) if low == 0 else (a < 0)
                i = int(np.argmax(bad.reshape(n, -1).any(axis=1)))
                raise InputError(f"{name} {np.atleast_1d(a[i]).tolist()}: standard deviations must be "
                                 f"{'> 0' if low == 0 else '>= 0'}", **where(src, self.lines, i))

    def __len__(self) -> int:
        return len(self.time_s)

    @property
    def complete(self) -> bool:
        """Every std and velocity a filter needs is a number (the noise model has run)."""
        return bool(np.isfinite(self.std_ned_m).all() and np.isfinite(self.height_m).all() and self.speed_std_m_s is None
                    and self.hdop is None
                    and (self.v_n is None or (np.isfinite(self.v_n).all() and self.v_std_ned is not None
                                              and np.isfinite(self.v_std_ned).all())))


@dataclass
class Odometer:
    """Wheel speed (m/s) at times (s of week)."""

    time_s: np.ndarray
    speed_m_s: np.ndarray
    source: str = "<array>"


@dataclass
class Inclinometer:
    """Roll and pitch measurements (rad) at times (s of week) with their stds (rad, shape
    (n, 2); infinite where a sample must not be used)."""

    time_s: np.ndarray
    roll_pitch_rad: np.ndarray
    std_rad: np.ndarray
    source: str = "<array>"
