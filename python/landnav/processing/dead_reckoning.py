"""Thesis mode: the 2004 study's mechanization, reproduced as it was.

Accelerations in g have their mean removed (over the whole log by default: every survey run
was its own rest-to-rest log), are optionally denoised, multiplied by a constant gain of
9.8071 m/s^2, and rotated to the local level by the DCM of the Euler angles (roll and pitch
from the unit's own angle outputs, yaw integrated from the yaw-rate channel); then integrated
twice. No Earth rate, no Coriolis, no gravity model: the mean removal takes gravity out with
the bias. It exists to reproduce the study's tables and as the baseline landnav's filter beats.

:func:`solve` is the engine behind ``processing.mechanization = "thesis"``: the same
mechanization, placed on the Earth by full mode's own start (the unit's angles at the first
standstill, the heading from the DGPS track: :func:`landnav.processing.alignment.align_at_rest`),
as a :class:`~landnav.processing.integrate.Solution` like the filter's. The study has no
covariance and no smoother: the stds and IMU errors are NaN (no error figure), the smoothed pass
is the forward one, and no update is made (every epoch is free-inertial).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.integrate import cumulative_trapezoid

from landnav.config import Config, with_overrides
from landnav.errors import InputError
from landnav.io.gyroview import GyroviewLog, increments
from landnav.processing.integrate import Solution
from landnav.processing.preprocess import remove_bias
from landnav.types import GnssPositions
from landnav.units import DEG, G0_M_S2

THESIS_GAIN_M_S2 = 9.8071


@dataclass
class LocalTrack:
    """Positions and velocities in the local level frame of the start (x along the initial
    heading, y to its right, z down), and the integrated yaw."""

    time_s: np.ndarray
    pos_m: np.ndarray
    vel_m_s: np.ndarray
    yaw_rad: np.ndarray


def mechanize(log: GyroviewLog, denoise: Callable[[np.ndarray], np.ndarray] | None = None,
              gain_m_s2: float = THESIS_GAIN_M_S2, bias_window: slice | None | bool = None,
              remove_yaw_rate_bias: bool = True) -> LocalTrack:
    """The study's pipeline. ``bias_window``: samples whose mean is the bias (default the whole
    log; ``False`` keeps the raw values); ``denoise`` a function of an (n, k) array."""
    a_g = log.f_b / G0_M_S2
    r = log.yaw_rate_rad_s.copy()
    if bias_window is not False:
        w = bias_window if isinstance(bias_window, slice) else None
        a_g = remove_bias(a_g, w)
        if remove_yaw_rate_bias:
            r = remove_bias(r, w)
    if denoise is not None:
        a_g = denoise(a_g)
    a = a_g * gain_m_s2
    t = log.time_s
    yaw = cumulative_trapezoid(r, t, initial=0.0)
    cr, sr = np.cos(log.roll_rad), np.sin(log.roll_rad)
    cp, sp = np.cos(log.pitch_rad), np.sin(log.pitch_rad)
    cy, sy = np.cos(yaw), np.sin(yaw)
    # C_nb = Rz(yaw) Ry(pitch) Rx(roll), applied row by row without building n 3x3 matrices
    ax, ay, az = a[:, 0], a[:, 1], a[:, 2]
    level = np.stack([
        cp * cy * ax + (sr * sp * cy - cr * sy) * ay + (cr * sp * cy + sr * sy) * az,
        cp * sy * ax + (sr * sp * sy + cr * cy) * ay + (cr * sp * sy - sr * cy) * az,
        -sp * ax + sr * cp * ay + cr * cp * az,
    ], -1)
    v = cumulative_trapezoid(level, t, axis=0, initial=0.0)
    p = cumulative_trapezoid(v, t, axis=0, initial=0.0)
    return LocalTrack(t, p, v, yaw)


def solve(log: GyroviewLog, gnss: GnssPositions, cfg: Config, week: int | None = None) -> Solution:
    """The study's mechanization of ``log`` (``input.start_s``..``input.end_s`` if set, the bias
    the mean of that span) with the configuration's denoiser and gain, as a solution placed by
    full mode's start (see the module docstring). The mounting is the configured one ("auto":
    none, as the study took the unit to be aligned with the car)."""
    import time

    import pymap3d

    from landnav.processing.alignment import align_at_rest
    from landnav.processing.integrate import stationary_mask
    from landnav.processing.preprocess import denoisers
    from landnav.processing.updates import Updates
    from landnav.trajectory import ImuErrors, NavState, StateStd, Trajectory
    tic = time.perf_counter()
    log = _span(log, cfg.get("input", "start_s"), cfg.get("input", "end_s"))
    p = cfg.values["processing"]
    if cfg.get("vehicle", "mounting_rpy_deg") == "auto":
        cfg = with_overrides(cfg, {"vehicle": {"mounting_rpy_deg": [0.0, 0.0, 0.0]}}, "thesis mode: no mounting")
    s = mechanize(log, denoise=denoisers(log.rate_hz)[p["thesis_denoiser"]], gain_m_s2=p["thesis_gain_m_s2"])
    imu = increments(log)
    # the rest as the unit sees it: each of the study's runs began at rest (a run cut from a
    # log holds 5 s of it), where 1 Hz DGPS speed noise would hide a short standstill
    stationary = stationary_mask(imu, None, cfg)
    found = align_at_rest(log, imu, gnss, stationary, cfg)
    init, t0 = found["init"], found["input"]["start_s"]
    k0 = int(np.searchsorted(s.time_s, t0 - 1e-9))
    lat_deg, lon_deg, h0 = init["position_deg_deg_m"]
    lat0, lon0 = lat_deg * DEG, lon_deg * DEG
    # the study's frame (x along the unit's heading at the log's start) turned so that the
    # start's heading is full mode's, and moved so that the start is its position
    psi0 = init["attitude_rpy_deg"][2] * DEG - float(s.yaw_rad[k0])
    c, si = np.cos(psi0), np.sin(psi0)
    turn = np.array([[c, -si, 0.0], [si, c, 0.0], [0.0, 0.0, 1.0]])
    ned = (s.pos_m - s.pos_m[k0]) @ turn.T
    lat, lon, h = pymap3d.ned2geodetic(ned[:, 0], ned[:, 1], ned[:, 2], lat0, lon0, h0, deg=False)
    yaw = np.remainder(psi0 + s.yaw_rad + np.pi, 2 * np.pi) - np.pi
    rows = np.column_stack([lat, lon, h, s.vel_m_s @ turn.T, log.roll_rad, log.pitch_rad, yaw])
    traj = Trajectory.from_rows(s.time_s, rows, week=week, source="thesis mechanization")
    n = len(traj)
    nan = np.full((n, 3), np.nan)
    std = StateStd(s.time_s, *[nan] * 7, source="thesis mechanization: no covariance")
    errs = ImuErrors(s.time_s, *[nan] * 4, source="thesis mechanization: no IMU error states")
    none = Updates.empty()
    initial = NavState(float(s.time_s[k0]), float(lat[k0]), float(lon[k0]), float(h[k0]), rows[k0, 3:6], rows[k0, 6:9])
    alignment = {"from": "the first standstill and the DGPS track (processing/alignment.py align_at_rest)",
                 "study_frame_heading_deg": float(np.degrees(psi0)), "study_frame_origin_s": float(s.time_s[k0]),
                 "mounting_rpy_deg": list(cfg.get("vehicle", "mounting_rpy_deg")),
                 "position_std_ned_m": init["position_std_ned_m"], "attitude_std_rpy_deg": init["attitude_std_rpy_deg"]}
    return Solution(traj, traj, std, std, errs, errs, none, initial, float(np.mean(stationary)),
                    {"thesis_mechanization": time.perf_counter() - tic}, alignment=alignment,
                    nominal=np.column_stack([s.time_s, rows]))


def study_frame(sol: Solution, alignment: dict | None = None) -> np.ndarray:
    """(n, 3): a thesis-mode solution's forward positions in the study's frame (x along the
    unit's heading at the log's start, y right, z down; m), from the start :func:`solve` placed
    (``alignment``: summary.json's ``initial_state.alignment``, for a results folder read back)."""
    import pymap3d
    a = sol.alignment if alignment is None else alignment
    f = sol.forward
    i = int(np.searchsorted(f.time_s, a["study_frame_origin_s"] - 1e-9))
    ned = np.column_stack(pymap3d.geodetic2ned(f.lat_rad, f.lon_rad, f.height_m, f.lat_rad[i], f.lon_rad[i],
                                               f.height_m[i], deg=False))
    c, s = np.cos(a["study_frame_heading_deg"] * DEG), np.sin(a["study_frame_heading_deg"] * DEG)
    local = ned @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return local - local[0]


def _span(log: GyroviewLog, start_s: float, end_s: float) -> GyroviewLog:
    """The log's samples between ``start_s`` and ``end_s`` (0: the log's own start or end)."""
    piece = log.between(start_s if start_s > 0 else -np.inf, end_s if end_s > 0 else np.inf)
    if len(piece) < 10:
        raise InputError(f"fewer than 10 Gyroview samples between input.start_s {start_s:g} and input.end_s "
                         f"{end_s:g} s", source=log.source)
    return piece
