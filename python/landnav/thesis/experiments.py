"""The 2004 study's experiments on Gyroview logs: static drift and the yaw-rate turntable.

Study values (its Tables 3 and 5, as THESIS.md reads them) are kept here to print beside ours.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from landnav.errors import InputError
from landnav.io.gyroview import GyroviewLog
from landnav.processing import dead_reckoning as thesis
from landnav.processing.preprocess import denoisers
from landnav.processing.standstill import runs_of
from landnav.units import DEG

STUDY_STATIC_DRIFT_M = {  # duration (s) -> mean position error (m)
    "wavelet": {10: 0.012, 30: 0.10, 50: 0.39, 70: 1.23, 100: 1.22},
    "lowpass": {10: 0.011, 30: 0.094, 50: 0.37, 70: 1.15, 100: 1.13},
}
STUDY_TURNTABLE_DEG = {15: 14.095, 30: 28.865, 45: 43.738, 60: 58.6, 75: 73.517, 90: 88.41}
def static_drift(log: GyroviewLog, durations_s=(10, 30, 50, 70, 100), start_s: float | None = None) -> pd.DataFrame:
    """Horizontal position error at the end of each duration, the log cut from its start (or
    from ``start_s``, a time of the log) and processed as its own run (as the study's zeroed
    runs were), for each denoiser: ``{denoiser}_m``. Where the log holds more than one run of
    a duration after the start, every non-overlapping one is processed too: ``pieces``, their
    mean ``{denoiser}_mean_m`` and its standard error ``{denoiser}_se_m`` (std / sqrt(pieces);
    each run removes its own mean, so the runs are nearly independent). The study's Table 3
    values are ``study_{denoiser}_m``. A static log has no fixes to place a track by, so the
    mechanization runs alone here, not through thesis mode's :func:`~landnav.processing.pipeline.run`."""
    t0 = float(log.time_s[0]) if start_s is None else float(start_s)
    if not log.time_s[0] <= t0 < log.time_s[-1]:
        raise InputError(f"start {t0:g} s is outside the log ({log.time_s[0]:g}..{log.time_s[-1]:g} s)", source=log.source)
    rows = []
    for d in durations_s:
        if t0 + d > log.time_s[-1] + 1e-9:
            raise InputError(f"the log lasts {log.time_s[-1] - t0:.1f} s from {t0:g} s, shorter than {d} s", source=log.source)
        n_pieces = int((log.time_s[-1] + 1e-9 - t0) // d)
        drift: dict[str, list[float]] = {name: [] for name in denoisers(log.rate_hz)}
        for i in range(n_pieces):
            piece = cut_log(log, t0 + i * d, t0 + (i + 1) * d, f"static run of {d} s")
            for name, f in denoisers(log.rate_hz).items():
                drift[name].append(float(np.hypot(*thesis.mechanize(piece, denoise=f).pos_m[-1, :2])))
        row = {"duration_s": d, "pieces": n_pieces}
        for name, x in drift.items():
            a = np.asarray(x)
            row[f"{name}_m"] = float(a[0])
            row[f"{name}_mean_m"] = float(a.mean())
            row[f"{name}_se_m"] = float(a.std(ddof=1) / np.sqrt(len(a))) if len(a) > 1 else np.nan
            row[f"study_{name}_m"] = STUDY_STATIC_DRIFT_M.get(name, {}).get(d, np.nan)
        rows.append(row)
    return pd.DataFrame(rows)


def turntable(log: GyroviewLog, angles_deg, spans_s: list[tuple[float, float]] | None = None) -> tuple[pd.DataFrame, dict]:
    """Each rotation's measured angle (the yaw rate integrated between standstills, less the
    fitted bias), its error, and the yaw gyro's scale factor and bias with their standard errors
    and correlation (:func:`landnav.characterize.calibrate.fit_scale_and_bias`: the rests
    observe the bias, the rotations the scale factor). The rotations are found between
    standstills, or given as (start, end) times ``spans_s`` (the standstills are then what lies
    between them)."""
    r = log.yaw_rate_rad_s
    dt = np.diff(log.time_s, prepend=log.time_s[0] - 1 / log.rate_hz)
    w = max(3, int(log.rate_hz))
    if spans_s is None:
        m = np.convolve(np.abs(r), np.ones(w) / w, mode="same")
        still = m < 0.5 * DEG + np.median(np.abs(r))
        runs = [(a, b) for a, b in runs_of(still) if b - a >= 2 * w]
    else:
        turning = np.zeros(len(log), dtype=bool)
        for a, b in spans_s:
            sel = (log.time_s >= a) & (log.time_s <= b)
            if not sel.any():
                raise InputError(f"rotation span {a:g}..{b:g} s holds no samples", source=log.source)
            turning |= sel
        runs = [(a, b) for a, b in runs_of(~turning)]
    spans = [(runs[i][1], runs[i + 1][0]) for i in range(len(runs) - 1)]
    angles = [float(a) for a in angles_deg]
    if len(spans) != len(angles):
        raise InputError(f"found {len(spans)} rotations between standstills, {len(angles)} angles given", source=log.source)
    from landnav.characterize.calibrate import fit_scale_and_bias, rest_noise, shrink
    rests = shrink(runs, w // 2)     # the rests' edges hold the turns' start and end
    fit = fit_scale_and_bias([float(np.sum(r[a:b] * dt[a:b])) for a, b in spans], [a * DEG for a in angles],
                             [float(np.sum(dt[a:b])) for a, b in spans],
                             [float(np.sum(r[a:b] * dt[a:b])) for a, b in rests],
                             [float(np.sum(dt[a:b])) for a, b in rests], rest_noise(r, dt, rests))
    rows = []
    for (a, b), ang in zip(spans, angles):
        raw = float(np.sum(r[a:b] * dt[a:b]))
        T = float(np.sum(dt[a:b]))
        measured = (raw - fit.bias_rad_s * T) / DEG
        rows.append({"angle_deg": ang, "measured_deg": measured, "error_deg": measured - ang, "duration_s": T,
                     "study_measured_deg": STUDY_TURNTABLE_DEG.get(int(round(abs(ang))), np.nan)})
    return pd.DataFrame(rows), {"scale_factor": fit.scale, "bias_deg_s": fit.bias_rad_s / DEG,
                                "scale_factor_se": fit.scale_se, "bias_se_deg_s": fit.bias_se_rad_s / DEG,
                                "correlation": fit.correlation, "arw_deg_sqrt_h": fit.arw_rad_sqrt_s / DEG * 60.0,
                                "rest_s": fit.rest_s, "warnings": fit.warnings}


def _study_straight(signed: bool) -> dict:
    """Table 9 per run length: mean of DGPS minus INS distance (signed: Table 8 prints it
    unsigned) or of its absolute value, per denoiser."""
    from landnav.thesis.tables import TABLE9
    t = np.array(TABLE9)
    out = {}
    for name, col in (("wavelet", 3), ("lowpass", 5)):
        d = t[:, 2] - t[:, col]
        out[name] = {int(k): float(np.mean(d[t[:, 0] == k] if signed else np.abs(d[t[:, 0] == k])))
                     for k in np.unique(t[:, 0])}
    return out


STUDY_STRAIGHT_SIGNED_M = _study_straight(True)   # run length (m) -> mean along-track error (m)
STUDY_STRAIGHT_M = _study_straight(False)         # ... mean absolute along-track error (m)


def find_runs(gnss, speed_min_m_s: float = 1.5, pad_s: float = 5.0) -> list[tuple[float, float]]:
    """Rest-to-rest runs as (start, end) times: where the DGPS speed exceeds ``speed_min_m_s``
    for 3 fixes or more, widened by ``pad_s`` of standstill and one fix interval each side."""
    from landnav.processing.standstill import gnss_speed
    speed, _c = gnss_speed(gnss)
    moving = np.nan_to_num(speed) > speed_min_m_s
    # fewer than 3 fast fixes in a row is fix noise at a standstill (0.5 m noise makes 1.5 m/s
    # about once in 100 fixes), not a run
    runs = [(gnss.time_s[a] - pad_s - 1.0, gnss.time_s[b - 1] + pad_s + 1.0) for a, b in runs_of(moving) if b - a >= 3]
    if not runs:
        raise InputError(f"no run: the DGPS speed never exceeds {speed_min_m_s:g} m/s", source=gnss.source)
    return runs


def cut_log(log: GyroviewLog, a: float, b: float, what: str = "run") -> GyroviewLog:
    piece = log.between(a, b)
    if len(piece) < 10:
        raise InputError(f"{what} ({a:.1f}..{b:.1f} s) has no Gyroview samples: do the log and the DGPS "
                         "share a time base?", source=log.source)
    return piece


def straight_runs(log: GyroviewLog, gnss, speed_min_m_s: float = 1.5, pad_s: float = 5.0,
                  runs: list[tuple[float, float]] | None = None, cfg=None) -> pd.DataFrame:
    """Per rest-to-rest straight run: DGPS distance with its standard error, thesis-mode
    along-track distance and error (DGPS minus INS, signed, as Table 9) and lateral drift, for
    each denoiser. Runs are found by :func:`find_runs`, or given as (start, end) times. The log
    and the DGPS share one time base. Each run is its own thesis-mode run of
    :func:`landnav.processing.pipeline.run` (the log cut to the run: the bias is the run's mean,
    as the study's zeroed runs had), with ``cfg``'s start and mounting settings (default the
    RGA300CA's configuration).

    The DGPS distance joins the mean fix of the standstill before the run to that after it.
    The two fixes next to the motion are left out of each mean: the central-difference speed
    that finds a run passes 1.5 m/s about a second after the car starts, so they hold the
    first (last) decimetres of motion (which biased every run 0.1 m short over 20 seeds). The
    standard error comes from the scatter of the fixes about their window's mean, pooled over
    every window of the drive along each run's direction (white fix noise assumed: a
    correlated DGPS error would make it optimistic)."""
    from landnav.sim.earth import radii
    runs = find_runs(gnss, speed_min_m_s, pad_s) if runs is None else runs
    rm, rn = radii(gnss.lat_rad)
    ne = np.stack([(gnss.lat_rad - gnss.lat_rad[0]) * (rm + gnss.height_m),
                   (gnss.lon_rad - gnss.lon_rad[0]) * (rn + gnss.height_m) * np.cos(gnss.lat_rad)], -1)
    rows, windows = [], []
    for i, (a, b) in enumerate(runs, 1):
        piece = cut_log(log, a, b, f"run {i}")
        before = (gnss.time_s >= a - 1.0) & (gnss.time_s <= a + pad_s - 2.0)
        after = (gnss.time_s >= b - pad_s + 2.0) & (gnss.time_s <= b + 1.0)
        if not before.any() or not after.any():
            raise InputError(f"run {i}: no DGPS fixes at its start or end", source=gnss.source)
        d = ne[after].mean(0) - ne[before].mean(0)
        u = d / max(float(np.hypot(*d)), 1e-9)
        windows += [(ne[before] - ne[before].mean(0)) @ u, (ne[after] - ne[after].mean(0)) @ u]
        row = {"run": i, "start_s": a, "end_s": b, "gps_distance_m": float(np.hypot(*d)),
               "gps_distance_se_m": 1 / before.sum() + 1 / after.sum()}   # times the fix variance, below
        for name in denoisers(log.rate_hz):
            x, y, _z = map(float, thesis_run(piece, gnss, cfg, name)[-1])
            row |= {f"{name}_x_m": x, f"{name}_dx_m": row["gps_distance_m"] - x, f"{name}_y_m": y}
        rows.append(row)
    dof = sum(len(w) - 1 for w in windows)
    sigma = math.sqrt(sum(float(w @ w) for w in windows) / dof) if dof > 0 else math.nan
    for row in rows:
        row["gps_distance_se_m"] = sigma * math.sqrt(row["gps_distance_se_m"])
    return pd.DataFrame(rows)


def thesis_run(log: GyroviewLog, gnss, cfg, denoiser: str) -> np.ndarray:
    """(n, 3): ``log`` through thesis mode (:func:`landnav.processing.pipeline.run`, the
    ``denoiser``), its positions in the study's frame (x along the start's heading, y right,
    z down; m)."""
    from landnav.config import config_for_grade, with_overrides
    from landnav.io.formats import RunInputs
    from landnav.io.gyroview import increments
    from landnav.processing.pipeline import run
    if cfg is None:
        from landnav.sim import GRADES
        cfg = config_for_grade(GRADES["rga300ca"])
    c = with_overrides(cfg, {"processing": {"mechanization": "thesis", "thesis_denoiser": denoiser}}, "thesis mode")
    return thesis.study_frame(run(RunInputs(increments(log), gnss, gyroview=log), c))


def _distance_m(traj, a: float, b: float) -> float:
    """Horizontal distance between a trajectory's positions at times a and b."""
    import pymap3d
    p = traj.at(np.array([a, b]))
    n, e, _d = pymap3d.geodetic2ned(p.lat_rad[1], p.lon_rad[1], p.height_m[1], p.lat_rad[0], p.lon_rad[0],
                                    p.height_m[0], deg=False)
    return float(np.hypot(n, e))


def full_mode_comparison(log: GyroviewLog, gnss, cfg, truth=None, runs: list[tuple[float, float]] | None = None,
                         pad_s: float = 5.0) -> pd.DataFrame:
    """Per run, the along-track error (reference distance minus measured, m) of thesis mode
    (each denoiser) and of full mode on the same log: DGPS-aided (smoothed), and with no DGPS
    from the run's start on (the log processed up to the run's end with only the fixes before
    it: forward is free inertial with constraints, as in real time, and ends on the run's
    closing standstill as thesis mode does). The reference is ``truth`` (a trajectory) when
    given, else the DGPS distance of :func:`straight_runs`."""
    from landnav.config import with_overrides
    from landnav.io.formats import RunInputs
    from landnav.io.gyroview import increments
    from landnav.processing.pipeline import run
    runs = find_runs(gnss, pad_s=pad_s) if runs is None else runs
    table = straight_runs(log, gnss, runs=runs, pad_s=pad_s, cfg=cfg)
    inputs = RunInputs(increments(log), gnss, gyroview=log)
    aided = run(inputs, cfg)
    setup = aided.meta["reduced_set_setup"]
    rows = []
    for r, (a, b) in zip(table.itertuples(), runs):
        d = _distance_m(truth, a, b) if truth is not None else r.gps_distance_m
        row = {"run": r.run, "start_s": a, "end_s": b, "reference_m": d, "gps_distance_m": r.gps_distance_m,
               "gps_distance_se_m": r.gps_distance_se_m}
        for name in denoisers(log.rate_hz):
            row[f"thesis_{name}_m"] = d - getattr(r, f"{name}_x_m")
        row["lateral_lowpass_m"] = r.lowpass_y_m
        row["full_dgps_m"] = d - _distance_m(aided.smoothed, a, b)
        # the same mounting and start (heading from the first run's DGPS track) as aided
        upto = with_overrides(cfg, {"input": {"end_s": b}}, f"run {r.run}")
        free = run(inputs, upto, withhold=[(a, np.inf)], setup=setup)
        row["full_free_m"] = d - _distance_m(free.forward, a, b)
        rows.append(row)
    out = pd.DataFrame(rows)
    out.attrs["mounting_rpy_deg"] = setup.get("vehicle", {}).get("mounting_rpy_deg")
    out.attrs["reference"] = "truth" if truth is not None else "DGPS"
    return out


def straight_summary(table: pd.DataFrame) -> pd.DataFrame:
    """Per run length (rounded to 10 m): the mean absolute along-track error of each mode
    and the factors by which full mode beats thesis mode (low-pass)."""
    t = table.copy()
    t["length_m"] = (t.reference_m / 10).round() * 10
    cols = [c for c in t.columns if c.startswith(("thesis_", "full_", "lateral_"))]
    g = t.groupby("length_m")[cols].agg(lambda x: float(np.mean(np.abs(x))))
    g["factor_dgps"] = g.thesis_lowpass_m / g.full_dgps_m
    g["factor_free"] = g.thesis_lowpass_m / g.full_free_m
    for name in ("wavelet", "lowpass"):
        g[f"study_{name}_m"] = [STUDY_STRAIGHT_M[name].get(int(k), np.nan) for k in g.index]
    return g.reset_index()
