"""Calibration from static positions and rotations: accelerometer bias, scale factor and
non-orthogonality from six orientations; gyro scale factor and bias from rotations of known
angle between static periods."""

from __future__ import annotations

import numpy as np

from landnav import _core
from landnav.errors import InputError
from landnav.processing.standstill import detect_stationary, runs_of
from landnav.types import ImuIncrements
from landnav.units import DEG


def six_position(imu: ImuIncrements, gravity_m_s2: float, min_static_s: float = 5.0) -> dict:
    """Accelerometer bias, scale factor and non-orthogonality from static periods in the six
    orientations (each axis up and down), found automatically.

    Model: ``f_measured = b + (I + M) f_true``, ``f_true = +-g`` along one axis per position;
    ``M`` has the scale-factor errors on its diagonal and the non-orthogonality off it.
    """
    still = detect_stationary(imu, None, 1.0, 0.05, 0.5 * DEG, 1.0, delay_s=0.5)
    dt = imu.dt_s
    groups: dict[tuple[int, int], list[np.ndarray]] = {}
    for a, b in runs_of(still):
        if dt[a:b].sum() < min_static_s:
            continue
        f = imu.dv_b[a:b].sum(axis=0) / dt[a:b].sum()
        ax = int(np.argmax(np.abs(f)))
        if abs(f[ax]) < 0.8 * gravity_m_s2:
            continue
        groups.setdefault((ax, int(np.sign(f[ax]))), []).append(f)
    missing = [f"{'+-'[s < 0]}{'xyz'[a]}" for a in range(3) for s in (1, -1) if (a, s) not in groups]
    if missing:
        raise InputError(f"six-position calibration: no static period of {min_static_s:g} s with the specific "
                         f"force along {', '.join(missing)}", source=imu.source)
    f_meas = np.array([np.mean(groups[(a, s)], axis=0) for a in range(3) for s in (1, -1)])
    f_true = np.array([s * gravity_m_s2 * np.eye(3)[a] for a in range(3) for s in (1, -1)])
    design = np.hstack([np.ones((6, 1)), f_true])
    coef, *_ = np.linalg.lstsq(design, f_meas, rcond=None)
    bias = coef[0]
    a_mat = coef[1:].T          # row i: f_meas_i = b_i + A_i . f_true
    resid = f_meas - design @ coef
    return {"bias_m_s2": bias, "scale": np.diag(a_mat) - 1.0, "misalignment": a_mat - np.diag(np.diag(a_mat)),
            "residual_m_s2": resid, "positions": {k: len(v) for k, v in groups.items()}}


def rotation_calibration(imu: ImuIncrements, angles_deg, min_static_s: float = 2.0) -> dict:
    """Gyro scale factor and bias from rotations of known angle between static periods (a rate
    table or careful manual turns). Each rotation is the span between two static periods; its
    axis is the one that turned most. Per axis, least squares on
    ``integrated angle = (1 + s) angle + b T``.
    """
    still = detect_stationary(imu, None, 1.0, 0.2, 0.3 * DEG, 1.0, delay_s=0.0)
    runs = [(a, b) for a, b in runs_of(still) if imu.dt_s[a:b].sum() >= min_static_s]
    spans = [(runs[i][1], runs[i + 1][0]) for i in range(len(runs) - 1)]
    angles = [float(a) for a in angles_deg]
    if len(spans) != len(angles):
        raise InputError(f"found {len(spans)} rotations between static periods, {len(angles)} angles given",
                         source=imu.source)
    rows: dict[int, list] = {}
    for (a, b), ang in zip(spans, angles):
        theta = imu.dtheta_b[a:b].sum(axis=0)
        ax = int(np.argmax(np.abs(theta)))
        rows.setdefault(ax, []).append((theta[ax], ang * DEG, imu.dt_s[a:b].sum()))
    out = {}
    for ax, r in rows.items():
        r = np.array(r)
        if len(r) < 2:
            raise InputError(f"axis {'xyz'[ax]}: one rotation cannot separate scale factor from bias; give two or "
                             "more (e.g. one each way)", source=imu.source)
        design = np.stack([r[:, 1], r[:, 2]], -1)
        (gain, bias), *_ = np.linalg.lstsq(design, r[:, 0], rcond=None)
        resid = r[:, 0] - design @ np.array([gain, bias])
        out["xyz"[ax]] = {"scale": gain - 1.0, "bias_rad_s": bias, "residual_deg": resid / DEG, "rotations": len(r)}
    return out


def six_position_at(imu: ImuIncrements, lat_deg: float, height_m: float) -> tuple[dict, float]:
    """:func:`six_position` with the normal gravity (m/s^2) of the site, which it returns too."""
    g = float(_core.normal_gravity(np.array([lat_deg * DEG]), np.array([height_m]))[0])
    return six_position(imu, g), g


