"""Poses at event times (camera, lidar or sprayer triggers): ``events.nav``, one row per event
in the order of the events file, the smoothed pose, velocity and stds with the solution kind.

events.nav columns: 1 GNSS week; 2 seconds of week; 3-4 lat lon (deg); 5 h (m); 6-8 velocity
N E D (m/s); 9-11 roll pitch yaw (deg); 12-14 position std N E D (m); 15-17 velocity std N E D
(m/s); 18-20 attitude std roll pitch yaw (deg); 21 solution kind (gnss, constrained, free, or
outside for an event outside the processed span, whose values are NaN).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from landnav.checks import check_finite
from landnav.io.table import atomic_write_text, read_table
from landnav.processing.integrate import kinds_at
from landnav.processing.poses import at_times
from landnav.units import DEG

HEADER = ("# landnav events.nav: week, sow (s), lat lon (deg), h (m), v N E D (m/s), roll pitch yaw (deg), "
          "pos std N E D (m), vel std N E D (m/s), att std roll pitch yaw (deg), kind")


def read_events(path: str | Path) -> np.ndarray:
    """Event times (GPS seconds of week), one a line, ``#`` comments; any order, repeats kept."""
    d, lines = read_table(path, (1,))
    check_finite("event time", d[:, 0], str(path), lines)
    return d[:, 0]


def write_events(sol, event_time_s: np.ndarray, path: str | Path) -> dict:
    """events.nav for ``event_time_s`` (in its order); returns the counts inside and outside."""
    t = np.asarray(event_time_s, dtype=float)
    order = np.argsort(t, kind="stable")
    ts = t[order]
    ep = sol.forward.time_s
    inside = (ts >= ep[0] - 1e-9) & (ts <= ep[-1] + 1e-9)
    uniq, inv = np.unique(ts[inside], return_inverse=True)
    cols = np.full((len(t), 18), np.nan)
    kinds = np.full(len(t), "outside", dtype=object)
    if len(uniq):
        p = at_times(sol, uniq)
        s, sd = p.smoothed, p.smoothed_std
        vals = np.column_stack([s.lat_rad / DEG, s.lon_rad / DEG, s.height_m, s.v_n, s.rpy_rad / DEG,
                                sd.pos_ned_m, sd.vel_ned_m_s, sd.att_rpy_rad / DEG])
        rows = order[inside]
        cols[rows] = vals[inv]
        kinds[rows] = kinds_at(uniq, sol.updates)[inv]
    week = sol.forward.week if sol.forward.week is not None else 0
    lines = [HEADER]
    for i in range(len(t)):
        c = cols[i]
        lines.append(f"{week} {t[i]:.6f} {c[0]:.12f} {c[1]:.12f} {c[2]:.6f} " + " ".join(f"{x:.9f}" for x in c[3:9])
                     + " " + " ".join(f"{x:.6g}" for x in c[9:]) + f" {kinds[i]}")
    atomic_write_text(path, "\n".join(lines) + "\n")
    return {"events": len(t), "inside": int(inside.sum()), "outside": int((~inside).sum())}
