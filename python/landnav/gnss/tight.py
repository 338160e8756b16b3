"""What the tightly coupled filter is given per epoch and satellite (``_core.integrate``'s
``satellites``): the satellite's position and velocity at transmission, and its code
pseudorange and range rate with everything the receiver's state does not change already
applied, with their variances.

Per satellite as in the single-point solution (``gnss.spp``): the transmission time from the
pseudorange, the broadcast orbit and clock (less the group delay), the Klobuchar and
Saastamoinen delays and the SIGMA-epsilon variance with the models' errors, the range rate
-lambda D plus the satellite's clock drift less the Sagnac rate, its variance by C/N0. The
atmosphere and the elevation need the receiver's position only roughly (a kilometre moves a
delay by millimetres): each epoch takes the nearest single-point fix's. The code is not
smoothed: a Hatch filter's error is correlated over its window, which the filter, taking each
epoch as independent, would count many times over.

An epoch's time is the receiver's tag less its clock over c, the clock interpolated between
the single-point fixes (a phone's tag may be a tenth of a second off GPS time).

Satellites below ``spp.ELEVATION_MASK_RAD`` are left out. The filter gates each satellite
alone, so a reflected signal costs that satellite, not the epoch.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from landnav.ephemeris import Ephemerides, GlonassEphemerides, Klobuchar
from landnav.errors import InputError
from landnav.gnss import geometry, spp
from landnav.gnss.fixes import fix_time_s
from landnav.gnss.geometry import C_M_S
from landnav.gpstime import WEEK_S
from landnav.observations import Observations

SYSTEM_INDEX = {"G": 0, "R": 1, "E": 2, "C": 3}     # the engine's clock states (error_state.rs)
COLUMNS = ("system", "satellite", "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s", "range_m", "range_var_m2",
           "rate_m_s", "rate_var")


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
        (none with 0), as a receiver under canopy or between buildings keeps the ones above it."""
        epoch = np.repeat(np.arange(len(self.time_s)), self.per_epoch())
        t = self.time_s[epoch]
        inside = np.zeros(len(t), dtype=bool)
        for a, b in windows:
            inside |= (t >= a) & (t < b)
        rank = np.zeros(len(t), dtype=int)
        el = self.elevation_rad if self.elevation_rad is not None else np.zeros(len(t))
        for k in np.unique(epoch[inside]):
            rows = np.flatnonzero(epoch == k)
            rank[rows[np.argsort(-el[rows], kind="stable")]] = np.arange(len(rows))
        return self.subset(~inside | (rank < keep))


def _rate_var(cn0: np.ndarray) -> np.ndarray:
    c = np.where(np.isfinite(cn0) & (cn0 > 0), cn0, 30.0)
    out: np.ndarray = spp.DOPPLER_SIGMA_M_S ** 2 * 10.0 ** ((45.0 - c) / 10.0)
    return out


def satellites(obs: Observations, eph: Ephemerides, klob: Klobuchar | None, fixes: list[spp.EpochFix],
               glonass: GlonassEphemerides | None = None) -> Satellites:
    """The filter's satellites of every epoch of ``obs`` (see the module docstring); ``fixes``
    are the single-point fixes of the same observations (``spp.solve``), for the rough
    position and the clock of each epoch."""
    if not fixes:
        raise InputError("no single-point fix in the raw GNSS: tight coupling needs one for the receiver's rough "
                         "position and clock", source=obs.source)
    fix_tag = np.array([f.time_s for f in fixes])
    fix_ecef = np.array([f.ecef_m for f in fixes])
    fix_clock = np.array([f.time_s - fix_time_s(f) for f in fixes])       # s
    order = np.argsort(obs.time_s, kind="stable")
    t_all = obs.time_s[order]
    bounds = np.flatnonzero(np.r_[True, np.diff(t_all) > 0, True])
    names: dict[str, int] = {}
    rows: list[np.ndarray] = []
    elevations: list[np.ndarray] = []
    times, offsets = [], [0]
    counts = {"epochs": 0, "satellites": 0, "below_mask": 0, "without_doppler": 0}
    for a, b in zip(bounds[:-1], bounds[1:]):
        tag = float(t_all[a])
        s = spp.satellites(eph, tag, obs.sat, obs.values, order[a:b], glonass)
        near = int(np.argmin(np.abs(fix_tag - tag)))
        times.append(tag - float(np.interp(tag, fix_tag, fix_clock)))
        counts["epochs"] += 1
        if len(s.sat):
            rx = fix_ecef[near]
            rng, delay, var, el = spp.delays(s, rx, tag, klob)
            up = el >= spp.ELEVATION_MASK_RAD
            counts["below_mask"] += int((~up).sum())
            rate = -C_M_S / s.freq_hz * s.doppler_hz + C_M_S * s.drift
            rate -= geometry.OMEGA_E / C_M_S * (s.vel[:, 0] * rx[1] - s.vel[:, 1] * rx[0])
            ids = [names.setdefault(str(n), len(names) + 1) for n in s.sat]
            block = np.column_stack([[SYSTEM_INDEX[c] for c in s.system], ids, s.pos, s.vel,
                                     s.pr_m + C_M_S * s.clock_s - delay, var, rate, _rate_var(s.cn0)])[up]
            counts["without_doppler"] += int((~np.isfinite(block[:, 10])).sum())
            rows.append(block)
            elevations.append(el[up])
            counts["satellites"] += len(block)
        offsets.append(offsets[-1] + (len(rows[-1]) if len(s.sat) else 0))
    t = np.array(times)
    week = int(t[0] // WEEK_S)
    table = np.concatenate(rows) if rows else np.zeros((0, len(COLUMNS)))
    elev = np.concatenate(elevations) if elevations else np.zeros(0)
    return Satellites(t - week * WEEK_S, week, np.array(offsets, dtype=np.int64), np.ascontiguousarray(table),
                      list(names), counts, elev)
