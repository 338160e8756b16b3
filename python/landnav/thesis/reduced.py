"""Full mode on a reduced sensor set: a unit with roll and pitch angle outputs, one yaw-rate
gyro and three accelerometers (the Crossbow RGA300CA of the 2004 study), through landnav's
GNSS/INS filter and smoother, so that the log thesis mode reads runs both ways.

How the missing gyros are handled: the roll and pitch channels are fed zero rates and the
vehicle's unsensed tilt rate becomes process noise (``inclinometer.tilt_rate_noise_deg_sqrt_h``).
The unit's angle outputs are attitude measurements. They are the accelerometers' levelling, so
a vehicle that accelerates tilts them by atan(a/g); they are used at standstill only by
default (``inclinometer.moving_std_deg`` = 0), where they are exact, and GNSS velocity and
the vehicle constraints carry the tilt in between.

Why the initialisation differs from :func:`landnav.preprocess.auto_align`: survey runs start
from rest and are short, so waiting for a fix faster than ``init.auto_speed_m_s`` would lose
the first run. The state starts at the first standstill's beginning instead, levelled by the
unit's angles, its heading from the DGPS track leaving the standstill carried back by the yaw
gyro (bias removed with the standstill's mean rate).
"""

from __future__ import annotations

import math

import numpy as np

from landnav.config import Config, with_overrides
from landnav.errors import InputError
from landnav.types import Inclinometer
from landnav.processing.integrate import Solution, process, stationary_mask
from landnav.io.gyroview import GyroviewLog, increments
from landnav.processing.standstill import drop_run_starts, runs_of
from landnav.types import GnssPositions, ImuIncrements
from landnav.units import DEG


def inclinometer(log: GyroviewLog, stationary: np.ndarray, cfg: Config) -> Inclinometer:
    """The angle outputs as measurements: at standstill once they have settled
    (``inclinometer.settle_s`` after the stop: the unit's own smoothing still carries the
    braking's tilt, 0.7 deg 1.5 s after a 2 m/s^2 stop with a 1 s time constant), and while
    moving only with ``moving_std_deg``."""
    i = cfg.values["inclinometer"]
    moving = i["moving_std_deg"] * DEG if i["moving_std_deg"] > 0 else np.inf
    settled = drop_run_starts(stationary, log.time_s, i["settle_s"])
    std = np.where(settled, i["std_deg"] * DEG, np.where(stationary, np.inf, moving))
    return Inclinometer(log.time_s, np.stack([log.roll_rad, log.pitch_rad], -1), np.stack([std, std], -1), log.source)


def _start_at_rest(log: GyroviewLog, imu: ImuIncrements, gnss: GnssPositions, stationary: np.ndarray,
                   cfg: Config) -> dict:
    """init.* overrides for a start at the first standstill (see the module docstring). The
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
    from landnav.sim.gnss import antenna_positions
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


def mounting_yaw_from(sol: Solution, speed_min_m_s: float = 2.0) -> float:
    """Mounting yaw (deg) of the unit on the vehicle: the direction of the smoothed velocity
    in the unit's axes, averaged where the vehicle moves faster than ``speed_min_m_s`` (a car
    moves along its own forward axis)."""
    tr = sol.smoothed
    fast = np.linalg.norm(tr.v_n[:, :2], axis=1) > speed_min_m_s
    if fast.sum() < 10:
        raise InputError(f"the mounting estimate needs motion faster than {speed_min_m_s:g} m/s", source=tr.source)
    from landnav import _core
    c_nb = _core.dcm_from_euler(np.ascontiguousarray(tr.rpy_rad[fast])).reshape(-1, 3, 3)
    v_b = np.einsum("kji,kj->ki", c_nb, tr.v_n[fast]).mean(axis=0)
    return math.degrees(math.atan2(v_b[1], v_b[0]))


# The vertical row of the non-holonomic constraint needs the unit's mounting pitch in the
# filter's own axes, and this unit levels itself with biased accelerometers (30 mg is 1.7 deg):
# the row would rotate the filter's pitch to an unknown mounting and wreck its gravity
# compensation whenever GNSS is missing (measured: 50 % distance errors on free runs). Its
# std is set this wide unless the configuration gives one.
NHC_VERTICAL_STD_M_S = 1e3


def process_log(log: GyroviewLog, gnss: GnssPositions, cfg: Config, setup: dict | None = None,
                week: int | None = None, nominal: bool = False) -> tuple[Solution, dict]:
    """The log through the filter and smoother (see the module docstring). With
    ``inclinometer.estimate_mounting``, a first pass without the non-holonomic constraint
    finds the unit's mounting yaw, and the second pass uses it. Returns the solution and the
    setup found (configuration overrides: mounting and initial state); give that ``setup``
    back to process other GNSS data of the same log alike (e.g. with fixes removed)."""
    imu = increments(log)
    # a ZUPT needs the filter's speed below a limit; without roll and pitch gyros the speed is
    # good to about 0.5 m/s only at the end of a stop, and a tighter limit locks ZUPTs out
    fixed = {"zupt": {"speed_max_m_s": cfg.get("inclinometer", "zupt_speed_max_m_s")}}
    if cfg.values["nhc"].get("vertical_std_m_s") is None:
        fixed["nhc"] = {"vertical_std_m_s": NHC_VERTICAL_STD_M_S}
    cfg = with_overrides(cfg, fixed, "reduced-set constraints")
    stationary = stationary_mask(imu, gnss, cfg)   # no setup key changes the standstill detector
    if setup is None:
        setup = {}
        if cfg.get("inclinometer", "estimate_mounting") and cfg.get("nhc", "enabled"):
            first, _ = process_log(log, gnss, with_overrides(cfg, {"nhc": {"enabled": False}, "inclinometer":
                                                                     {"estimate_mounting": False}}, "mounting pass"))
            roll, pitch, _ = cfg.get("vehicle", "mounting_rpy_deg")
            setup["vehicle"] = {"mounting_rpy_deg": [roll, pitch, mounting_yaw_from(first)]}
            cfg = with_overrides(cfg, setup, "estimated mounting")
        setup |= _start_at_rest(log, imu, gnss, stationary, cfg)
    cfg = with_overrides(cfg, setup, "reduced-set setup")
    sol = process(imu, gnss, cfg, week=week, inclinometer=inclinometer(log, stationary, cfg), stationary=stationary,
                  nominal=nominal)
    return sol, setup
