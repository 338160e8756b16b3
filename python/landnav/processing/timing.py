"""How late the GNSS fixes are stamped against the IMU clock, from the data: the lag that best
lines up the turn rate of the GNSS course with the yaw rate the gyros measure. A phone stamps
a fix when it is delivered and filters its course (measured on the city phone drive: 0.30 s),
and every 0.1 s of lag at 15 m/s puts the fixes 1.5 m behind the vehicle, which the filter
then fights with its velocity and heading.

The yaw rate is the body rate about the levelled down axis (gravity from the mean specific
force), averaged over one second like the course rate; the fit is the maximum of their
correlation over lags of +-1 s on a 10 ms grid, refined by a parabola. Where the drive turns
too little (correlation below 0.8) no lag is estimated and none applied, and that is said.
"""

from __future__ import annotations

import numpy as np

from landnav.types import GnssPositions, ImuIncrements

MIN_CORRELATION = 0.8
MAX_LAG_S = 1.0


def gnss_lag(imu: ImuIncrements, gnss: GnssPositions, speed_min_m_s: float = 3.0) -> dict:
    """{"lag_s", "correlation", "fixes"}: the GNSS stamps are ``lag_s`` late (None if not found)."""
    from landnav.processing.standstill import gnss_speed
    speed, course = gnss_speed(gnss)
    t = gnss.time_s
    ok = np.isfinite(speed) & (np.nan_to_num(speed) > speed_min_m_s)
    rate = np.gradient(np.unwrap(course), t)
    ok &= np.abs(rate) < 1.0
    ok[:1] = ok[-1:] = False
    steady = np.diff(t) < 1.5 * np.median(np.diff(t))          # no gap on either side of the fix
    ok &= np.r_[False, steady] & np.r_[steady, False]
    dt = imu.dt_s
    f = imu.dv_b.sum(axis=0)
    down = -f / np.linalg.norm(f)
    w_d = (imu.dtheta_b @ down) / dt
    n = max(1, int(round(1.0 / np.median(dt))))
    w_d = np.convolve(w_d, np.ones(n) / n, mode="same")
    lags = np.arange(-MAX_LAG_S, MAX_LAG_S + 1e-9, 0.01)
    # fixes far enough from the IMU's ends for every lag
    ok &= (t - MAX_LAG_S > imu.time_s[0] + 1) & (t + MAX_LAG_S < imu.time_s[-1] - 1)
    if ok.sum() < 30 or np.std(rate[ok]) < 1e-3:
        return {"lag_s": None, "correlation": None, "fixes": int(ok.sum()), "why": "too few turning fixes"}
    r = rate[ok]
    # the fix at t shows what the IMU saw at t - lag
    c = np.array([np.corrcoef(r, np.interp(t[ok] - lag, imu.time_s, w_d))[0, 1] for lag in lags])
    i = int(np.argmax(c))
    best = float(lags[i])
    if 0 < i < len(lags) - 1:
        a, b, e = c[i - 1], c[i], c[i + 1]
        den = a - 2 * b + e
        if den < 0:
            best += 0.01 * 0.5 * (a - e) / den
    out = {"lag_s": best, "correlation": float(c[i]), "fixes": int(ok.sum())}
    if c[i] < MIN_CORRELATION or not 0 < i < len(lags) - 1:
        out |= {"lag_s": None, "why": f"correlation {c[i]:.2f} below {MIN_CORRELATION} or at the end of the search"}
    return out


def shift_gnss(gnss: GnssPositions, lag_s: float) -> GnssPositions:
    """The fixes placed ``lag_s`` earlier (their true epochs when they are stamped that late)."""
    return GnssPositions(gnss.time_s - lag_s, gnss.lat_rad, gnss.lon_rad, gnss.height_m, gnss.std_ned_m, gnss.v_n,
                         gnss.v_std_ned, gnss.source, gnss.lines)
