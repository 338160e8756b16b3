"""Figures. Plots draw what they are given; they compute no navigation."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from landnav.evaluate import Errors  # noqa: E402
from landnav.units import DEG  # noqa: E402


def save_figure(fig, path: str | Path) -> Path:
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_outage_growth(curve, path: str | Path, title: str = "Horizontal error during GNSS outages") -> Path:
    """Mean and maximum horizontal error against time into the outage, per pass."""
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for name, style in (("forward", "-"), ("smoothed", "--")):
        c = curve[curve["pass"] == name]
        ax.plot(c["second"], c["mean"], style, label=f"{name}: mean")
        ax.plot(c["second"], c["max"], style, alpha=0.5, label=f"{name}: max")
    ax.set_xlabel("time into the outage (s)")
    ax.set_ylabel("horizontal error (m)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title)
    return save_figure(fig, path)


def plot_solution_errors(errors: dict[str, Errors], stds: dict, outages, path: str | Path, title: str,
                         t_ref: float | None = None) -> Path:
    """Position (north, east), and yaw error against the truth with +-3 sigma, per pass, with
    the GNSS outages shaded. Times count from ``t_ref`` (default: the first error epoch); the
    y range follows the errors, so an initial sigma of tens of degrees does not flatten them."""
    fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
    if t_ref is None:
        t_ref = min(e.time_s[0] for e in errors.values())
    ylim = [0.0, 0.0, 0.0]
    for name, e in errors.items():
        t = e.time_s - t_ref
        sd = stds[name]
        k = np.searchsorted(sd.time_s, e.time_s).clip(0, len(sd.time_s) - 1)
        for ax, err, sig in ((axes[0], e.pos_ned_m[:, 0], sd.pos_ned_m[k, 0]), (axes[1], e.pos_ned_m[:, 1], sd.pos_ned_m[k, 1]),
                             (axes[2], e.att_rpy_rad[:, 2] / DEG, sd.att_rpy_rad[k, 2] / DEG)):
            line, = ax.plot(t, err, lw=1, label=f"{name}")
            ax.plot(t, 3 * sig, lw=0.7, ls=":", color=line.get_color())
            ax.plot(t, -3 * sig, lw=0.7, ls=":", color=line.get_color())
        for i, err in enumerate((e.pos_ned_m[:, 0], e.pos_ned_m[:, 1], e.att_rpy_rad[:, 2] / DEG)):
            ylim[i] = max(ylim[i], 2.0 * float(np.max(np.abs(err))))
    for ax, name, lim in zip(axes, ("north error (m)", "east error (m)", "yaw error (deg)"), ylim):
        if lim > 0:
            ax.set_ylim(-lim, lim)
        for a, b in outages:
            ax.axvspan(a - t_ref, b - t_ref, color="0.85", zorder=0)
        ax.set_ylabel(name)
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8, title="dotted: +-3 sigma; grey: GNSS outage")
    axes[0].set_title(title)
    axes[-1].set_xlabel("time since start (s)")
    return save_figure(fig, path)


def plot_allan(a, terms, path: str | Path, title: str = "Allan deviation") -> Path:
    """Log-log Allan deviation of each axis with its confidence band and the fitted triad model
    (white lines: each term alone)."""
    import math
    fig, axes = plt.subplots(1, 2, figsize=(12, 5))
    tau = a.tau_s
    for ax, sl, name, scale, unit in ((axes[0], slice(0, 3), "gyro", 3600 / DEG, "deg/h"),
                                      (axes[1], slice(3, 6), "accel", 1e5, "mGal")):
        for k, lab in zip(range(sl.start, sl.stop), "xyz"):
            ax.fill_between(tau, a.lo[:, k] * scale, a.hi[:, k] * scale, alpha=0.2)
            ax.loglog(tau, a.adev[:, k] * scale, "o-", ms=3, label=f"{name} {lab}")
        r = terms.loc[name]
        parts = {"quantization": 3 * r.quantization ** 2 / tau ** 2, "random walk": r.random_walk ** 2 / tau,
                 "bias instability": np.full_like(tau, 2 * math.log(2) / math.pi * r.bias_instability ** 2),
                 "rate random walk": r.rate_random_walk ** 2 * tau / 3}
        for pname, v in parts.items():
            if v.max() > 0:
                ax.loglog(tau, np.sqrt(v) * scale, ":", lw=1, label=f"fit: {pname}")
        ax.loglog(tau, np.sqrt(sum(parts.values())) * scale, "k--", lw=1.5, label="fit: sum")
        ax.set_xlabel("cluster time tau (s)")
        ax.set_ylabel(f"Allan deviation ({unit})")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
        lo = np.nanmin(a.adev[:, sl]) * scale
        ax.set_ylim(lo / 5, np.nanmax(a.adev[:, sl]) * scale * 3)
    fig.suptitle(title)
    return save_figure(fig, path)


def plot_study(summary, path: str | Path, title: str = "Maximum horizontal error in a GNSS outage") -> Path:
    """Median and 95th percentile of the per-outage maximum error against outage length, per grade."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8), sharey=True)
    for ax, p in zip(axes, ("forward", "smoothed")):
        d = summary[summary["pass"] == p]
        for g, dg in d.groupby("grade", sort=False):
            line, = ax.plot(dg.length_s, dg.p95_m, "o-", label=f"{g}: 95 %")
            ax.plot(dg.length_s, dg.median_m, "o--", color=line.get_color(), alpha=0.6, label=f"{g}: median")
        ax.set_xlabel("outage length (s)")
        ax.set_title(p)
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    axes[0].set_ylabel("maximum horizontal error (m)")
    fig.suptitle(title)
    return save_figure(fig, path)


def plot_track_gap(fixes_en: np.ndarray, passes_en: dict[str, np.ndarray], gap_en: np.ndarray, path: str | Path,
                   title: str) -> Path:
    """A stretch of track (east, north in m) around a GNSS gap: the fixes, the fixes either side
    of the gap, and each pass's positions."""
    fig, ax = plt.subplots(figsize=(7, 6))
    ax.plot(fixes_en[:, 0], fixes_en[:, 1], ".", color="0.5", ms=4, label="GNSS fixes")
    for (name, en), style in zip(passes_en.items(), ("-", "--", ":")):
        ax.plot(en[:, 0], en[:, 1], style, lw=1.5, label=name)
    ax.plot(gap_en[:, 0], gap_en[:, 1], "o", mfc="none", color="k", ms=9, label="last fix before / first after the gap")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title)
    return save_figure(fig, path)
