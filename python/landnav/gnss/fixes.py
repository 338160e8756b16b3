"""Single-point fixes as the rest of landnav takes them: ``GnssPositions`` (geodetic position, NED
std, NED velocity and its std) at the GPS time each fix is valid at, and a table per epoch.

A fix's time is the epoch's receiver time less the receiver clock's offset (the GPS clock's, in
range over c): the instant the solution is the antenna's position at. A receiver that steers
its clock keeps that within a millisecond; a phone's tag may be 0.1 s off, 1.5 m at 15 m/s.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pymap3d

from landnav.gnss.geometry import C_M_S
from landnav.gnss.spp import EpochFix
from landnav.gpstime import WEEK_S
from landnav.types import GnssPositions


def fix_time_s(f: EpochFix) -> float:
    """GPS seconds since the GPS epoch at which ``f`` holds."""
    clock = f.clock_m.get("G", next(iter(f.clock_m.values())))
    return f.time_s - clock / C_M_S


def c_en(lat_rad: np.ndarray, lon_rad: np.ndarray) -> np.ndarray:
    """ECEF-to-NED rotations, shape (n, 3, 3)."""
    sl, cl, so, co = np.sin(lat_rad), np.cos(lat_rad), np.sin(lon_rad), np.cos(lon_rad)
    z = np.zeros_like(sl)
    return np.stack([np.stack([-sl * co, -sl * so, cl], -1), np.stack([-so, co, z], -1),
                     np.stack([-cl * co, -cl * so, -sl], -1)], -2)


def positions(fixes: list[EpochFix], source: str) -> tuple[GnssPositions, int]:
    """The fixes as ``GnssPositions`` (seconds of week) and the GPS week of the first; NaN
    velocity and std where an epoch had too few Dopplers."""
    t = np.array([fix_time_s(f) for f in fixes])
    week = int(t[0] // WEEK_S) if len(t) else 0
    ecef = np.array([f.ecef_m for f in fixes]).reshape(-1, 3)
    lat, lon, h = pymap3d.ecef2geodetic(ecef[:, 0], ecef[:, 1], ecef[:, 2], deg=False)
    R = c_en(lat, lon)
    cov_n = R @ np.array([f.cov_m2 for f in fixes]).reshape(-1, 3, 3) @ np.transpose(R, (0, 2, 1))
    v_n = np.einsum("nij,nj->ni", R, np.array([f.velocity_m_s for f in fixes]).reshape(-1, 3))
    vcov_n = R @ np.array([f.velocity_cov for f in fixes]).reshape(-1, 3, 3) @ np.transpose(R, (0, 2, 1))
    std = np.sqrt(np.diagonal(cov_n, axis1=1, axis2=2))
    v_std = np.sqrt(np.diagonal(vcov_n, axis1=1, axis2=2))
    return GnssPositions(t - week * WEEK_S, lat, lon, h, std, v_n, v_std, source=source), week


def horizontal_std_m(fixes: list[EpochFix]) -> np.ndarray:
    """sqrt(std_north^2 + std_east^2) of each fix (m), as ``positions`` states them."""
    g, _week = positions(fixes, "fixes")
    out: np.ndarray = np.hypot(g.std_ned_m[:, 0], g.std_ned_m[:, 1])
    return out


def epoch_table(fixes: list[EpochFix]) -> dict[str, list[Any]]:
    """Per fix: time, satellites used and excluded (their names), the variance factor and the
    factor the fix's covariance was scaled by."""
    return {"gps_s": [round(fix_time_s(f), 6) for f in fixes], "used": [len(f.used) for f in fixes],
            "excluded": [len(f.excluded) for f in fixes], "excluded_satellites": [" ".join(f.excluded) for f in fixes],
            "variance_factor": [round(f.variance_factor, 4) for f in fixes],
            "std_scale": [round(f.std_scale, 4) for f in fixes]}


def summary(fixes: list[EpochFix], counts: dict[str, int], klobuchar_from: str | None) -> dict[str, Any]:
    """What a single-point run did, for its summary.json: the counts, satellites used per
    system, the models and thresholds (none chosen on a drive), GPS week and span."""
    from landnav.gnss import spp
    per_system: dict[str, int] = {}
    for f in fixes:
        for s in f.used:
            per_system[s[0]] = per_system.get(s[0], 0) + 1
    t = [fix_time_s(f) for f in fixes]
    kinematic = "tracks" in counts
    return {"solution": "kinematic: one filter and smoother over the epochs" if kinematic else "per epoch",
            "counts": counts, "satellites_used_by_system": dict(sorted(per_system.items())),
            "signals": {k: v[0] for k, v in spp.SIGNALS.items()},
            "models": {"ionosphere": f"Klobuchar ({klobuchar_from})" if klobuchar_from else "none (no parameters)",
                       "code_smoothing": "Doppler-smoothed (Hatch filter)" if "code_smoothed" in counts else "none",
                       "troposphere": "Saastamoinen, standard atmosphere",
                       "weights": "SIGMA-epsilon by C/N0 with the models' errors",
                       "exclusion": f"chi-square at 1 - {spp.FDE_ALPHA}, worst standardised residual out"
                                    + (", and each satellite against the prediction at the same level" if kinematic else ""),
                       "elevation_mask_deg": round(float(np.degrees(spp.ELEVATION_MASK_RAD)), 3)},
            "gps_time_span_s": [min(t), max(t)] if t else None}
