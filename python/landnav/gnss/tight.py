"""What the tightly coupled filter is given per epoch and satellite (``_core.integrate``'s
``satellites``): the satellite's position and velocity at transmission, and its code
pseudorange and range rate with everything the receiver's state does not change already
applied, with their variances.

Per satellite as in the single-point solution (``gnss.spp``): the transmission time from the
pseudorange, the broadcast orbit and clock (less the group delay), the Klobuchar and
Saastamoinen delays and the SIGMA-epsilon variance with the models' errors, the range rate
-lambda D plus the satellite's clock drift less the Sagnac rate, its variance by C/N0. The
atmosphere and the elevation need the receiver's position only roughly (a kilometre moves a
delay by millimetres): each epoch takes the nearest of the receiver's fixes (its own, or
single-point ones). The code is not
smoothed: a Hatch filter's error is correlated over its window, which the filter, taking each
epoch as independent, would count many times over.

An epoch's time is the receiver's tag less its clock over c, the clock the median of the
epoch's pseudorange residuals at the rough position (a phone's tag may be a tenth of a second
off GPS time; a kilometre off in position is 3 us).

Satellites below ``spp.ELEVATION_MASK_RAD`` are left out. The filter gates each satellite
alone, so a reflected signal costs that satellite, not the epoch.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

import pymap3d

from landnav.ephemeris import Ephemerides, GlonassEphemerides, Klobuchar
from landnav.errors import InputError
from landnav.gnss import geometry, orbits, spp
from landnav.gnss import glonass as glonass_orbits
from landnav.gnss.geometry import C_M_S
from landnav.gpstime import WEEK_S
from landnav.observations import Observations

EDGE_S = 5e-4
SYSTEM_INDEX = {"G": 0, "R": 1, "E": 2, "C": 3}     # the engine's clock states (error_state.rs)
COLUMNS = ("system", "satellite", "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s", "range_m", "range_var_m2",
           "rate_m_s", "rate_var", "range_slow_var_m2")


@dataclass
class Satellites:
    """Per epoch (``time_s``, GPS seconds of week; ``week``) the rows
    ``table[offsets[k]:offsets[k + 1]]`` of ``COLUMNS``; ``names[i - 1]`` is satellite number
    ``i``'s name ("G05")."""

    time_s: np.ndarray
    week: int
    offsets: np.ndarray
    table: np.ndarray
    names: list[str]
    counts: dict[str, int] = field(default_factory=dict)
    elevation_rad: np.ndarray | None = None     # per row, at the epoch's rough position

    def per_epoch(self) -> np.ndarray:
        """How many satellites each epoch gives."""
        out: np.ndarray = np.diff(self.offsets)
        return out

    def subset(self, keep: np.ndarray) -> Satellites:
        """The rows where ``keep`` (epochs kept, possibly with no satellite left)."""
        keep = np.asarray(keep, dtype=bool)
        epoch = np.repeat(np.arange(len(self.time_s)), self.per_epoch())
        counts = np.bincount(epoch[keep], minlength=len(self.time_s))
        return Satellites(self.time_s, self.week, np.concatenate([[0], np.cumsum(counts)]).astype(np.int64),
                          self.table[keep], self.names, dict(self.counts),
                          None if self.elevation_rad is None else self.elevation_rad[keep])

    def shifted(self, lag_s: float) -> Satellites:
        """The epochs placed ``lag_s`` earlier (a configured lag of the IMU's clock)."""
        return Satellites(self.time_s - lag_s, self.week, self.offsets, self.table, self.names, dict(self.counts),
                          self.elevation_rad)

    def withheld(self, windows: list[tuple[float, float]], keep: int = 0) -> Satellites:
        """In each window ``a <= t < b`` only the ``keep`` highest satellites of each epoch
        (none with 0), as a receiver under canopy or between buildings keeps the ones above it.
        The edges are taken half a millisecond early: an epoch's time here and its fix's differ
        by their clock estimates (nanoseconds), and a window starting at a fix must hold both."""
        epoch = np.repeat(np.arange(len(self.time_s)), self.per_epoch())
        t = self.time_s[epoch]
        inside = np.zeros(len(t), dtype=bool)
        for a, b in windows:
            inside |= (t >= a - EDGE_S) & (t < b - EDGE_S)
        rank = np.zeros(len(t), dtype=int)
        el = self.elevation_rad if self.elevation_rad is not None else np.zeros(len(t))
        for k in np.unique(epoch[inside]):
            rows = np.flatnonzero(epoch == k)
            rank[rows[np.argsort(-el[rows], kind="stable")]] = np.arange(len(rows))
        return self.subset(~inside | (rank < keep))


