"""Full mode on a reduced sensor set: a unit with roll and pitch angle outputs, one yaw-rate
gyro and three accelerometers (the Crossbow RGA300CA of the 2004 study), through landnav's
GNSS/INS filter and smoother, so that the log thesis mode reads runs both ways.

How the missing gyros are handled: the roll and pitch channels are fed zero rates and the
vehicle's unsensed tilt rate becomes process noise (``inclinometer.tilt_rate_noise_deg_sqrt_h``).
The unit's angle outputs are attitude measurements. They are the accelerometers' levelling, so
a vehicle that accelerates tilts them by atan(a/g); they are used at standstill only by
default (``inclinometer.moving_std_deg`` = 0), where they are exact, and GNSS velocity and
the vehicle constraints carry the tilt in between.

The start is :func:`landnav.processing.alignment.align_at_rest` (a survey run starts at rest and
is short), the mounting yaw :func:`landnav.processing.mounting.yaw_from_velocity`.
"""

from __future__ import annotations


import numpy as np

from landnav.config import Config, with_overrides
from landnav.io.gyroview import GyroviewLog, increments
from landnav.processing.alignment import align_at_rest
from landnav.processing.integrate import Solution, process, stationary_mask
from landnav.processing.mounting import yaw_from_velocity
from landnav.processing.standstill import drop_run_starts
from landnav.types import GnssPositions, Inclinometer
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
            setup["vehicle"] = {"mounting_rpy_deg": [roll, pitch, yaw_from_velocity(first.smoothed)]}
            cfg = with_overrides(cfg, setup, "estimated mounting")
        setup |= align_at_rest(log, imu, gnss, stationary, cfg)
    cfg = with_overrides(cfg, setup, "reduced-set setup")
    sol = process(imu, gnss, cfg, week=week, inclinometer=inclinometer(log, stationary, cfg), stationary=stationary,
                  nominal=nominal)
    return sol, setup
