"""Figures of one processed run: the track coloured by std, IMU error estimates, normalised
innovations. They draw what they are given."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from landnav.plotting.analysis import save_figure, plt
from landnav.units import DEG


def plot_track(east_m, north_m, std_h_m, outage_mask, path: str | Path, title: str = "Track") -> Path:
    """Local east/north (m from the start), coloured by horizontal std (log scale); epochs in
    GNSS outages ringed. Without a std (thesis mode) the track is one colour and nothing is
    ringed: every epoch is free-inertial."""
    from matplotlib.colors import LogNorm
    fig, ax = plt.subplots(figsize=(8, 7))
    std = np.maximum(np.asarray(std_h_m), 1e-4)
    has_std = not np.isnan(std).all()
    if has_std:
        sc = ax.scatter(east_m, north_m, c=std, s=4, cmap="viridis",
                        norm=LogNorm(vmin=np.nanmin(std), vmax=max(np.nanmax(std), np.nanmin(std) * 1.01)))
        fig.colorbar(sc, ax=ax, label="horizontal std (m)")
    else:
        ax.plot(east_m, north_m, lw=1.2, color="0.4", label="no std (thesis mode)")
        ax.legend(loc="best", fontsize=8)
    m = np.asarray(outage_mask, dtype=bool)
    if m.any() and has_std:
        ax.scatter(np.asarray(east_m)[m], np.asarray(north_m)[m], s=30, facecolors="none", edgecolors="red", lw=0.6,
                   label="GNSS outage")
        ax.legend(loc="best", fontsize=8)
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.set_title(title)
    return save_figure(fig, path)


def plot_imu_errors(t_s, errs, stds, path: str | Path, title: str = "Estimated IMU errors (forward, +-1 sigma)") -> Path:
    """Gyro and accelerometer bias estimates per axis with their +-1 sigma band."""
    fig, axes = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    t = np.asarray(t_s) - t_s[0]
    for ax, est, sig, scale, unit in ((axes[0], errs.gyro_bias_rad_s, stds.gyro_bias_rad_s, 3600 / DEG, "deg/h"),
                                      (axes[1], errs.accel_bias_m_s2, stds.accel_bias_m_s2, 1e5, "mGal")):
        k = np.searchsorted(stds.time_s, errs.time_s).clip(0, len(stds.time_s) - 1)
        for i, lab in enumerate("xyz"):
            line, = ax.plot(t, est[:, i] * scale, lw=1, label=lab)
            ax.fill_between(t, (est[:, i] - sig[k, i]) * scale, (est[:, i] + sig[k, i]) * scale, color=line.get_color(),
                            alpha=0.15)
        ax.set_ylabel(f"{'gyro' if unit == 'deg/h' else 'accel'} bias ({unit})")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, ncol=3)
    axes[0].set_title(title)
    axes[-1].set_xlabel("time since start (s)")
    return save_figure(fig, path)


def plot_innovations(updates, gates: dict, t0: float, path: str | Path, title: str = "Normalised innovations") -> Path:
    """sqrt(NIS / dim) of every update against time, one panel per kind, the gate dashed and
    rejected updates in red."""
    kinds = updates.kinds()
    fig, axes = plt.subplots(len(kinds), 1, figsize=(10, 1.9 * len(kinds) + 1), sharex=True, squeeze=False)
    for ax, kind in zip(axes[:, 0], kinds):
        u = updates[updates.kind == kind]
        ok = u.accepted
        t = u.time_s - t0
        ax.plot(t[ok], u.normalised_innovation[ok], ".", ms=2, label="accepted")
        if (~ok).any():
            ax.plot(t[~ok], u.normalised_innovation[~ok], "x", color="red", ms=4, label="rejected")
        g = gates.get(kind, np.inf)
        if np.isfinite(g):
            ax.axhline(g, ls="--", color="k", lw=0.8, label=f"gate {g:.2f}")
        ax.set_yscale("log")
        ax.set_ylabel(kind, fontsize=8)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    axes[0, 0].set_title(title)
    axes[-1, 0].set_xlabel("time since start (s)")
    return save_figure(fig, path)


def plot_error_grid(errors: dict, stds: dict, outages, path: str | Path,
                    title: str = "Errors against the truth (dotted: +-3 sigma; grey: GNSS outage)") -> Path:
    """Position, velocity and attitude error (north/east/down, roll/pitch/yaw) of each pass
    with its +-3 sigma, outages shaded: nine panels."""
    fig, axes = plt.subplots(3, 3, figsize=(14, 9), sharex=True)
    t_ref = min(e.time_s[0] for e in errors.values())
    rows = (("position (m)", "pos_ned_m", "pos_ned_m", 1.0, ("north", "east", "down")),
            ("velocity (m/s)", "vel_ned_m_s", "vel_ned_m_s", 1.0, ("north", "east", "down")),
            ("attitude (deg)", "att_rpy_rad", "att_rpy_rad", 1 / DEG, ("roll", "pitch", "yaw")))
    for r, (label, ename, sname, scale, comps) in enumerate(rows):
        for c in range(3):
            ax = axes[r, c]
            lim = 0.0
            for name, e in errors.items():
                sd = stds[name]
                k = np.searchsorted(sd.time_s, e.time_s).clip(0, len(sd.time_s) - 1)
                err = getattr(e, ename)[:, c] * scale
                sig = getattr(sd, sname)[k, c] * scale
                line, = ax.plot(e.time_s - t_ref, err, lw=0.8, label=name)
                ax.plot(e.time_s - t_ref, 3 * sig, ":", lw=0.6, color=line.get_color())
                ax.plot(e.time_s - t_ref, -3 * sig, ":", lw=0.6, color=line.get_color())
                lim = max(lim, 2.0 * float(np.max(np.abs(err))))
            if lim > 0:
                ax.set_ylim(-lim, lim)
            for a, b in outages:
                ax.axvspan(a - t_ref, b - t_ref, color="0.85", zorder=0)
            ax.set_title(f"{comps[c]} {label}", fontsize=9)
            ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("time since start (s)")
    fig.suptitle(title)
    return save_figure(fig, path)


def plot_satellites(epoch_t, used, rejected, t_std, std_h_m, path: str | Path, t0: float, errors=None,
                    title: str = "Satellites per epoch and the horizontal error figure") -> Path:
    """The tightly coupled run: satellites used and rejected per epoch (their pseudoranges), with
    the smoothed horizontal std below (and, given ``errors`` as (time, horizontal m), the
    error), so a stretch held by one or two satellites shows beside what it cost."""
    fig, (a, b) = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    t = np.asarray(epoch_t) - t0
    a.step(t, used, where="mid", lw=0.8, label="used")
    if np.any(rejected):
        a.step(t, rejected, where="mid", lw=0.8, color="red", label="rejected")
    a.axhline(4, ls="--", color="k", lw=0.6, label="a fix's worth")
    a.set_ylabel("satellites")
    a.legend(fontsize=8, loc="upper right")
    a.grid(True, alpha=0.3)
    b.semilogy(np.asarray(t_std) - t0, std_h_m, lw=0.8, label="horizontal std (smoothed)")
    if errors is not None:
        b.semilogy(np.asarray(errors[0]) - t0, np.maximum(errors[1], 1e-4), lw=0.8, label="horizontal error (smoothed)")
    b.set_ylabel("m")
    b.set_xlabel("time since start (s)")
    b.grid(True, which="both", alpha=0.3)
    b.legend(fontsize=8, loc="upper right")
    a.set_title(title)
    return save_figure(fig, path)
