"""The automatic initial alignment, from the data (``init.mode = "auto"``).

``init.heading_from = "track"`` (the default) starts at the first fix, whatever the speed:

- roll and pitch from gravity: the mean specific force of the standstill holding the first fix
  (0.5 deg std), or of the second around it when the vehicle is already moving (3 deg);
- the heading from the GNSS track: the chords from the start to the fixes from
  ``max(init.track_min_m, 10 sigma)`` away out to five times that (at most 10 s more). A
  vehicle moves along its own heading, so a chord is the sum of the fix-to-fix steps turned by
  the heading changes the gyros measured since the start; its direction less the direction of
  that sum is the heading at the start, for any path shape (a steady turn's chord, the classic
  case, points along the heading at the middle of the arc). The chords' headings are averaged
  with weights of their length squared; chords end before the gyros have turned 10 deg (the
  noisy steps' lengths would weigh a longer path's parts wrongly). The gyros are not integrated through standstills: a
  standing car does not turn. The std is that of a direction from fixes of std sigma over those
  chords (the start, a standstill's mean fix, counted once), with the gyro bias's turn over the
  moving time added;
- position from the first fix (the standstill's mean fix where it stands), velocity zero at a
  standstill, else the GNSS velocity or the fixes' differences.

So cm-level fixes give a heading after a metre, and a tractor at 2 m/s starts at its first fix;
the smoother carries what the filter settles on back to the start.

``"course"`` is the older way: wait for a fix faster than ``init.auto_speed_m_s`` and take its
course over ground as the heading, discarding the data before it.
"""

from __future__ import annotations

import math

import numpy as np

from landnav import _core
from landnav.config import Config
from landnav.errors import InputError
from landnav.io.gyroview import GyroviewLog
from landnav.processing.standstill import gnss_speed, runs_of
from landnav.types import GnssPositions, ImuIncrements, NavState
from landnav.units import DEG

REST_SLACK_S = 2.5


def _level(imu: ImuIncrements, sl: slice) -> tuple[float, float]:
    f = imu.dv_b[sl].sum(axis=0) / imu.dt_s[sl].sum()
    return math.atan2(-f[1], -f[2]), math.atan2(f[0], math.hypot(f[1], f[2]))


def heading_offset(roll: float, pitch: float, mounting_rpy_rad) -> float:
    """How far the vehicle's heading lies clockwise of the IMU's yaw: the bearing of the
    vehicle's forward axis in the IMU's levelled axes (the mounting's yaw for a small tilt; a
    phone on its side needs the whole rotation)."""
    c_bv = _core.dcm_from_euler(np.array([list(mounting_rpy_rad)])).reshape(3, 3)
    level = _core.dcm_from_euler(np.array([[roll, pitch, 0.0]])).reshape(3, 3)
    x = level @ c_bv[:, 0]
    return math.atan2(x[1], x[0])


def _state(imu: ImuIncrements, gnss: GnssPositions, k: int, g: int, rpy: list[float], v: np.ndarray,
           lever_b: np.ndarray, pos: tuple[float, float, float] | None = None) -> NavState:
    """The state at IMU record ``k``: the antenna fix ``g`` (or ``pos``) moved to the IMU."""
    lat0, lon0, h0 = pos if pos is not None else (gnss.lat_rad[g], gnss.lon_rad[g], gnss.height_m[g])
    c_nb = _core.dcm_from_euler(np.array([rpy])).reshape(3, 3)
    l_n = c_nb @ lever_b
    rm, rn = (float(x[0]) for x in _core.radii(np.array([lat0])))
    lat = lat0 - l_n[0] / (rm + h0)
    lon = lon0 - l_n[1] / ((rn + h0) * math.cos(lat))
    yaw = (rpy[2] + math.pi) % (2 * math.pi) - math.pi
    return NavState(float(imu.time_s[k]), float(lat), float(lon), float(h0 + l_n[2]), v,
                    np.array([rpy[0], rpy[1], yaw]), source="automatic initialisation")


