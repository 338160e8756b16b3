"""GNSS-outage studies: remove the fixes in windows, process, and measure how far the
bridged (forward) and smoothed solutions wander from a reference during each outage."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from landnav.config import Config
from landnav.errors import InputError
from landnav.evaluate import compare
from landnav.types import Odometer
from landnav.processing.integrate import Solution, process
from landnav.types import GnssPositions, ImuIncrements, Trajectory


def windows_every(t_start: float, t_end: float, every_s: float, length_s: float, first_s: float | None = None):
    """Outage windows of ``length_s`` every ``every_s`` seconds (absolute times), the first
    starting ``first_s`` (default ``every_s``) after ``t_start``, all ending before ``t_end``."""
    if not (every_s > 0 and length_s > 0):
        raise InputError("--every and --length must be positive")
    out, a = [], t_start + (every_s if first_s is None else first_s)
    while a + length_s <= t_end:
        out.append((a, a + length_s))
        a += every_s
    if not out:
        raise InputError(f"no {length_s:g} s outage fits into {t_end - t_start:.1f} s of data")
    return out


def remove_windows(gnss: GnssPositions, windows) -> GnssPositions:
    keep = np.ones(len(gnss), dtype=bool)
    for a, b in windows:
        keep &= ~((gnss.time_s >= a) & (gnss.time_s < b))
    if not keep.any():
        raise InputError("the outages remove every GNSS fix", source=gnss.source)
    sel = (lambda a: None if a is None else a[keep])
    return GnssPositions(gnss.time_s[keep], gnss.lat_rad[keep], gnss.lon_rad[keep], gnss.height_m[keep],
                         gnss.std_ned_m[keep], sel(gnss.v_n), sel(gnss.v_std_ned), gnss.source,
                         None if gnss.lines is None else gnss.lines[keep])


@dataclass
class OutageStudy:
    table: pd.DataFrame     # one row per outage: start, end, max and RMS horizontal error of each pass
    growth: pd.DataFrame    # error against time into the outage, by pass (per second, mean and max)
    solution: Solution      # the processed run with the outages
    reference_kind: str


def study(imu: ImuIncrements, gnss: GnssPositions, cfg: Config, windows, reference: Trajectory | None = None,
          odometer: Odometer | None = None) -> OutageStudy:
    """Process with the fixes inside ``windows`` (absolute times) removed and compare both
    passes with ``reference`` (a truth), or else with the smoothed full-GNSS solution."""
    kind = "truth"
    if reference is None:
        reference = process(imu, gnss, cfg, odometer).smoothed
        kind = "smoothed solution with all GNSS"
    sol = process(imu, remove_windows(gnss, windows), cfg, odometer)
    table, curve = outage_errors(sol, reference, windows)
    return OutageStudy(table, curve, sol, kind)


def outage_errors(sol: Solution, reference: Trajectory, windows) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Per-outage error table and the error-growth curve of a solution processed with outages."""
    rows, growth = [], []
    errs = {name: compare(traj, reference) for name, traj in (("forward", sol.forward), ("smoothed", sol.smoothed))}
    for i, (a, b) in enumerate(windows):
        row = {"outage": i + 1, "start_s": a, "end_s": b, "length_s": b - a}
        for name, e in errs.items():
            m = (e.time_s >= a) & (e.time_s <= b)
            if not m.any():
                raise InputError(f"outage {a:.1f}..{b:.1f} s lies outside the processed span")
            h = e.horizontal_m[m]
            row |= {f"{name}_max_m": float(h.max()), f"{name}_rms_m": float(np.sqrt(np.mean(h * h))),
                    f"{name}_end_m": float(h[-1])}
            growth.append(pd.DataFrame({"pass": name, "outage": i + 1, "time_into_s": e.time_s[m] - a,
                                        "horizontal_m": h}))
        rows.append(row)
    g = pd.concat(growth)
    g["second"] = np.floor(g["time_into_s"]).astype(int)
    curve = g.groupby(["pass", "second"]).horizontal_m.agg(["mean", "max"]).reset_index()
    return pd.DataFrame(rows), curve
