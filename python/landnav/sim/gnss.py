"""Simulated GNSS antenna positions: lever arm, white noise, outage windows, outliers."""

from __future__ import annotations

import numpy as np

from landnav.geometry import antenna_positions
from landnav.sim import earth


def simulate_gnss(t_rel, lat, lon, h, rpy, *, lever_b, std_ned_m, outages, n_outliers,
                  outlier_m, rng):
    """GNSS fixes at the given epochs (truth already at those epochs).

    Returns ``keep`` (bool mask of epochs not in an outage), the noisy positions for all
    epochs, and the list of outliers (epoch index, time, offset NED in m).
    """
    lat_a, lon_a, h_a = antenna_positions(lat, lon, h, rpy, lever_b)
    std = np.asarray(std_ned_m, dtype=float)
    noise = rng.standard_normal((len(t_rel), 3)) * std
    keep = np.ones(len(t_rel), dtype=bool)
    for t0, t1 in outages:
        keep &= ~((t_rel >= t0) & (t_rel < t1))
    outliers = []
    if n_outliers:
        candidates = np.flatnonzero(keep)
        candidates = candidates[candidates > 10]  # not among the first fixes
        if len(candidates) < n_outliers:
            raise ValueError(f"{n_outliers} outliers asked, only {len(candidates)} fixes to put them on")
        chosen = np.sort(rng.choice(candidates, n_outliers, replace=False))
        for i in chosen:
            mag = rng.uniform(*outlier_m)
            az = rng.uniform(0, 2 * np.pi)
            off = np.array([mag * np.cos(az), mag * np.sin(az), rng.uniform(-0.3, 0.3) * mag])
            noise[i] += off
            outliers.append({"index": int(i), "time_rel_s": float(t_rel[i]), "offset_ned_m": off.tolist()})
    rm, rn = earth.radii(lat_a)
    return (keep, lat_a + noise[:, 0] / (rm + h_a), lon_a + noise[:, 1] / ((rn + h_a) * np.cos(lat_a)),
            h_a - noise[:, 2], outliers)