def align_course(imu: ImuIncrements, gnss: GnssPositions, stationary: np.ndarray, speed_min: float,
                 lever_b: np.ndarray, mounting_rpy_rad) -> tuple[NavState, np.ndarray, dict]:
    """``init.heading_from = "course"`` (see the module docstring)."""
    speed, course = gnss_speed(gnss)
    fast = np.flatnonzero(np.nan_to_num(speed) > speed_min)
    if not len(fast):
        raise InputError(f"automatic initialisation: GNSS speed never exceeds {speed_min:g} m/s, so the heading "
                         "cannot be found; give init.mode = \"config\" with the attitude", source=gnss.source)
    g = int(fast[0])
    k = int(np.argmin(np.abs(imu.time_s - gnss.time_s[g])))
    still = np.flatnonzero(stationary[:k])
    if len(still) >= 1.0 / np.median(imu.dt_s):
        first = still[: np.argmax(np.diff(np.r_[still, still[-1] + 2]) > 1) + 1]
        roll, pitch = _level(imu, first)
        att_std = np.array([0.5, 0.5, 0.0]) * DEG
    else:
        roll, pitch = 0.0, 0.0
        att_std = np.array([3.0, 3.0, 0.0]) * DEG
    sig_h = float(np.hypot(*gnss.std_ned_m[g, :2]))
    att_std[2] = max(1.0 * DEG, math.atan2(2.0 * sig_h, speed[g]))
    v = gnss.v_n[g].copy() if gnss.v_n is not None else np.array([speed[g] * math.cos(course[g]),
                                                                    speed[g] * math.sin(course[g]), 0.0])
    state = _state(imu, gnss, k, [roll, pitch, course[g] - heading_offset(roll, pitch, mounting_rpy_rad)], v, lever_b)
    return state, att_std, {"heading_from": "course", "speed_m_s": float(speed[g])}


