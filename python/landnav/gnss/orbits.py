"""Satellite positions, velocities and clocks from broadcast ephemerides: the user algorithm of
IS-GPS-200 (table 20-IV), which the Galileo OS SIS ICD (5.1.1) and the BeiDou B1I ICD (5.2.4.12)
share with their own gravity constant and Earth rate, and BeiDou's GEO satellites (PRN 1-5 and
59-63) turned out of their inclined reference plane.

Positions are ECEF (WGS84 / GTRF / CGCS2000 axes, which agree at the centimetre level) at the
given GPS time; the clock offset is the broadcast polynomial plus the relativistic term
(F e sqrt(A) sin E), without the group delay (``Ephemerides.tgd_s``, per signal). Velocities are
the central difference of positions 1 ms apart (satellite acceleration is below 1 m/s^2, its
rate of change below 1e-3 m/s^3: the difference's truncation error is below 1e-9 m/s).
"""

from __future__ import annotations

import numpy as np

from landnav.ephemeris import Ephemerides
from landnav.errors import InputError
from landnav.gnss.geometry import C_M_S, OMEGA_E as WGS84_OMEGA_E

# gravity constant (m^3/s^2) and Earth rate (rad/s) of each system's ICD
MU = {"G": 3.986005e14, "E": 3.986004418e14, "C": 3.986004418e14}
OMEGA_E = {"G": WGS84_OMEGA_E, "E": WGS84_OMEGA_E, "C": 7.292115e-5}
MAX_AGE_S = {"G": 4 * 3600.0, "E": 4 * 3600.0, "C": 4 * 3600.0}   # |t - toe| of a usable record
KEPLER_TOL_RAD = 1e-14
VELOCITY_STEP_S = 1e-3


def bds_geo(sat: np.ndarray) -> np.ndarray:
    """Which BeiDou satellites are geostationary (PRN 1-5 and 59-63)."""
    prn = np.array([int(s[1:]) for s in sat])
    sys = np.array([s[0] for s in sat])
    out: np.ndarray = (sys == "C") & ((prn <= 5) | (prn >= 59))
    return out


def kepler(m: np.ndarray, e: np.ndarray) -> np.ndarray:
    """The eccentric anomaly E of mean anomaly ``m`` (rad): E - e sin E = m, by Newton's method."""
    ecc = m.copy()
    for _ in range(30):
        step = (ecc - e * np.sin(ecc) - m) / (1.0 - e * np.cos(ecc))
        ecc -= step
        if np.all(np.abs(step) < KEPLER_TOL_RAD):
            return ecc
    raise InputError("Kepler's equation did not converge (an eccentricity near 1 is no broadcast orbit)")


def positions(eph: Ephemerides, t_s: np.ndarray, offset_s: float | np.ndarray = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """ECEF positions (m, (n, 3)) and clock offsets (s, (n,)) of record k at time ``t_s[k]``
    (GPS seconds since the GPS epoch; a transmission time) plus ``offset_s``. The offset is
    added after the time since toe is formed: a float of seconds since 1980 resolves 0.24 us
    (1 mm of satellite motion), a small offset on it would be lost."""
    t = np.asarray(t_s, dtype=float)
    sys = eph.system
    mu = np.array([MU[s] for s in sys])
    we = np.array([OMEGA_E[s] for s in sys])
    a = eph.sqrt_a ** 2
    tk = (t - eph.toe_s) + offset_s
    n = np.sqrt(mu / a ** 3) + eph.delta_n
    ecc_anom = kepler(eph.m0 + n * tk, eph.e)
    nu = np.arctan2(np.sqrt(1.0 - eph.e ** 2) * np.sin(ecc_anom), np.cos(ecc_anom) - eph.e)
    phi = nu + eph.omega
    s2, c2 = np.sin(2 * phi), np.cos(2 * phi)
    u = phi + eph.cus * s2 + eph.cuc * c2
    r = a * (1.0 - eph.e * np.cos(ecc_anom)) + eph.crs * s2 + eph.crc * c2
    inc = eph.i0 + eph.cis * s2 + eph.cic * c2 + eph.idot * tk
    xp, yp = r * np.cos(u), r * np.sin(u)
    geo = bds_geo(eph.sat)
    # GEO: the node in the inertial frame of the reference time, then turned about x by -5 deg
    # and about z by the Earth's rotation since toe (BeiDou ICD 5.2.4.12)
    omega = eph.omega0 + np.where(geo, eph.omega_dot * tk, (eph.omega_dot - we) * tk) - we * eph.toe_sow_s
    co, so, ci, si = np.cos(omega), np.sin(omega), np.cos(inc), np.sin(inc)
    x = xp * co - yp * ci * so
    y = xp * so + yp * ci * co
    z = yp * si
    if geo.any():
        c5, s5 = np.cos(np.radians(-5.0)), np.sin(np.radians(-5.0))
        yg, zg = c5 * y + s5 * z, -s5 * y + c5 * z         # R_x(-5 deg)
        ang = we * tk
        cz, sz = np.cos(ang), np.sin(ang)
        xg, yg2 = cz * x + sz * yg, -sz * x + cz * yg      # R_z(omega_e tk)
        x, y, z = np.where(geo, xg, x), np.where(geo, yg2, y), np.where(geo, zg, z)
    dtc = (t - eph.toc_s) + offset_s
    rel = -2.0 * np.sqrt(mu * a) * eph.e * np.sin(ecc_anom) / C_M_S ** 2
    clock = eph.af0 + eph.af1 * dtc + eph.af2 * dtc ** 2 + rel
    return np.column_stack([x, y, z]), clock


def states(eph: Ephemerides, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Positions (m), velocities (m/s), clock offsets (s) and clock drifts (s/s) of record k at
    ``t_s[k]`` (see :func:`positions`)."""
    t = np.asarray(t_s, dtype=float)
    p, clk = positions(eph, t)
    p1, c1 = positions(eph, t, VELOCITY_STEP_S)
    p0, c0 = positions(eph, t, -VELOCITY_STEP_S)
    return p, (p1 - p0) / (2 * VELOCITY_STEP_S), clk, (c1 - c0) / (2 * VELOCITY_STEP_S)


def records_at(rec_sat: np.ndarray, rec_toe_s: np.ndarray, healthy: np.ndarray, sat: np.ndarray, t_s: np.ndarray,
               max_age_s: dict[str, float] | float) -> np.ndarray:
    """Per (``sat[i]``, ``t_s[i]``): the index of the record to use, healthy and its toe the
    nearest (the first of equals) within the age limit (per system letter, or one for all); -1
    where there is none."""
    sat, t = np.asarray(sat), np.asarray(t_s, dtype=float)
    out = np.full(len(sat), -1, dtype=np.int64)
    for name in np.unique(sat):
        k = np.flatnonzero((rec_sat == name) & healthy)
        if not len(k):
            continue
        rows = np.flatnonzero(sat == name)
        age = np.abs(t[rows, None] - rec_toe_s[k][None, :])
        j = np.argmin(age, axis=1)
        limit = max_age_s[str(name)[0]] if isinstance(max_age_s, dict) else max_age_s
        out[rows] = np.where(age[np.arange(len(rows)), j] <= limit, k[j], -1)
    return out


def usable(eph: Ephemerides, sat: str, t_s: float) -> int | None:
    """The index of the record of ``sat`` to use at ``t_s`` (``records_at``); None if there is none."""
    k = int(records_at(eph.sat, eph.toe_s, np.nan_to_num(eph.health, nan=1.0) == 0.0, np.array([sat]),
                       np.array([t_s]), MAX_AGE_S)[0])
    return k if k >= 0 else None
