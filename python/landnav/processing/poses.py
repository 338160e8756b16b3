"""The solution at any time: at the IMU rate, at a chosen rate, or at event times (a camera's,
a lidar's, a sprayer's triggers).

The filter corrects its state and covariance at the covariance epochs (5 Hz by default); in
between, the nominal trajectory is the mechanization at the IMU rate. The engine returns that
nominal at every IMU record and fix time as propagated (before the updates at that time).

- **Forward** at time t: the nominal propagated from the last epoch's posterior (linear
  interpolation between the two IMU-rate states around t).
- **Smoothed** at time t in (t_k, t_k+1]: the forward value plus a correction interpolated
  linearly in time from ``c+_k = smoothed_k - posterior_k`` to ``c-_k+1 = smoothed_k+1 -
  nominal_k+1`` (the nominal before the updates at t_k+1). Both ends are exact, and what the
  smoother knows between two epochs is this straight line: the error state propagates over
  0.2 s almost linearly.
- **Stds** are interpolated linearly between the epochs.

The arithmetic is the Rust core's (``landnav_core::poses``), over all times in one call.
"""

from __future__ import annotations

import numpy as np

from landnav.errors import InputError
from landnav.processing.states import ROW
from landnav.trajectory import ImuErrors, Passes, StateStd, Trajectory


def _rows(tr: Trajectory) -> np.ndarray:
    """(n, 9): lat, lon, h, v_n, roll, pitch, yaw."""
    return np.column_stack([tr.lat_rad, tr.lon_rad, tr.height_m, tr.v_n, tr.rpy_rad])


def at_times(sol, t: np.ndarray, states: bool = True) -> Passes:
    """Both passes at the times ``t`` (s of week, increasing, inside the processed span).
    ``states=False``: the trajectories only; the stds and IMU errors stay at the epochs."""
    from landnav import _core
    if sol.nominal is None or not len(sol.nominal):
        raise InputError("this solution has no IMU-rate nominal: run with output at the IMU rate "
                         "(processing.pipeline.run(..., nominal=True))")
    t = np.ascontiguousarray(t, dtype=float)
    ep = sol.forward.time_s
    if len(ep) < 2 or len(sol.nominal) < 2:
        raise InputError(f"poses between epochs need two epochs and two IMU records: {len(ep)} and {len(sol.nominal)}")
    if len(t) and (t[0] < ep[0] - 1e-9 or t[-1] > ep[-1] + 1e-9):
        raise InputError(f"times {t[0]:.3f}..{t[-1]:.3f} s reach outside the solution ({ep[0]:.3f}..{ep[-1]:.3f} s)")
    if len(t) > 1 and np.any(np.diff(t) <= 0):
        raise InputError("the output times must increase")
    # a nominal row: time, then the state, as the first columns of an output row (read in place)
    assert ROW["time_s"].start == 0 and ROW["state"] == slice(1, 10)
    nominal = np.ascontiguousarray(sol.nominal[:, :10])
    fwd, sm, k, wk = _core.poses_at(t, np.ascontiguousarray(ep), _rows(sol.forward), _rows(sol.smoothed), nominal)
    k = k.astype(np.intp)

    def traj(x: np.ndarray, name: str) -> Trajectory:
        return Trajectory.from_rows(t, x, week=sol.forward.week, source=name)

    def lerp(a: np.ndarray) -> np.ndarray:
        return a[k] + (a[k + 1] - a[k]) * wk[:, None]

    def std(s: StateStd) -> StateStd:
        if not states:
            return s
        f = [getattr(s, n) for n in ("pos_ned_m", "vel_ned_m_s", "att_rpy_rad", "gyro_bias_rad_s",
                                     "accel_bias_m_s2", "gyro_scale", "accel_scale")]
        return StateStd(t, *map(lerp, f), source=s.source)

    def errs(e: ImuErrors) -> ImuErrors:
        if not states:
            return e
        f = [e.gyro_bias_rad_s, e.accel_bias_m_s2, e.gyro_scale, e.accel_scale]
        return ImuErrors(t, *map(lerp, f), source=e.source)

    return Passes(traj(fwd, "forward"), traj(sm, "smoothed"), std(sol.forward_std), std(sol.smoothed_std),
                  errs(sol.forward_imu_errors), errs(sol.smoothed_imu_errors))


def output_times(sol, imu_time_s: np.ndarray, rate: str | float) -> np.ndarray:
    """The IMU record times inside the solution, every one (``"imu"``) or every n-th for a
    rate in Hz that divides the IMU rate."""
    ep = sol.forward.time_s
    t = imu_time_s[(imu_time_s >= ep[0] - 1e-9) & (imu_time_s <= ep[-1] + 1e-9)]
    if rate == "imu":
        return t
    imu_hz = 1.0 / float(np.median(np.diff(imu_time_s)))
    rate = float(rate)
    step = imu_hz / rate
    if not rate > 0 or abs(step - round(step)) > 1e-6 * step:
        raise InputError(f"output rate {rate:g} Hz does not divide the IMU rate {imu_hz:.6g} Hz")
    return t[::int(round(step))]