def satellites(obs: Observations, eph: Ephemerides, klob: Klobuchar | None, rough_t: np.ndarray,
               rough_ecef: np.ndarray, glonass: GlonassEphemerides | None = None) -> Satellites:
    """The filter's satellites of every epoch of ``obs`` (see the module docstring), all rows at
    once. ``rough_t`` (GPS seconds since the GPS epoch) and ``rough_ecef`` are positions of the
    receiver along the drive (its own fixes or single-point ones): each epoch takes the nearest
    for its atmosphere and elevations, and from it its clock (the median of its pseudoranges'
    residuals) for its time."""
    if not len(rough_t):
        raise InputError("no receiver position to start from: tight coupling needs fixes for each epoch's rough "
                         "position", source=obs.source)
    order = np.argsort(obs.time_s, kind="stable")
    tag = obs.time_s[order]
    sat = obs.sat[order]
    pr, dop, cn0, freq = spp.signals(sat, {k: v[order] for k, v in obs.values.items()})
    system = np.array([str(x)[:1] for x in sat])
    epochs, epoch = np.unique(tag, return_inverse=True)
    counts = {"epochs": int(len(epochs)), "satellites": 0, "below_mask": 0, "without_doppler": 0,
              "without_ephemeris": 0}
    keep = np.isfinite(pr) & (system != "R") if glonass is None else np.isfinite(pr)
    kep = keep & (system != "R")
    glo = keep & (system == "R")
    rec = np.full(len(sat), -1, dtype=np.int64)
    healthy = np.nan_to_num(eph.health, nan=1.0) == 0.0
    rec[kep] = orbits.records_at(eph.sat, eph.toe_s, healthy, sat[kep], tag[kep], orbits.MAX_AGE_S)
    if glonass is not None and glo.any():
        rec[glo] = orbits.records_at(glonass.sat, glonass.toe_s, glonass.health == 0, sat[glo], tag[glo],
                                     glonass_orbits.MAX_AGE_S)
    counts["without_ephemeris"] = int((keep & (rec < 0)).sum())
    rows = np.flatnonzero(keep & (rec >= 0))
    pos, vel, clk, drift, f = spp.at_transmission(eph, glonass, system[rows], rec[rows], tag[rows], pr[rows],
                                                  freq[rows])
    # each epoch's rough position: the nearest in time
    rt = np.asarray(rough_t, dtype=float)
    j = np.clip(np.searchsorted(rt, epochs), 1, max(len(rt) - 1, 1)) if len(rt) > 1 else np.zeros(len(epochs), int)
    near = np.where(np.abs(rt[np.maximum(j - 1, 0)] - epochs) <= np.abs(rt[j] - epochs), np.maximum(j - 1, 0), j)
    rx_ep = np.asarray(rough_ecef, dtype=float)[near]
    lat_ep, lon_ep, h_ep = pymap3d.ecef2geodetic(rx_ep[:, 0], rx_ep[:, 1], rx_ep[:, 2], deg=False)
    ep = epoch[rows]
    rx = rx_ep[ep]
    rng, los = geometry.ranges(pos, rx)
    lat, lon, h = lat_ep[ep], lon_ep[ep], h_ep[ep]
    az, el = geometry.azimuth_elevation(lat, lon, los)
    iono, trop = spp.atmosphere_m(klob, lat, lon, h, az, el, tag[rows], f)
    var = spp.pseudorange_variance(cn0[rows], iono, el)
    range_m = pr[rows] + C_M_S * clk - iono - trop
    # the epoch's receiver clock (m): the median residual at its rough position
    resid = range_m - rng
    clock = np.zeros(len(epochs))
    by = np.argsort(ep, kind="stable")
    bounds = np.searchsorted(ep[by], np.arange(len(epochs) + 1))
    for k in np.flatnonzero(np.diff(bounds)):
        clock[k] = float(np.median(resid[by[bounds[k]:bounds[k + 1]]]))
    rate = -C_M_S / f * dop[rows] + C_M_S * drift
    rate -= geometry.OMEGA_E / C_M_S * (vel[:, 0] * rx[:, 1] - vel[:, 1] * rx[:, 0])
    up = el >= spp.ELEVATION_MASK_RAD
    counts["below_mask"] = int((~up).sum())
    names, ids = np.unique(sat[rows], return_inverse=True)
    table = np.column_stack([[SYSTEM_INDEX[c] for c in system[rows]], ids + 1, pos, vel, range_m, var,
                             rate, spp.doppler_variance(cn0[rows]), spp.atmosphere_variance(iono, el)])[up]
    counts["satellites"] = int(len(table))
    counts["without_doppler"] = int((~np.isfinite(table[:, 10])).sum())
    per_epoch = np.bincount(ep[up], minlength=len(epochs))
    t = epochs - clock / C_M_S
    week = int(t[0] // WEEK_S)
    return Satellites(t - week * WEEK_S, week, np.concatenate([[0], np.cumsum(per_epoch)]).astype(np.int64),
                      np.ascontiguousarray(table), [str(x) for x in names], counts, el[up])
