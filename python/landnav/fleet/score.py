"""Withholding scores: how well a run bridges GNSS gaps on a real drive with no truth. Fixes
are withheld in windows (``LENGTH:FIRST:EVERY`` seconds: windows of LENGTH, the first FIRST
after the vehicle first moves, one every EVERY), the drive is run without them, and each pass
is scored by its largest horizontal distance from the withheld fixes in each window (the
solution moved to the antenna by the lever arm), and by the distance at the window's last fix
(``*_end_m``) and at the fix nearest its centre (``*_centre_m``). Linear interpolation of the fixes across each
window is scored too: the floor any INS must beat. A window that holds no fix, has no fix
after it, or lies before the solution starts is listed unscored (NaN) and counted apart; the
means are over the scored windows.

Consistency, beside accuracy: at every withheld fix and per horizontal axis (north, east),
``z = error / sqrt(std_solution^2 + std_fix^2)`` with the pass's own position std and the fix's
std as the run was given it. An honest std gives RMS(z) near 1 and |z| within 1, 2 and 3 for
about 68, 95 and 99.7 % of the fixes; RMS(z) of 3 says the std is 3x too small, of 0.3 that it
is 3x too large, and either misleads whoever decides from it which stretches to drive again."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import pymap3d

from landnav.config import Config
from landnav.errors import InputError
from landnav.io.formats import RunInputs
from landnav.processing.integrate import Solution
from landnav.processing.pipeline import Windows, run
from landnav.processing.standstill import gnss_speed
from landnav.geometry import antenna_positions
from landnav.types import GnssPositions

MOVING_SPEED_M_S = 1.0   # the vehicle "first moves" at the first fix faster than this
PASSES = ("forward", "smoothed")
NOT_SCORED = {f"{k}_{w}_m": np.nan for k in PASSES for w in ("max", "end", "centre")} | \
    {f"{k}_rms_z": np.nan for k in PASSES} | {"interpolation_max_m": np.nan}


def consistency(z: np.ndarray, independent: int | None = None) -> dict:
    """RMS of the normalised errors ``z`` and the shares of |z| within 1, 2 and 3 (NaN where
    there are none), with the 95 % band of RMS(z) for an honest std: sqrt(chi2(n) / n) for
    ``independent`` samples n (default: every z). The z of one window are one sample per axis,
    not one per fix (its errors are one drift seen at every fix), so a score's band is that of
    2 x its windows: with one window an honest RMS(z) is anywhere in 0.16-1.92."""
    from scipy.stats import chi2
    z = np.asarray(z, dtype=float).ravel()
    if not len(z):
        return {"rms_z": np.nan, "z_within_1": np.nan, "z_within_2": np.nan, "z_within_3": np.nan, "z_samples": 0,
                "independent": 0, "rms_z_band_95": [np.nan, np.nan]}
    n = len(z) if independent is None else max(int(independent), 1)
    a = np.abs(z)
    return {"rms_z": float(np.sqrt(np.mean(z * z))), **{f"z_within_{k}": float(np.mean(a <= k)) for k in (1, 2, 3)},
            "z_samples": int(len(z)), "independent": n,
            "rms_z_band_95": [float(np.sqrt(chi2.ppf(q, n) / n)) for q in (0.025, 0.975)]}


def parse_spec(text: str) -> tuple[float, float, float]:
    """``"LENGTH:FIRST:EVERY"`` (s) as floats, each checked."""
    try:
        length, first, every = (float(x) for x in text.split(":"))
    except ValueError:
        raise InputError(f"--withhold {text!r}: expected LENGTH:FIRST:EVERY in seconds, e.g. 20:20:50") from None
    if not (length > 0 and first >= 0 and every >= length):
        raise InputError(f"--withhold {text!r}: LENGTH > 0, FIRST >= 0 and EVERY >= LENGTH (s)")
    return length, first, every


def first_motion_s(gnss: GnssPositions, speed_m_s: float = MOVING_SPEED_M_S) -> float:
    """The time of the first fix faster than ``speed_m_s``."""
    speed, _course = gnss_speed(gnss)
    moving = np.flatnonzero(np.nan_to_num(speed) > speed_m_s)
    if not len(moving):
        raise InputError(f"the vehicle never moves faster than {speed_m_s:g} m/s: nothing to score", source=gnss.source)
    return float(gnss.time_s[moving[0]])


def score_windows(gnss: GnssPositions, length_s: float, first_s: float, every_s: float) -> Windows:
    """The withheld windows; each ends before the last fix so that it is closed by a fix."""
    a = first_motion_s(gnss) + first_s
    out = []
    while a + length_s < gnss.time_s[-1]:
        out.append((a, a + length_s))
        a += every_s
    if not out:
        raise InputError(f"no {length_s:g} s window fits after the vehicle first moves", source=gnss.source)
    return out


@dataclass
class Score:
    table: pd.DataFrame     # per window: fixes withheld, max horizontal error of forward, smoothed, interpolation
    solution: Solution      # the run without the withheld fixes
    points: pd.DataFrame | None = None   # per withheld fix and pass: window, s into the window, error (m), z N/E

    def growth(self) -> pd.DataFrame:
        """The error against time into the window (whole seconds) over the scored windows: mean
        and max per pass."""
        p = self.points
        if p is None or not len(p):
            return pd.DataFrame(columns=["pass", "second", "mean", "max", "windows"])
        g = p.assign(second=np.floor(p.into_s).astype(int)).groupby(["pass", "second"])
        return g.error_m.agg(["mean", "max"]).join(g.window.nunique().rename("windows")).reset_index()

    def consistency(self) -> dict[str, dict]:
        """Per pass, :func:`consistency` of the z of every withheld fix of the scored windows,
        both horizontal axes pooled."""
        p = self.points
        out = {}
        for k in PASSES:
            z = np.empty(0) if p is None or not len(p) else p.loc[p["pass"] == k, ["z_north", "z_east"]].to_numpy()
            windows = 0 if p is None or not len(p) else p.loc[p["pass"] == k, "window"].nunique()
            out[k] = consistency(z, 2 * windows)
        return out

    def summary(self) -> dict:
        t = self.table
        return {"windows": len(t), "scored_windows": int(t.forward_max_m.notna().sum()),
                "withheld_fixes": int(t.fixes.sum()),
                **{f"{k}_mean_of_max_m": float(t[f"{k}_max_m"].mean()) for k in ("forward", "smoothed", "interpolation")},
                **{f"{k}_worst_m": float(t[f"{k}_max_m"].max()) for k in ("forward", "smoothed", "interpolation")},
                "consistency": self.consistency()}


def _ne_m(lat, lon, h, ref_lat, ref_lon, ref_h) -> np.ndarray:
    n, e, _d = pymap3d.geodetic2ned(lat, lon, h, ref_lat, ref_lon, ref_h, deg=False)
    return np.stack([np.asarray(n, dtype=float), np.asarray(e, dtype=float)], -1)


def _horizontal_m(lat, lon, h, ref_lat, ref_lon, ref_h) -> np.ndarray:
    return np.hypot(*_ne_m(lat, lon, h, ref_lat, ref_lon, ref_h).T)


def score(inputs: RunInputs, cfg: Config, spec: str, progress=None, keep_satellites: int = 0) -> Score:
    """Run with the fixes of the ``spec`` windows withheld and score both passes (see above);
    ``progress(stage, fraction)`` is told each pass of the run. Tightly coupled, the windows
    withhold the satellites too, but for each epoch's ``keep_satellites`` highest."""
    if cfg.get("processing", "mechanization") == "thesis":
        raise InputError("scores measure how the GNSS/INS filter bridges withheld fixes; processing.mechanization "
                         "= \"thesis\" uses no fixes and has no std")
    length, first, every = parse_spec(spec)
    gnss = inputs.gnss
    windows = score_windows(gnss, length, first, every)
    told = None if progress is None else (lambda stage, f: progress(f"{len(windows)} windows withheld: {stage}", f))
    if keep_satellites and inputs.satellites is None:
        raise InputError("keeping satellites in the withheld windows needs raw GNSS: gnss.coupling = \"tight\"")
    sol = run(inputs, cfg, withhold=windows, progress=told, keep_satellites=keep_satellites)
    lever = np.asarray(cfg.get("gnss", "lever_arm_frd_m"), dtype=float)
    # the fixes' true epochs: the run took out the lag of their stamps (processing/timing.py)
    t_fix = gnss.time_s - float(sol.meta.get("gnss_lag_s") or 0.0)
    rows, points = [], []
    for i, (a, b) in enumerate(windows, 1):
        m = (t_fix >= a) & (t_fix < b)
        t = t_fix[m]
        row = {"window": i, "start_s": a, "end_s": b, "fixes": int(m.sum())}
        before, after = np.flatnonzero(t_fix < a), np.flatnonzero(t_fix >= b)
        if not m.any() or not len(before) or not len(after):
            # nothing withheld (a real gap) or no fix to close it: nothing to score here
            rows.append(row | NOT_SCORED)
            continue
        if t[0] < sol.forward.time_s[0] or t[-1] > sol.forward.time_s[-1]:
            # the solution starts later (init.heading_from = "course" waits for speed): not scored
            rows.append(row | NOT_SCORED)
            continue
        centre = int(np.argmin(np.abs(t - 0.5 * (a + b))))
        fix_std = gnss.std_ned_m[m, :2]
        for name, tr, sd in (("forward", sol.forward, sol.forward_std), ("smoothed", sol.smoothed, sol.smoothed_std)):
            p = tr.at(t)
            lat, lon, h = antenna_positions(p.lat_rad, p.lon_rad, p.height_m, p.rpy_rad, lever)
            ne = _ne_m(lat, lon, h, gnss.lat_rad[m], gnss.lon_rad[m], gnss.height_m[m])
            e = np.hypot(ne[:, 0], ne[:, 1])
            # the lever arm's share of the antenna's std (attitude std x lever) is left out:
            # under 1 mm for a metre of lever and 0.05 deg
            z = ne / np.hypot(sd.at(t).pos_ned_m[:, :2], fix_std)
            row |= {f"{name}_max_m": float(e.max()), f"{name}_end_m": float(e[-1]), f"{name}_centre_m": float(e[centre]),
                    f"{name}_rms_z": float(np.sqrt(np.mean(z * z)))}
            points.append(pd.DataFrame({"window": i, "pass": name, "into_s": t - a, "error_m": e,
                                        "z_north": z[:, 0], "z_east": z[:, 1]}))
        before, after = before[-1], after[0]
        w = (t - t_fix[before]) / (t_fix[after] - t_fix[before])
        lerp = [x[before] + (x[after] - x[before]) * w for x in (gnss.lat_rad, gnss.lon_rad, gnss.height_m)]
        row["interpolation_max_m"] = float(_horizontal_m(*lerp, gnss.lat_rad[m], gnss.lon_rad[m], gnss.height_m[m]).max())
        rows.append(row)
    return Score(pd.DataFrame(rows), sol, pd.concat(points, ignore_index=True) if points else None)


def write_score(res: Score, out: str | Path) -> dict[str, Path]:
    """The run without the withheld fixes as a results folder (write_run), scores.csv and
    scores_growth.csv (the error against time into the windows); summary.json holds the scores'
    summary under "score"."""
    from landnav.output.results import write_run
    out = Path(out)
    paths = write_run(res.solution, out, {"score": res.summary()})
    paths["scores.csv"] = out / "scores.csv"
    res.table.to_csv(paths["scores.csv"], index=False, float_format="%.4f")
    paths["scores_growth.csv"] = out / "scores_growth.csv"
    res.growth().to_csv(paths["scores_growth.csv"], index=False, float_format="%.4f")
    return paths
