"""Errors of a trajectory against a reference, at the trajectory's epochs.

The reference is interpolated to the epochs of the trajectory that fall inside its span
(linearly; yaw unwrapped first; epochs that coincide with reference epochs take its values
exactly). Position errors are the trajectory's position in the local NED frame of the
reference position (pymap3d), so they are exact for any error size.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pymap3d

from landnav.errors import InputError
from landnav.trajectory import Trajectory, wrap_angle
from landnav.units import DEG

if TYPE_CHECKING:
    import pandas as pd


@dataclass(frozen=True)
class Errors:
    """Trajectory minus reference at common epochs.

    Attributes
    ----------
    time_s : ndarray, shape (m,)
    pos_ned_m : ndarray, shape (m, 3)
        Position error north, east, down (m).
    vel_ned_m_s : ndarray, shape (m, 3)
    att_rpy_rad : ndarray, shape (m, 3)
        Roll, pitch, yaw differences wrapped to (-pi, pi].
    """

    time_s: np.ndarray
    pos_ned_m: np.ndarray
    vel_ned_m_s: np.ndarray
    att_rpy_rad: np.ndarray

    @property
    def horizontal_m(self) -> np.ndarray:
        return np.hypot(self.pos_ned_m[:, 0], self.pos_ned_m[:, 1])

    @property
    def vertical_m(self) -> np.ndarray:
        return np.abs(self.pos_ned_m[:, 2])


def compare(nav: Trajectory, ref: Trajectory) -> Errors:
    """Errors of ``nav`` against ``ref`` at the epochs of ``nav`` inside the span of ``ref``."""
    inside = (nav.time_s >= ref.time_s[0] - 1e-9) & (nav.time_s <= ref.time_s[-1] + 1e-9)
    if not inside.any():
        raise InputError(f"no common time: {nav.source} spans {float(nav.time_s[0])!r}..{float(nav.time_s[-1])!r} s, "
                         f"{ref.source} spans {float(ref.time_s[0])!r}..{float(ref.time_s[-1])!r} s")
    t = nav.time_s[inside]
    r = ref.at(t)
    n, e, d = pymap3d.geodetic2ned(nav.lat_rad[inside], nav.lon_rad[inside], nav.height_m[inside],
                                   r.lat_rad, r.lon_rad, r.height_m, deg=False)
    return Errors(t, np.stack([n, e, d], -1), nav.v_n[inside] - r.v_n, wrap_angle(nav.rpy_rad[inside] - r.rpy_rad))


def _stats(x: np.ndarray) -> dict:
    return {"rms": float(np.sqrt(np.mean(x * x))), "max": float(np.max(np.abs(x))), "final": float(x[-1])}


def summary(err: Errors, at_s: Sequence[float] = ()) -> dict:
    """RMS, maximum and final value of each error, and the values at chosen times (s since the
    first common epoch). Positions in m, velocity in m/s, attitude in deg."""
    t_rel = err.time_s - err.time_s[0]
    series = {
        "horizontal_m": err.horizontal_m,
        "vertical_m": err.vertical_m,
        "speed_error_m_s": np.linalg.norm(err.vel_ned_m_s, axis=1),
        "roll_deg": err.att_rpy_rad[:, 0] / DEG,
        "pitch_deg": err.att_rpy_rad[:, 1] / DEG,
        "yaw_deg": err.att_rpy_rad[:, 2] / DEG,
    }
    out: dict = {"epochs": int(len(err.time_s)), "span_s": float(t_rel[-1]),
                 "start_s": float(err.time_s[0]), **{k: _stats(v) for k, v in series.items()}}
    at = {}
    for a in at_s:
        if not 0 <= a <= t_rel[-1] + 1e-9:
            raise InputError(f"--at {a:g} s is outside the common span 0..{t_rel[-1]:.6g} s")
        k = int(np.argmin(np.abs(t_rel - a)))
        at[f"{a:g}"] = {"time_s": float(err.time_s[k]), **{name: float(v[k]) for name, v in series.items()}}
    if at:
        out["at"] = at
    return out


def outage_errors(sol, reference: Trajectory, windows) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Per-outage error table and the error-growth curve of a solution (anything with
    ``forward`` and ``smoothed`` trajectories) processed with GNSS withheld in ``windows``."""
    import pandas as pd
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
