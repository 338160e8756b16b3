"""Thesis mode: the 2004 study's mechanization, reproduced as it was.

Accelerations in g have their mean removed (over the whole log by default: every survey run
was its own rest-to-rest log), are optionally denoised, multiplied by a constant gain of
9.8071 m/s^2, and rotated to the local level by the DCM of the Euler angles (roll and pitch
from the unit's own angle outputs, yaw integrated from the yaw-rate channel); then integrated
twice. No Earth rate, no Coriolis, no gravity model: the mean removal takes gravity out with
the bias. It exists to reproduce the study's tables and as the baseline landnav's filter beats.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.integrate import cumulative_trapezoid

from landnav.io.gyroview import GyroviewLog
from landnav.processing.preprocess import remove_bias
from landnav.units import G0_M_S2

THESIS_GAIN_M_S2 = 9.8071


@dataclass
class ThesisSolution:
    """Positions and velocities in the local level frame of the start (x along the initial
    heading, y to its right, z down), and the integrated yaw."""

    time_s: np.ndarray
    pos_m: np.ndarray
    vel_m_s: np.ndarray
    yaw_rad: np.ndarray


def mechanize(log: GyroviewLog, denoise: Callable[[np.ndarray], np.ndarray] | None = None,
              gain_m_s2: float = THESIS_GAIN_M_S2, bias_window: slice | None | bool = None,
              remove_yaw_rate_bias: bool = True) -> ThesisSolution:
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
    return ThesisSolution(t, p, v, yaw)
