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
"""

from __future__ import annotations

import numpy as np

from landnav.errors import InputError
from landnav.processing.states import ROW
from landnav.trajectory import ImuErrors, Passes, StateStd, Trajectory


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def _rows(tr: Trajectory) -> np.ndarray:
    """(n, 9): lat, lon, h, v_n, roll, pitch, yaw."""
    return np.column_stack([tr.lat_rad, tr.lon_rad, tr.height_m, tr.v_n, tr.rpy_rad])


def _diff(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    d = a - b
    d[:, 6:9] = _wrap(d[:, 6:9])
    return d


def _lerp_rows(a: np.ndarray, b: np.ndarray, w: np.ndarray) -> np.ndarray:
    out = a + (b - a) * w[:, None]
    out[:, 6:9] = a[:, 6:9] + _wrap(b[:, 6:9] - a[:, 6:9]) * w[:, None]
    return out


def at_times(sol, t: np.ndarray) -> Passes:
    """Both passes at the times ``t`` (s of week, increasing, inside the processed span)."""
    if sol.nominal is None or not len(sol.nominal):
        raise InputError("this solution has no IMU-rate nominal: run with output at the IMU rate "
                         "(processing.pipeline.run(..., nominal=True))")
    t = np.asarray(t, dtype=float)
    ep = sol.forward.time_s
    if len(t) and (t[0] < ep[0] - 1e-9 or t[-1] > ep[-1] + 1e-9):
        raise InputError(f"times {t[0]:.3f}..{t[-1]:.3f} s reach outside the solution ({ep[0]:.3f}..{ep[-1]:.3f} s)")
    if len(t) > 1 and np.any(np.diff(t) <= 0):
        raise InputError("the output times must increase")
    # a nominal row is laid out as the first columns of an output row: time, then the state
    nt, nx = sol.nominal[:, ROW["time_s"]][:, 0], sol.nominal[:, ROW["state"]]
    post, smo = _rows(sol.forward), _rows(sol.smoothed)
    # the epoch interval (t_k, t_k+1] of each time; a time on an epoch is that epoch
    k = np.clip(np.searchsorted(ep, t, side="left") - 1, 0, len(ep) - 2)
    on = np.isclose(t, ep[k + 1], rtol=0, atol=1e-9)
    first = np.isclose(t, ep[0], rtol=0, atol=1e-9)
    # forward: between the IMU-rate nominal states around t; left of the first one after the
    # epoch, the epoch's posterior
    i = np.clip(np.searchsorted(nt, t - 1e-9, side="left"), 1, len(nt) - 1)
    left_is_post = nt[i - 1] <= ep[k] + 1e-9
    t_left = np.where(left_is_post, ep[k], nt[i - 1])
    x_left = np.where(left_is_post[:, None], post[k], nx[i - 1])
    w = np.where(nt[i] > t_left, (t - t_left) / np.maximum(nt[i] - t_left, 1e-12), 1.0)
    fwd = _lerp_rows(x_left, nx[i], np.clip(w, 0.0, 1.0))
    # smoothed: the forward value plus the correction interpolated across the epoch interval
    j = np.searchsorted(nt, ep[k + 1] - 1e-9, side="left")       # the nominal at t_k+1, before its updates
    c_plus = _diff(smo[k], post[k])
    c_minus = _diff(smo[k + 1], nx[np.minimum(j, len(nt) - 1)])
    wk = (t - ep[k]) / (ep[k + 1] - ep[k])
    sm = fwd + c_plus + (c_minus - c_plus) * wk[:, None]
    sm[:, 6:9] = _wrap(sm[:, 6:9])
    # on an epoch: the epoch's own values (the forward posterior after its updates)
    fwd[on], sm[on] = post[k[on] + 1], smo[k[on] + 1]
    fwd[first], sm[first] = post[0], smo[0]
    wk_std = np.where(on, 1.0, wk)

    def traj(x: np.ndarray, name: str) -> Trajectory:
        return Trajectory(t, x[:, 0], x[:, 1], x[:, 2], x[:, 3:6], x[:, 6:9], week=sol.forward.week, source=name)

    def std(s: StateStd) -> StateStd:
        f = {n: getattr(s, n) for n in ("pos_ned_m", "vel_ned_m_s", "att_rpy_rad", "gyro_bias_rad_s",
                                        "accel_bias_m_s2", "gyro_scale", "accel_scale")}
        return StateStd(t, *(a[k] + (a[k + 1] - a[k]) * wk_std[:, None] for a in f.values()), source=s.source)

    def errs(e: ImuErrors) -> ImuErrors:
        f = [e.gyro_bias_rad_s, e.accel_bias_m_s2, e.gyro_scale, e.accel_scale]
        return ImuErrors(t, *(a[k] + (a[k + 1] - a[k]) * wk_std[:, None] for a in f), source=e.source)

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
