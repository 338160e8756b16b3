"""How late the GNSS fixes are stamped against the IMU clock, from the data: the lag that best
lines up the turn rate of the GNSS course with the yaw rate the gyros measure. A phone stamps
a fix when it is delivered and filters its course (measured on the city phone drive: 0.30 s),
and every 0.1 s of lag at 15 m/s puts the fixes 1.5 m behind the vehicle, which the filter
then fights with its velocity and heading.

The yaw rate is the body rate about the levelled down axis (gravity from the mean specific
force), averaged over one second like the course rate; the fit is the maximum of their
correlation over lags of +-1 s on a 10 ms grid, refined by a parabola. Where the drive turns
too little (correlation below 0.8) no lag is estimated and none applied, and that is said.

The lag is measured on the channel it corrects: the course of the positions (central
differences of the fixes), since the shift moves the positions. A receiver that also gives a
velocity filters it on its own (a phone's course lags its positions): that channel's lag is
found too, applied to the velocities alone (``shift_gnss``) and reported with the difference. A negative lag (fixes
stamped early) is applied and said as such. A score's withheld fixes are never seen: the
estimate takes the fixes that remain (``exclude``).
"""

from __future__ import annotations

import numpy as np

from landnav.types import GnssPositions, ImuIncrements

MIN_CORRELATION = 0.8
MAX_LAG_S = 1.0


def gnss_lag(imu: ImuIncrements, gnss: GnssPositions, speed_min_m_s: float = 3.0, channel: str = "positions",
             exclude: list[tuple[float, float]] | None = None) -> dict:
    """{"lag_s", "correlation", "fixes", "channel"}: the GNSS stamps are ``lag_s`` late on
    ``channel`` ("positions" or "velocity"; None if not found). Fixes stamped inside an
    ``exclude`` window, or within the search's reach (1 s) of one, are not used."""
    from landnav.processing.standstill import gnss_speed
    speed, course = gnss_speed(gnss, channel)
    t = gnss.time_s
    ok = np.isfinite(speed) & (np.nan_to_num(speed) > speed_min_m_s)
    for a, b in exclude or ():
        ok &= ~((t >= a - MAX_LAG_S) & (t < b + MAX_LAG_S))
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
        return {"lag_s": None, "correlation": None, "fixes": int(ok.sum()), "channel": channel,
                "why": "too few turning fixes"}
    r = rate[ok]
    # the fix at t shows what the IMU saw at t - lag: the yaw rate at every lag, once
    seen = np.stack([np.interp(t[ok] - lag, imu.time_s, w_d) for lag in lags])
    best, c_best, i = _best_lag(r, seen, lags)
    # the lag's std: a jackknife over blocks of consecutive fixes (the rate errors are
    # correlated over a second or so: single fixes would understate it)
    blocks = np.array_split(np.arange(len(r)), JACKKNIFE_BLOCKS)
    jk = np.array([_best_lag(np.delete(r, b), np.delete(seen, b, axis=1), lags)[0] for b in blocks])
    std = float(np.sqrt((len(jk) - 1) / len(jk) * np.sum((jk - jk.mean()) ** 2)))
    out = {"lag_s": best, "std_s": std, "correlation": c_best, "fixes": int(ok.sum()), "channel": channel,
           "stamped": "late" if best >= 0 else "early"}
    if c_best < MIN_CORRELATION or not 0 < i < len(lags) - 1:
        out |= {"lag_s": None, "std_s": None, "stamped": None,
                "why": f"correlation {c_best:.2f} below {MIN_CORRELATION} or at the end of the search"}
    return out


JACKKNIFE_BLOCKS = 10


def _best_lag(r: np.ndarray, seen: np.ndarray, lags: np.ndarray) -> tuple[float, float, int]:
    """The lag of the largest correlation of ``r`` with the rows of ``seen`` (refined by a
    parabola through its neighbours), that correlation and its index."""
    rc = r - r.mean()
    sc = seen - seen.mean(axis=1, keepdims=True)
    c = (sc @ rc) / np.sqrt(np.sum(sc * sc, axis=1) * (rc @ rc))
    i = int(np.argmax(c))
    best = float(lags[i])
    if 0 < i < len(lags) - 1:
        a, b, e = c[i - 1], c[i], c[i + 1]
        den = a - 2 * b + e
        if den < 0:
            best += (lags[1] - lags[0]) * 0.5 * (a - e) / den
    return best, float(c[i]), i


def lag_estimates(imu: ImuIncrements, gnss: GnssPositions, exclude: list[tuple[float, float]] | None = None) -> dict:
    """The positions' lag (:func:`gnss_lag`, the one applied) and, where the fixes carry a
    velocity, the velocity's lag and how much later it is (``velocity_minus_positions_s``)."""
    found = gnss_lag(imu, gnss, exclude=exclude)
    if gnss.v_n is not None:
        v = gnss_lag(imu, gnss, channel="velocity", exclude=exclude)
        found["velocity"] = v
        if found["lag_s"] is not None and v["lag_s"] is not None:
            found["velocity_minus_positions_s"] = v["lag_s"] - found["lag_s"]
    return found


def shift_gnss(gnss: GnssPositions, lag_s: float, velocity_lag_s: float | None = None) -> GnssPositions:
    """The fixes placed ``lag_s`` earlier (their true epochs when they are stamped that late).
    With ``velocity_lag_s`` the velocity channel is ``velocity_lag_s - lag_s`` later still: it
    is taken at each fix's true epoch by linear interpolation between the velocities around it
    (the nearer one where they are a gap apart or the epoch is past the ends)."""
    v = gnss.v_n
    if v is not None and velocity_lag_s is not None and velocity_lag_s != lag_s:
        t = gnss.time_s
        tv = t - (velocity_lag_s - lag_s)           # each velocity's epoch on the positions' axis
        j = np.clip(np.searchsorted(tv, t), 1, len(t) - 1)
        i = j - 1
        step = 1.5 * float(np.median(np.diff(t))) if len(t) > 1 else np.inf
        w = np.clip((t - tv[i]) / np.where(tv[j] > tv[i], tv[j] - tv[i], 1.0), 0.0, 1.0)
        w = np.where(tv[j] - tv[i] > step, np.round(w), w)
        v = v[i] * (1.0 - w)[:, None] + v[j] * w[:, None]
    return GnssPositions(gnss.time_s - lag_s, gnss.lat_rad, gnss.lon_rad, gnss.height_m, gnss.std_ned_m, v,
                         gnss.v_std_ned, gnss.source, gnss.lines)
