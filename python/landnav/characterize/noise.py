"""Sensor characterisation: overlapping Allan deviation, fitted noise terms, datasheet
comparison, and calibration from rotations of known angle and six static positions.

Allan variance (IEEE Std 952-1997, annex C) of the rate `omega = dtheta / tau0` for each
octave cluster time `tau = 2^k tau0`, computed in the Rust core from the running sum of the
increments. The noise terms are fitted together, by non-negative least squares on the Allan
variance with relative weights, to the model

    AVAR(tau) = 3 Q^2 / tau^2 + N^2 / tau + (2 ln 2 / pi) B^2 + K^2 tau / 3

(quantization Q, angle/velocity random walk N, bias instability B, whose Allan deviation floor
is 0.664 B, and rate random walk K). Confidence intervals use the equivalent degrees of freedom
of the overlapping estimator for white noise (Howe, Allan and Barnes 1981) in a chi-square law.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.optimize import nnls
from scipy.stats import chi2

from landnav import _core
from landnav.errors import InputError, warn_counted
from landnav.processing.standstill import detect_stationary
from landnav.types import ImuIncrements
from landnav.units import DEG, DEG_PER_H, DEG_PER_SQRT_H, M_S_PER_SQRT_H, MG, MGAL

AXES = ("gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z")


@dataclass
class Allan:
    """Allan deviation per axis: gyro columns in rad/s, accelerometer columns in m/s^2."""

    tau_s: np.ndarray        # (k,)
    adev: np.ndarray         # (k, 6)
    lo: np.ndarray           # (k, 6) lower bound of the confidence interval
    hi: np.ndarray           # (k, 6)
    edf: np.ndarray          # (k,)
    confidence: float


def _edf_white(n_phase: int, m: np.ndarray) -> np.ndarray:
    """Equivalent degrees of freedom of the overlapping Allan variance for white noise."""
    n = float(n_phase)
    return (3 * (n - 1) / (2 * m) - 2 * (n - 2) / n) * 4 * m * m / (4 * m * m + 5)


def allan(imu: ImuIncrements, max_tau_s: float | None = None, confidence: float = 0.683) -> Allan:
    """Overlapping Allan deviation of all six axes at octave-spaced cluster times."""
    dt = imu.dt_s
    tau0 = float(np.median(dt))
    if np.abs(dt - tau0).max() > 0.01 * tau0:
        i = int(np.argmax(np.abs(dt - tau0)))
        raise InputError(f"sample interval {dt[i]:.6g} s differs from {tau0:.6g} s: the Allan variance needs "
                         "evenly spaced samples (a gap or a time jump)", **_where(imu, i))
    n = len(imu)
    m_max = (n - 1) // 2
    if max_tau_s is not None:
        if max_tau_s > m_max * tau0:
            raise InputError(f"the log is {n * tau0:.1f} s long: too short for tau = {max_tau_s:g} s "
                             f"(needs at least {2 * max_tau_s:.1f} s)", source=imu.source)
        m_max = int(max_tau_s / tau0)
    ms = [2 ** k for k in range(int(math.log2(max(m_max, 1))) + 1)]
    if not ms or ms[-1] > m_max:
        ms = ms[:-1]
    if len(ms) < 3:
        raise InputError(f"the log ({n} samples) is too short for an Allan analysis", source=imu.source)
    m = np.array(ms, dtype=float)
    adev = np.empty((len(ms), 6))
    for k, inc in enumerate((*imu.dtheta_b.T, *imu.dv_b.T)):
        theta = np.concatenate(([0.0], np.cumsum(inc)))
        adev[:, k] = np.sqrt(_core.overlapping_avar(theta, tau0, ms))
    edf = _edf_white(n + 1, m)
    a = (1 - confidence) / 2
    lo = adev * np.sqrt(edf / chi2.ppf(1 - a, edf))[:, None]
    hi = adev * np.sqrt(edf / chi2.ppf(a, edf))[:, None]
    return Allan(m * tau0, adev, lo, hi, edf, confidence)


def _where(imu, i):
    if imu.lines is not None:
        return {"source": imu.source, "line": int(imu.lines[i])}
    return {"source": f"{imu.source}, sample {i}"}


BASIS_NAMES = ("quantization", "random_walk", "bias_instability", "rate_random_walk")


def _fit_avar(tau: np.ndarray, avar: np.ndarray, edf: np.ndarray) -> dict:
    basis = np.stack([3 / tau ** 2, 1 / tau, np.full_like(tau, 2 * math.log(2) / math.pi), tau / 3], -1)
    ok = np.isfinite(avar) & (avar > 0)
    # an Allan variance with edf degrees of freedom has a std of sqrt(2 / edf) of itself:
    # weights from it, so the longest taus (few clusters) count less
    w = np.sqrt(edf[ok] / 2.0) / avar[ok]
    a_w = basis[ok] * w[:, None]
    coef, _ = nnls(a_w, avar[ok] * w)
    # standard errors of the terms the fit kept (delta method on the active set; the Allan
    # variances at octave taus are taken as independent)
    se = np.full(len(coef), np.nan)
    act = coef > 0
    if act.any():
        cov = np.linalg.pinv(a_w[:, act].T @ a_w[:, act])
        se[act] = np.sqrt(np.diag(cov)) / (2.0 * np.sqrt(coef[act]))
    return {n: math.sqrt(c) for n, c in zip(BASIS_NAMES, coef)} | {f"{n}_se": float(e) for n, e in zip(BASIS_NAMES, se)}


def fit(a: Allan) -> pd.DataFrame:
    """Noise terms per axis (SI): quantization Q (rad or m/s), random walk N (rad/sqrt(s) or
    m/s/sqrt(s)), bias instability B (rad/s or m/s^2), rate random walk K (rad/s/sqrt(s) or
    m/s^2/sqrt(s)). Rows ``gyro`` and ``accel`` fit the Allan variance averaged over the three
    axes of each triad: three times the degrees of freedom, which the long-tau terms (rate
    random walk above all) need from a log of a few hours."""
    rows = [{"axis": axis, **_fit_avar(a.tau_s, a.adev[:, k] ** 2, a.edf)} for k, axis in enumerate(AXES)]
    for name, cols in (("gyro", slice(0, 3)), ("accel", slice(3, 6))):
        rows.append({"axis": name, **_fit_avar(a.tau_s, np.mean(a.adev[:, cols] ** 2, axis=1), 3 * a.edf)})
    return pd.DataFrame(rows).set_index("axis")


def gm_avar(tau, sigma, tc):
    """Allan variance of a first-order Gauss-Markov process (std sigma, correlation time tc)."""
    x = np.asarray(tau, dtype=float) / tc
    return 2 * sigma ** 2 / x * (1 - (3 - 4 * np.exp(-x) + np.exp(-2 * x)) / (2 * x))


def fit_gauss_markov(a: Allan, sensor: str, axis: int | None = None) -> dict:
    """The filter's own bias model fitted to a triad's mean Allan variance (or one ``axis``'s,
    0-2): white noise, a first-order Gauss-Markov bias (std and correlation time) and rate
    random walk, ``AVAR = N^2 / tau + AVAR_GM(tau; sigma, tau_c) + K^2 tau / 3``, by
    non-negative least squares at each correlation time of a log grid, keeping the best. This,
    not the flat-floor coefficient B, is what the filter's ``gyro_bias_std`` and ``corr_time``
    mean. ``at_grid_edge``: the best correlation time is an end of the grid (not resolved);
    ``supported``: the log shows the term (see below), else it is no bias to configure."""
    first = 0 if sensor == "gyro" else 3
    cols = slice(first, first + 3) if axis is None else slice(first + axis, first + axis + 1)
    tau = a.tau_s
    avar = np.mean(a.adev[:, cols] ** 2, axis=1)
    ok = np.isfinite(avar) & (avar > 0)
    w = np.sqrt((3 if axis is None else 1) * a.edf[ok]) / avar[ok]
    best = None
    grid = np.logspace(math.log10(tau[0] * 10), math.log10(tau[-1] * 2), 80)
    for tc in grid:
        basis = np.stack([1 / tau, gm_avar(tau, 1.0, tc), tau / 3], -1)[ok]
        coef, res = nnls(basis * w[:, None], avar[ok] * w)
        if best is None or res < best[0]:
            best = (res, tc, coef)
    _res, tc, (n2, s2, k2) = best
    # Supported only where the log shows it: at the Gauss-Markov term's own peak (tau = 1.89
    # tc) it must lift the Allan variance above the white noise and rate random walk by more
    # than SUPPORT_SIGMA of that variance's own std, sqrt(2 / edf). Otherwise the fit has
    # found a ripple of the estimate (a white-noise log gave 0.1-12 s), not a bias.
    peak = 1.89 * tc
    edf = np.interp(peak, tau, a.edf) * (3 if axis is None else 1)
    rest = n2 / peak + k2 * peak / 3
    lift = s2 * float(gm_avar(np.array([peak]), 1.0, tc)[0]) / rest if rest > 0 else math.inf
    supported = bool(s2 > 0 and tau[0] <= peak <= tau[-1] and lift > SUPPORT_SIGMA * math.sqrt(2.0 / edf))
    return {"random_walk": math.sqrt(n2), "gm_sigma": math.sqrt(s2), "gm_corr_time_s": float(tc),
            "rate_random_walk": math.sqrt(k2), "at_grid_edge": bool(tc in (grid[0], grid[-1])),
            "peak_lift": float(lift), "supported": supported}


# how many of its own std the Gauss-Markov term must lift the Allan variance at its peak: 80
# correlation times are tried, so 3 sigma would pass by chance about once in ten logs
SUPPORT_SIGMA = 4.0


def in_filter_units(terms: pd.DataFrame) -> pd.DataFrame:
    """The fitted terms in the units of the filter configuration: deg/sqrt(h), m/s/sqrt(h),
    deg/h, mGal; rate random walk in deg/h/sqrt(h) and mGal/sqrt(h); quantization in urad and
    mm/s. ``random_walk_se`` is the random walk's standard error (tested against the spread
    over seeds); the fit's other terms have none here: the Allan variances at neighbouring
    cluster times are correlated, which a least-squares error would ignore (measured: half the
    true spread for the bias instability)."""
    out = []
    for axis, r in terms.iterrows():
        gyro = str(axis).startswith("gyro")
        out.append({
            "axis": axis,
            "random_walk": r.random_walk / (DEG_PER_SQRT_H if gyro else M_S_PER_SQRT_H),
            "random_walk_se": r.get("random_walk_se", np.nan) / (DEG_PER_SQRT_H if gyro else M_S_PER_SQRT_H),
            "random_walk_unit": "deg/sqrt(h)" if gyro else "m/s/sqrt(h)",
            "bias_instability": r.bias_instability / (DEG_PER_H if gyro else MGAL),
            "bias_instability_unit": "deg/h" if gyro else "mGal",
            "rate_random_walk": r.rate_random_walk * 60 / (DEG_PER_H if gyro else MGAL),
            "rate_random_walk_unit": "deg/h/sqrt(h)" if gyro else "mGal/sqrt(h)",
            "quantization": r.quantization * (1e6 if gyro else 1e3),
            "quantization_unit": "urad" if gyro else "mm/s",
        })
    return pd.DataFrame(out).set_index("axis")


def noise_config(a: Allan, terms: pd.DataFrame, scale_std_ppm: float = 1000.0, floors: dict | None = None,
                 floor_source: str = "", notes: list[str] | None = None) -> dict:
    """The ``[imu_noise]`` block for the filter, per axis (forward, right, down, as KF-GINS
    writes it): white noise from each axis's fit; the bias std from each axis's Gauss-Markov
    fit (:func:`fit_gauss_markov`) and the correlation time from the gyro triad's (the filter
    has one; the gyros dominate a land vehicle's drift). A static log shows a bias's
    instability, never its turn-on value: where the fit finds none (no std, or a correlation
    time at an end of the fit's grid: white noise, not a bias), or below ``floors``
    (``gyro_bias_std_deg_h``, ``accel_bias_std_mgal``, ``corr_time_h``: from a datasheet or a
    configuration, named by ``floor_source``), the floor is written and a note says so; with
    no floor such a value is an error, never a zero the filter could not use. Scale factors
    cannot be seen at rest: ``scale_std_ppm``. The notes are appended to ``notes``."""
    u = in_filter_units(terms)
    floors = floors or {}
    notes = [] if notes is None else notes
    block: dict = {"arw_deg_sqrt_h": [float(u.loc[f"gyro_{x}", "random_walk"]) for x in "xyz"],
                   "vrw_m_s_sqrt_h": [float(u.loc[f"accel_{x}", "random_walk"]) for x in "xyz"]}
    for sensor, key, unit in (("gyro", "gyro_bias_std_deg_h", DEG_PER_H), ("accel", "accel_bias_std_mgal", MGAL)):
        vals = []
        triad = fit_gauss_markov(a, sensor)
        for k, x in enumerate("xyz"):
            gm = fit_gauss_markov(a, sensor, k)
            # a fit the log does not support (fit_gauss_markov) is white noise or a ripple, not a
            # bias; one axis has a third of the triad's degrees of freedom: the triad's fit
            # where it alone resolves
            if not gm["supported"] and triad["supported"]:
                gm = triad
                notes.append(f"{key} {x}: the axis alone does not resolve its bias; the {sensor} triad's fit")
            fitted = gm["gm_sigma"] / unit if gm["supported"] else 0.0
            floor = floors.get(key)
            if floor is None and not fitted > 0:
                raise InputError(f"the log shows no {sensor} bias instability on axis {x}, and a static log cannot "
                                 "show a turn-on bias: give the datasheet (--grade) or a configuration (--floors-from) "
                                 f"for {key}", source=None)
            if floor is not None and not fitted >= floor:
                notes.append(f"{key} {x}: fitted {fitted:.3g}, below the floor {floor:.3g} from {floor_source}")
                fitted = floor
            vals.append(float(fitted))
        block[key] = vals
    block["gyro_scale_std_ppm"] = [scale_std_ppm] * 3
    block["accel_scale_std_ppm"] = [scale_std_ppm] * 3
    gg = fit_gauss_markov(a, "gyro")
    tc_h = gg["gm_corr_time_s"] / 3600.0
    if not gg["supported"]:
        tc_h = floors.get("corr_time_h", 1.0)
        notes.append(f"corr_time_h: the log does not support the fitted correlation time "
                     f"({gg['gm_corr_time_s']:.3g} s: its term lifts the Allan variance by {100 * gg['peak_lift']:.2g} % "
                     f"at its peak, within the estimate's noise, or peaks beyond the log); {tc_h:g} h from "
                     f"{floor_source if 'corr_time_h' in floors else 'the default'}")
    block["corr_time_h"] = float(np.clip(tc_h, 1e-3, 100.0))
    return block


def write_noise_config(path, block: dict, source: str, notes: list[str] = ()) -> None:
    """Write the noise block as a landnav TOML ``[imu_noise]`` section, or as a KF-GINS
    ``imunoise`` mapping (per-axis lists, KF-GINS's layout) when the file ends in .yaml; the
    notes as comments."""
    from pathlib import Path
    p = Path(path)
    fmt = lambda v: "[" + ", ".join(f"{x:.6g}" for x in v) + "]" if isinstance(v, list) else f"{v:.6g}"   # noqa: E731
    values = block
    comments = "".join(f"# {n}\n" for n in notes)
    if p.suffix.lower() in (".yaml", ".yml"):
        names = {"arw_deg_sqrt_h": "arw", "vrw_m_s_sqrt_h": "vrw", "gyro_bias_std_deg_h": "gbstd",
                 "accel_bias_std_mgal": "abstd", "gyro_scale_std_ppm": "gsstd", "accel_scale_std_ppm": "asstd",
                 "corr_time_h": "corrtime"}
        text = f"# from landnav characterize {source}\n{comments}imunoise:\n" + "".join(
            f"  {names[k]}: {fmt(v)}\n" for k, v in values.items())
    else:
        text = f"# from landnav characterize {source}\n{comments}[imu_noise]\n" + "".join(
            f"{k} = {fmt(v)}\n" for k, v in values.items())
    p.write_text(text)


def datasheet_check(terms: pd.DataFrame, grade) -> pd.DataFrame:
    """Fitted values against a grade preset's figures: pass when the fit is within the spec."""
    u = in_filter_units(terms)
    rows = []
    for axis in AXES:
        gyro = axis.startswith("gyro")
        specs = ((("random_walk", grade.arw_dpsh if gyro else grade.vrw_mpsph)),
                 ("bias_instability", grade.gyro_instability_dph if gyro else grade.accel_instability_mg * MG / MGAL),
                 ("rate_random_walk", grade.gyro_rrw_dphsh if gyro else grade.accel_rrw_mgsh * MG / MGAL))
        for term, spec in specs:
            if spec and spec > 0:
                val = float(u.loc[axis, term])
                rows.append({"axis": axis, "term": term, "fitted": val, "datasheet": spec,
                             "unit": u.loc[axis, f"{term}_unit"], "pass": val <= spec})
    return pd.DataFrame(rows)


def check_static(imu: ImuIncrements, gyro_range_rad_s: float | None = None, accel_range_m_s2: float | None = None) -> None:
    """A characterisation log must be static: rotation or motion is an error saying where;
    samples at the sensor range (saturation) are a counted warning."""
    still = detect_stationary(imu, None, window_s=2.0, accel_std_max=0.5, gyro_max_rad_s=2.0 * DEG,
                              gnss_speed_max=1.0, delay_s=0.0)
    if not still.mean() > 0.98:
        moving = np.flatnonzero(~still)
        a, b = imu.time_s[moving[0]], imu.time_s[moving[-1]]
        raise InputError(f"the log is not static: rotation or motion from {a:.3f} s to {b:.3f} s "
                         f"({100 * (1 - still.mean()):.1f} % of the samples)", **_where(imu, int(moving[0])))
    dt = imu.dt_s[:, None]
    for name, inc, lim in (("gyro", imu.dtheta_b, gyro_range_rad_s), ("accelerometer", imu.dv_b, accel_range_m_s2)):
        if lim:
            # 1e-6: time stamps of seconds of week carry ~1e-8 relative error into the intervals
            sat = np.flatnonzero((np.abs(inc) / dt >= lim * (1 - 1e-6)).any(axis=1))
            if len(sat):
                warn_counted(f"{name} samples at the sensor range (saturated)",
                             [f"{imu.time_s[i]:.3f} s" for i in sat], source=imu.source)


def write_allan_results(out, a: Allan, terms: pd.DataFrame, title: str) -> pd.DataFrame:
    """allan.csv (the deviation of every axis with its confidence interval), noise.csv (the
    fitted terms in filter units, returned) and allan.png in ``out``."""
    from pathlib import Path

    from landnav.plotting.analysis import plot_allan
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cols = {f"adev_{n}": a.adev[:, k] for k, n in enumerate(AXES)}
    cols |= {f"lo_{n}": a.lo[:, k] for k, n in enumerate(AXES)} | {f"hi_{n}": a.hi[:, k] for k, n in enumerate(AXES)}
    pd.DataFrame({"tau_s": a.tau_s, **cols, "edf": a.edf}).to_csv(out / "allan.csv", index=False, float_format="%.6g")
    units = in_filter_units(terms)
    units.to_csv(out / "noise.csv", float_format="%.6g")
    plot_allan(a, terms, out / "allan.png", title)
    return units