def align_track(imu: ImuIncrements, gnss: GnssPositions, stationary: np.ndarray, min_chord_m: float,
                lever_b: np.ndarray, mounting_rpy_rad, gyro_bias_std_rad_s: float) -> tuple[NavState, np.ndarray, dict]:
    """``init.heading_from = "track"`` (see the module docstring). Returns the state, the
    attitude std (rad) and what was found."""
    import pymap3d
    t_imu = imu.time_s
    inside = np.flatnonzero((gnss.time_s >= t_imu[0]) & (gnss.time_s < t_imu[-1]))
    if not len(inside):
        raise InputError("automatic initialisation: no GNSS fix within the IMU's span", source=gnss.source)
    g0 = int(inside[0])
    k0 = int(np.argmin(np.abs(t_imu - gnss.time_s[g0])))
    # the standstill holding the first fix, or one the detector starts just after it (its
    # centred window and onset delay leave the first seconds of a log unflagged)
    rest = next(((a, b) for a, b in runs_of(stationary) if b > k0 and t_imu[a] - t_imu[k0] <= REST_SLACK_S), None)
    at_rest = rest is not None and t_imu[rest[1] - 1] - t_imu[rest[0]] >= 1.0
    if at_rest:
        assert rest is not None
        roll, pitch = _level(imu, slice(*rest))
        att_std = np.array([0.5, 0.5, 0.0]) * DEG
        at = (gnss.time_s >= t_imu[rest[0]]) & (gnss.time_s <= t_imu[rest[1] - 1]) & (np.arange(len(gnss)) >= g0)
        at[g0] = True
        w = 1.0 / np.sum(gnss.std_ned_m[at, :2] ** 2, axis=1)
        start = tuple(float(np.sum(x[at] * w) / w.sum()) for x in (gnss.lat_rad, gnss.lon_rad, gnss.height_m))
        moving_from, n_start = int(np.flatnonzero(at)[-1]), int(at.sum())
    else:
        n = max(2, int(round(0.5 / np.median(imu.dt_s))))
        roll, pitch = _level(imu, slice(max(k0 - n, 0), k0 + n))
        att_std = np.array([3.0, 3.0, 0.0]) * DEG
        start, moving_from = (float(gnss.lat_rad[g0]), float(gnss.lon_rad[g0]), float(gnss.height_m[g0])), g0
        n_start = 1
    sig_h = float(np.median(np.hypot(gnss.std_ned_m[g0:g0 + 30, 0], gnss.std_ned_m[g0:g0 + 30, 1]))) / math.sqrt(2)
    need = max(min_chord_m, 10.0 * sig_h)
    n, e, _d = pymap3d.geodetic2ned(gnss.lat_rad, gnss.lon_rad, gnss.height_m, *start, deg=False)
    away = np.flatnonzero((np.hypot(n, e) >= need) & (np.arange(len(gnss)) > moving_from))
    if not len(away):
        raise InputError(f"automatic initialisation: the vehicle never moves {need:.2f} m (max(init.track_min_m, "
                         "10 sigma of the fixes)) from its start, so the heading cannot be found; give init.mode = "
                         "\"config\" with the attitude", source=gnss.source)
    # every fix from the first far enough out to 5x that distance (or 10 s on) ends a chord; their
    # headings are averaged with weights of the chord's length squared (independent end fixes)
    g1 = int(away[0])
    far = away[(np.hypot(n[away], e[away]) <= 5 * need) & (gnss.time_s[away] <= gnss.time_s[g1] + 10.0)]
    ends = far if len(far) else away[:1]
    g_last = int(ends[-1])
    c_nb = _core.dcm_from_euler(np.array([[roll, pitch, 0.0]])).reshape(3, 3)
    down_b = c_nb.T @ np.array([0.0, 0.0, 1.0])
    k1 = int(np.searchsorted(t_imu, gnss.time_s[g_last]))
    # the heading change since the start from the gyros about the levelled down axis
    turn = np.where(stationary[k0:k1 + 1], 0.0, imu.dtheta_b[k0:k1 + 1] @ down_b)
    psi = np.concatenate([[0.0], np.cumsum(turn[1:])])
    tk = t_imu[k0:k1 + 1]
    seg = np.arange(moving_from, g_last + 1)
    steps = np.hypot(np.diff(n[seg]), np.diff(e[seg]))
    mid = 0.5 * (gnss.time_s[seg[1:]] + gnss.time_s[seg[:-1]])
    shape = np.concatenate([[0.0], np.cumsum(steps * np.exp(1j * np.interp(mid, tk, psi)))])[ends - moving_from]
    # past a turn the noisy steps' lengths would weigh the path's parts wrongly: chords end
    # before the gyros have turned 10 deg (the first always counts)
    straight = np.abs(np.interp(gnss.time_s[ends], tk, psi)) < 10 * DEG
    straight[0] = True
    ends, shape = ends[straight], shape[straight]
    lengths = np.hypot(n[ends], e[ends])
    each = np.arctan2(e[ends], n[ends]) - np.angle(shape)
    heading = float(np.angle(np.sum(lengths ** 2 * np.exp(1j * each))))
    length = float(lengths.max())
    track_std = sig_h * math.sqrt(1.0 / (n_start * float(np.mean(lengths ** 2))) + 1.0 / float(np.sum(lengths ** 2)))
    moving_s = float(np.sum(~stationary[k0:k1 + 1]) * np.median(imu.dt_s))
    att_std[2] = math.hypot(track_std, gyro_bias_std_rad_s * moving_s) + 0.2 * DEG
    if at_rest:
        v = np.zeros(3)
    elif gnss.v_n is not None:
        v = gnss.v_n[g0].copy()
    else:
        speed, course = gnss_speed(gnss)
        v = np.array([np.nan_to_num(speed[g0]) * math.cos(heading), np.nan_to_num(speed[g0]) * math.sin(heading), 0.0])
    state = _state(imu, gnss, k0, g0, [roll, pitch, heading - heading_offset(roll, pitch, mounting_rpy_rad)], v, lever_b,
                   start if at_rest else None)
    found = {"heading_from": "track", "chord_m": length, "chord_end_s": float(gnss.time_s[g_last]), "chords": int(len(ends)),
             "turned_deg": float(psi[-1] / DEG), "heading_std_deg": float(att_std[2] / DEG),
             "at_rest": at_rest}
    return state, att_std, found


