"""Calibration from static positions and rotations: accelerometer bias, scale factor and
non-orthogonality from six orientations; gyro scale factor and bias from rotations of known
angle between static periods."""

from __future__ import annotations

from dataclasses import dataclass, field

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
    ``M`` has the scale-factor errors on its diagonal and the non-orthogonality off it. The
    standard errors (``*_se``) follow from each position's time and the velocity random walk
    measured in the static samples (white noise; a bias that drifts between positions is not
    in them).
    """
    still = detect_stationary(imu, None, 1.0, 0.05, 0.5 * DEG, 1.0, delay_s=0.5)
    dt = imu.dt_s
    groups: dict[tuple[int, int], list[tuple[np.ndarray, float]]] = {}
    sq, n_sq = np.zeros(3), 0
    long_runs = [(a, b) for a, b in runs_of(still) if dt[a:b].sum() >= min_static_s]
    # the runs' insides: their edges can still hold the start or end of a turn
    for a, b in shrink(long_runs, int(round(0.5 / float(np.median(dt))))):
        f = imu.dv_b[a:b].sum(axis=0) / dt[a:b].sum()
        ax = int(np.argmax(np.abs(f)))
        if abs(f[ax]) < 0.8 * gravity_m_s2:
            continue
        groups.setdefault((ax, int(np.sign(f[ax]))), []).append((f, float(dt[a:b].sum())))
        # the noise by first differences: a slow drift must not count as white noise
        fs = imu.dv_b[a:b] / dt[a:b, None]
        sq += (np.diff(fs, axis=0) ** 2).sum(axis=0) / 2.0
        n_sq += len(fs) - 1
    missing = [f"{'+-'[s < 0]}{'xyz'[a]}" for a in range(3) for s in (1, -1) if (a, s) not in groups]
    if missing:
        raise InputError(f"six-position calibration: no static period of {min_static_s:g} s with the specific "
                         f"force along {', '.join(missing)}", source=imu.source)
    keys = [(a, sg) for a in range(3) for sg in (1, -1)]
    f_meas = np.array([np.average([g[0] for g in groups[k]], axis=0, weights=[g[1] for g in groups[k]]) for k in keys])
    t_pos = np.array([sum(g[1] for g in groups[k]) for k in keys])
    f_true = np.array([sg * gravity_m_s2 * np.eye(3)[a] for a, sg in keys])
    design = np.hstack([np.ones((6, 1)), f_true])
    coef, *_ = np.linalg.lstsq(design, f_meas, rcond=None)
    bias = coef[0]
    a_mat = coef[1:].T          # row i: f_meas_i = b_i + A_i . f_true
    resid = f_meas - design @ coef
    # standard errors: each position's mean has the variance of white noise over its time,
    # VRW^2 / T, with the VRW of each axis from the static samples themselves
    vrw = np.sqrt(sq / max(n_sq, 1) * float(np.median(dt)))
    cov_unit = np.linalg.inv(design.T @ (design * t_pos[:, None]))     # (D^T W D)^-1, W = T / VRW^2, VRW = 1
    se = np.sqrt(np.outer(np.diag(cov_unit), vrw ** 2))                # (4 coefficients, 3 axes)
    a_se = se[1:].T
    return {"bias_m_s2": bias, "scale": np.diag(a_mat) - 1.0, "misalignment": a_mat - np.diag(np.diag(a_mat)),
            "bias_se_m_s2": se[0], "scale_se": np.diag(a_se), "misalignment_se": a_se - np.diag(np.diag(a_se)),
            "vrw_m_s_sqrt_s": vrw, "residual_m_s2": resid, "positions": {k: len(v) for k, v in groups.items()}}


@dataclass
class ScaleBiasFit:
    """A gyro's scale-factor error and bias from rotations of known angle and rests, with
    their standard errors (1 sigma) and correlation."""

    scale: float                  # ratio (1e-6 = 1 ppm)
    bias_rad_s: float
    scale_se: float
    bias_se_rad_s: float
    correlation: float
    arw_rad_sqrt_s: float         # the rate noise (angle random walk) the errors are scaled by
    residual_rad: np.ndarray      # per rotation: integrated minus fitted angle
    rest_s: float                 # total length of the rests used as bias observations
    warnings: list[str] = field(default_factory=list)


def fit_scale_and_bias(rot_raw_rad, rot_angle_rad, rot_t_s, rest_raw_rad, rest_t_s,
                       arw_rad_sqrt_s: float | None = None) -> ScaleBiasFit:
    """Weighted least squares of ``raw = (1 + s) angle + b T`` over the rotations and
    ``raw = b T`` over the rests (each a span of T seconds whose rate was integrated to ``raw``).

    Why the rests: at a constant table rate every rotation's duration is nearly proportional to
    its angle, so the rotations alone cannot tell a bias from a scale factor (their correlation
    is near 1) and noise decides between them; a rest observes the bias alone. With white rate
    noise (angle random walk N) an integral over T seconds has variance N^2 T, hence the weights
    1/T. N is given, or taken from the residuals (the rests' and rotations', n - 2 degrees of
    freedom); the standard errors are N times the square roots of the normal matrix's inverse.
    """
    rot_raw, rot_ang, rot_t = (np.asarray(x, dtype=float) for x in (rot_raw_rad, rot_angle_rad, rot_t_s))
    rest_raw, rest_t = np.asarray(rest_raw_rad, dtype=float), np.asarray(rest_t_s, dtype=float)
    a = np.vstack([np.stack([rot_ang, rot_t], -1), np.stack([np.zeros_like(rest_t), rest_t], -1)])
    y = np.concatenate([rot_raw, rest_raw])
    w = 1.0 / np.concatenate([rot_t, rest_t])
    if len(y) < 3:
        raise InputError("a scale factor and a bias need at least three observations (rotations and rests)")
    normal = a.T @ (w[:, None] * a)
    cov_unit = np.linalg.inv(normal)
    x = cov_unit @ (a.T @ (w * y))
    res = y - a @ x
    if arw_rad_sqrt_s is None:
        arw_rad_sqrt_s = float(np.sqrt(np.sum(w * res * res) / max(len(y) - 2, 1)))
    cov = arw_rad_sqrt_s ** 2 * cov_unit
    se = np.sqrt(np.diag(cov))
    corr = float(cov[0, 1] / (se[0] * se[1]))
    warnings = []
    if rest_t.sum() < 1.0:
        warnings.append("no rests between the rotations: the bias is observed only through the rotations' durations")
    if abs(corr) > 0.9:
        warnings.append(f"scale factor and bias are correlated {corr:+.2f}: this log cannot separate them "
                        "(add rests between the rotations, or rotations both ways)")
    return ScaleBiasFit(float(x[0] - 1.0), float(x[1]), float(se[0]), float(se[1]), corr, arw_rad_sqrt_s,
                        res[:len(rot_raw)], float(rest_t.sum()), warnings)


def rest_noise(rate_rad_s: np.ndarray, dt_s: np.ndarray, rests: list[tuple[int, int]]) -> float | None:
    """The angle random walk (rad/sqrt(s)) of a rate channel from its rests: the pooled sample
    variance about each rest's mean, times the sample interval; None without samples."""
    parts = [rate_rad_s[a:b] - rate_rad_s[a:b].mean() for a, b in rests if b - a > 2]
    if not parts:
        return None
    r = np.concatenate(parts)
    return float(np.sqrt(np.sum(r * r) / (len(r) - len(parts)) * float(np.median(dt_s))))


