"""Figures of the 2004 study's experiments: ours beside the study's numbers. They draw the
tables landnav.thesis.experiments computes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from landnav.plotting.analysis import plt, save_figure
from landnav.thesis.experiments import STUDY_STRAIGHT_M


def plot_static_drift(table: pd.DataFrame, path: str | Path, title: str = "Static drift, thesis mode") -> Path:
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for name, colour in (("lowpass", "C0"), ("wavelet", "C1")):
        ax.plot(table.duration_s, table[f"{name}_m"], "o-", color=colour, label=f"landnav, {name}")
        ax.plot(table.duration_s, table[f"study_{name}_m"], "s--", color=colour, alpha=0.6, label=f"study, {name}")
    ax.set_yscale("log")
    ax.set_xlabel("time at rest (s)")
    ax.set_ylabel("position error (m)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title)
    return save_figure(fig, path)


def plot_turntable(table: pd.DataFrame, path: str | Path, title: str = "Yaw-rate turntable") -> Path:
    fig, ax = plt.subplots(figsize=(7, 4.2))
    ax.plot(table.angle_deg, table.error_deg, "o-", label="landnav")
    ax.plot(table.angle_deg, table.study_measured_deg - table.angle_deg, "s--", alpha=0.6, label="study (Table 6 means)")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("rotation (deg)")
    ax.set_ylabel("measured - true (deg)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title)
    return save_figure(fig, path)


def plot_straight(table: pd.DataFrame, path: str | Path, title: str = "Straight runs: along-track error") -> Path:
    """``table``: thesis_experiments.straight_runs (thesis only) or full_mode_comparison."""
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    if "reference_m" in table:
        x = table.reference_m
        series = [("thesis_lowpass_m", "thesis, low-pass"), ("thesis_wavelet_m", "thesis, wavelet"),
                  ("full_dgps_m", "full, DGPS-aided"), ("full_free_m", "full, no DGPS in the run")]
    else:
        x = table.gps_distance_m
        series = [("lowpass_dx_m", "thesis, low-pass"), ("wavelet_dx_m", "thesis, wavelet")]
    for col, label in series:
        ax.plot(x, np.abs(table[col]), "o", label=label)
    for name, marker in (("lowpass", "s"), ("wavelet", "^")):
        d = sorted(STUDY_STRAIGHT_M[name])
        ax.plot(d, [STUDY_STRAIGHT_M[name][k] for k in d], marker + "--", alpha=0.5, label=f"study, {name} (Table 8)")
    ax.set_yscale("log")
    ax.set_xlabel("run length (m)")
    ax.set_ylabel("|along-track error| (m)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    ax.set_title(title)
    return save_figure(fig, path)