def align_at_rest(log: GyroviewLog, imu: ImuIncrements, gnss: GnssPositions, stationary: np.ndarray,
                  cfg: Config) -> dict:
    """init.* overrides for a unit with roll and pitch outputs (a Gyroview log) that starts at
    rest: the state at the first standstill's beginning, levelled by the unit's angles (survey
    runs start from rest and are short: waiting for a fix faster than ``init.auto_speed_m_s``
    would lose the first run). The
    heading is the direction from the standstill's mean fix to the first fix 10 sigma (and at
    least 5 m) away from it, less half the yaw-gyro turn between (the chord of a steady turn
    points along the mean heading); its std follows from the fix noise over that distance."""
    import pymap3d
    rests = [(a, b) for a, b in runs_of(stationary) if log.time_s[b - 1] - log.time_s[a] >= 2.0]
    if not rests:
        raise InputError("the reduced-set start needs a standstill of 2 s", source=log.source)
    a, b = rests[0]
    t0, t1 = float(log.time_s[a]), float(log.time_s[b - 1])
    at = (gnss.time_s >= t0) & (gnss.time_s <= t1)
    if not at.any():
        raise InputError(f"no GNSS fix during the first standstill ({t0:.1f}..{t1:.1f} s)", source=gnss.source)
    lat0, lon0, h0 = gnss.lat_rad[at].mean(), gnss.lon_rad[at].mean(), gnss.height_m[at].mean()
    n, e, _d = pymap3d.geodetic2ned(gnss.lat_rad, gnss.lon_rad, gnss.height_m, lat0, lon0, h0, deg=False)
    sig_h = float(np.median(np.hypot(gnss.std_ned_m[:, 0], gnss.std_ned_m[:, 1])))
    away = np.flatnonzero((np.hypot(n, e) > max(5.0, 10.0 * sig_h)) & (gnss.time_s > t1))
    if not len(away):
        raise InputError(f"the vehicle never moves {max(5.0, 10.0 * sig_h):.0f} m from its first standstill: "
                         "no heading for the start", source=gnss.source)
    g = int(away[0])
    k = int(np.searchsorted(log.time_s, gnss.time_s[g]))
    bias = float(log.yaw_rate_rad_s[a:b].mean())
    turned = float(np.sum((log.yaw_rate_rad_s[a + 1:k + 1] - bias) * np.diff(log.time_s[a:k + 1])))
    k1 = int(np.searchsorted(log.time_s, t1))
    turned_moving = float(np.sum((log.yaw_rate_rad_s[k1 + 1:k + 1] - bias) * np.diff(log.time_s[k1:k + 1])))
    chord = math.atan2(e[g], n[g])
    yaw = chord - cfg.get("vehicle", "mounting_rpy_deg")[2] * DEG - (turned - turned_moving) - turned_moving / 2
    yaw_std = math.degrees(2.0 * sig_h / math.hypot(n[g], e[g])) + abs(turned_moving) / DEG / 2 + 0.5
    roll, pitch = float(log.roll_rad[a:b].mean()), float(log.pitch_rad[a:b].mean())
    # the antenna mean over the standstill, moved to the IMU by the lever arm
    from landnav.geometry import antenna_positions
    lever = -np.asarray(cfg.get("gnss", "lever_arm_frd_m"), dtype=float)
    la, lo, h = antenna_positions(np.array([lat0]), np.array([lon0]), np.array([h0]), np.array([[roll, pitch, yaw]]),
                                  lever)
    n_fix = int(at.sum())
    pos_std = [float(s) / math.sqrt(n_fix) * 2 + 0.05 for s in np.median(gnss.std_ned_m[at], axis=0)]
    bg = [cfg.get("inclinometer", "unsensed_gyro_bias_std_deg_h")] * 2 + [cfg.get("imu_noise", "gyro_bias_std_deg_h")[2]]
    return {"init": {"mode": "config", "position_deg_deg_m": [float(la[0]) / DEG, float(lo[0]) / DEG, float(h[0])],
                     "velocity_ned_m_s": [0.0, 0.0, 0.0],
                     "attitude_rpy_deg": [roll / DEG, pitch / DEG, math.degrees(math.remainder(yaw, 2 * math.pi))],
                     "position_std_ned_m": pos_std, "velocity_std_ned_m_s": [0.05] * 3,
                     "attitude_std_rpy_deg": [0.5, 0.5, yaw_std], "gyro_bias_std_deg_h": bg,
                     "gyro_bias_deg_h": [0.0, 0.0, bias / DEG * 3600.0]},
            "input": {"start_s": t0, "imu_rate_hz": 1.0 / imu.nominal_dt_s}}
