"""Free-inertial navigation of a whole run through the Rust core."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from landnav import _core
from landnav.errors import InputError
from landnav.types import ImuIncrements, NavState, Trajectory

TIME_TOL_S = 1e-6
"""How close (s) the initial time must be to an IMU record time."""


def mechanize(imu: ImuIncrements, init: NavState, week: int | None = None) -> Trajectory:
    """Integrate ``imu`` from ``init`` (full strapdown mechanization, no aiding).

    ``init.time_s`` must be the time of an IMU record (that record's increment then serves as
    the previous sample of the two-sample corrections) or lie one nominal interval before the
    first record (the first increment then covers the interval from ``init.time_s``).

    Returns the trajectory at ``init.time_s`` and at every later IMU record.
    """
    t = imu.time_s
    nominal = imu.nominal_dt_s
    prev: dict = {}
    if init.time_s < t[0] - TIME_TOL_S:
        gap = t[0] - init.time_s
        if abs(gap - nominal) > 0.01 * nominal:
            raise InputError(
                f"initial time {init.time_s!r} s is {gap:.6g} s before the first IMU record; it must be "
                f"an IMU record time or one interval ({nominal:.6g} s) before the first record",
                source=imu.source)
        start, first_dt = 0, gap
    else:
        k = int(np.searchsorted(t, init.time_s - TIME_TOL_S))
        if k >= len(t) or abs(t[k] - init.time_s) > TIME_TOL_S:
            raise InputError(f"initial time {init.time_s!r} s is not the time of an IMU record "
                             f"(records span {float(t[0])!r} .. {float(t[-1])!r} s)", source=imu.source)
        start = k + 1
        first_dt = None
        prev = {"prev_dtheta_b": imu.dtheta_b[k], "prev_dv_b": imu.dv_b[k]}
    if start >= len(t):
        raise InputError(f"no IMU records after the initial time {init.time_s!r} s", source=imu.source)
    dt = np.diff(t[start - 1:]) if start > 0 else np.concatenate(([first_dt], np.diff(t)))
    out = _core.mechanize(init.as_array(), np.ascontiguousarray(imu.dtheta_b[start:]),
                          np.ascontiguousarray(imu.dv_b[start:]),
                          np.ascontiguousarray(dt), **prev)
    time_s = np.concatenate(([init.time_s], t[start:]))
    return Trajectory.from_rows(time_s, out, week=week, source="mechanization")


def initial_state_from(imu: ImuIncrements, init_from: str | Path | None = None, init: list[float] | None = None,
                       init_time: float | None = None) -> tuple[NavState, int | None]:
    """The initial state of a free-inertial run and the GPS week it implies: the epoch of the
    nav file ``init_from`` (a truth) at the IMU start (or at ``init_time``), or ``init`` =
    [lat, lon (deg), h (m), vn, ve, vd (m/s), roll, pitch, yaw (deg)] at ``init_time``
    (default the first IMU record). Exactly one of the two."""
    from landnav.io import read_nav
    if (init_from is None) == (init is None):
        raise InputError("give exactly one of --init-from and --init")
    if init_from is not None:
        truth = read_nav(init_from, until_s=(init_time if init_time is not None else float(imu.time_s[0])) + 1.0)
        lo = imu.time_s[0] - 1.01 * imu.nominal_dt_s
        k = np.flatnonzero((truth.time_s >= lo) & (truth.time_s <= imu.time_s[-1]))
        if init_time is not None:
            k = k[np.abs(truth.time_s[k] - init_time) < TIME_TOL_S]
        if not len(k):
            raise InputError(f"no epoch at the start of the IMU data ({float(imu.time_s[0])!r} s)"
                             + (f" or at --init-time {init_time!r}" if init_time is not None else ""),
                             source=init_from)
        return truth.state(int(k[0])), truth.week
    assert init is not None
    t0 = init_time if init_time is not None else float(imu.time_s[0])
    return NavState.from_degrees(t0, init, source="--init"), None