def shrink(runs: list[tuple[int, int]], margin: int) -> list[tuple[int, int]]:
    """Each (start, end) run without ``margin`` samples at either end (the edges of a rest hold
    the start and end of the turns); runs left too short are dropped."""
    return [(a + margin, b - margin) for a, b in runs if b - a > 2 * margin + 2]


def rotation_calibration(imu: ImuIncrements, angles_deg, min_static_s: float = 2.0) -> dict:
    """Gyro scale factor and bias from rotations of known angle between static periods (a rate
    table or careful manual turns). Each rotation is the span between two static periods; its
    axis is the one that turned most. Per axis, :func:`fit_scale_and_bias` over the rotations
    and the static periods (the bias observed alone), with standard errors from the noise of the
    static periods.
    """
    still = detect_stationary(imu, None, 1.0, 0.2, 0.3 * DEG, 1.0, delay_s=0.0)
    runs = [(a, b) for a, b in runs_of(still) if imu.dt_s[a:b].sum() >= min_static_s]
    spans = [(runs[i][1], runs[i + 1][0]) for i in range(len(runs) - 1)]
    angles = [float(a) for a in angles_deg]
    if len(spans) != len(angles):
        raise InputError(f"found {len(spans)} rotations between static periods, {len(angles)} angles given",
                         source=imu.source)
    dt = imu.dt_s
    rests = shrink(runs, max(1, int(round(0.5 / float(np.median(dt))))))
    rows: dict[int, list] = {}
    for (a, b), ang in zip(spans, angles):
        theta = imu.dtheta_b[a:b].sum(axis=0)
        ax = int(np.argmax(np.abs(theta)))
        rows.setdefault(ax, []).append((theta[ax], ang * DEG, dt[a:b].sum()))
    out = {}
    for ax, r in rows.items():
        r = np.array(r)
        rate = imu.dtheta_b[:, ax] / dt
        fit = fit_scale_and_bias(r[:, 0], r[:, 1], r[:, 2], [imu.dtheta_b[a:b, ax].sum() for a, b in rests],
                                 [dt[a:b].sum() for a, b in rests], rest_noise(rate, dt, rests))
        out["xyz"[ax]] = {"scale": fit.scale, "bias_rad_s": fit.bias_rad_s, "scale_se": fit.scale_se,
                          "bias_se_rad_s": fit.bias_se_rad_s, "correlation": fit.correlation,
                          "residual_deg": fit.residual_rad / DEG, "rotations": len(r), "warnings": fit.warnings}
    return out


def six_position_at(imu: ImuIncrements, lat_deg: float, height_m: float) -> tuple[dict, float]:
    """:func:`six_position` with the normal gravity (m/s^2) of the site, which it returns too."""
    g = float(_core.normal_gravity(np.array([lat_deg * DEG]), np.array([height_m]))[0])
    return six_position(imu, g), g


