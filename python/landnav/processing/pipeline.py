"""One run from its inputs to a solution: the GNSS/INS filter for a full IMU, full mode on the
reduced sensor set for a Gyroview log, or the 2004 study's mechanization
(``processing.mechanization = "thesis"``)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from landnav.errors import InputError
from landnav.processing.integrate import Solution, process


def filter_run(run, cfg) -> Solution:
    """Forward filter and smoother over a run's inputs (landnav.io.formats.RunInputs)."""
    if run.gyroview is not None:
        from landnav.thesis.reduced import process_log
        sol, _setup = process_log(run.gyroview, run.gnss, cfg, week=run.week)
        return sol
    return process(run.imu, run.gnss, cfg, run.odometer, week=run.week)


def thesis_run(run, cfg) -> pd.DataFrame:
    """The study's mechanization of a Gyroview log: time, position and velocity in the local
    level frame of the start (x along the initial heading, y right, z down), yaw."""
    from landnav.thesis import mechanization as thesis
    from landnav.thesis.experiments import denoisers
    if run.gyroview is None:
        raise InputError("processing.mechanization = \"thesis\" needs a Gyroview log (the unit's roll and pitch "
                         "outputs): set input.imu_format = \"gyroview\"", source=run.imu.source)
    log = run.gyroview
    p = cfg.values["processing"]
    s = thesis.mechanize(log, denoise=denoisers(log.rate_hz)[p["thesis_denoiser"]], gain_m_s2=p["thesis_gain_m_s2"])
    return pd.DataFrame({"time_s": s.time_s, "x_m": s.pos_m[:, 0], "y_m": s.pos_m[:, 1], "z_m": s.pos_m[:, 2],
                         "vx_m_s": s.vel_m_s[:, 0], "vy_m_s": s.vel_m_s[:, 1], "vz_m_s": s.vel_m_s[:, 2],
                         "yaw_deg": np.degrees(s.yaw_rad)})
