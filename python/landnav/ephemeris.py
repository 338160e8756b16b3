"""Broadcast ephemerides as the satellites send them: one record per satellite and issue, the
Keplerian elements, clock polynomial and group delays of GPS LNAV, Galileo and BeiDou D1/D2
(IS-GPS-200, the Galileo OS SIS ICD, the BeiDou B1I ICD), and the ionosphere's broadcast
parameters. Readers fill it (``landnav.io.rinex_nav``); ``landnav.gnss.orbits`` turns it into
satellite positions and clocks.

Every time is on one scale: GPS seconds since the GPS epoch (1980-01-06), a BeiDou time (14 s
behind GPS, its week 0 GPS week 1356) moved onto it. ``toe_sow_s`` keeps the time of ephemeris
in its own system's seconds of week, which the orbit's node longitude needs.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from landnav.checks import _lengths_match
from landnav.errors import InputError

SYSTEMS = {"G": "GPS", "E": "Galileo", "C": "BeiDou"}
ELEMENTS = ("af0", "af1", "af2", "iode", "crs", "delta_n", "m0", "cuc", "e", "cus", "sqrt_a", "toe_sow_s", "cic",
            "omega0", "cis", "i0", "crc", "omega", "omega_dot", "idot", "week", "accuracy_m", "health", "tgd_s",
            "tgd2_s", "iodc", "transmit_sow_s")


@dataclass(frozen=True, eq=False)
class Ephemerides:
    """Broadcast ephemeris records (arrays of one length ``n``).

    Attributes
    ----------
    sat : ndarray of str, shape (n,)
        "G05", "E11", "C02": system letter and PRN.
    toc_s, toe_s : ndarray, shape (n,)
        Time of clock and of ephemeris, GPS seconds since the GPS epoch.
    af0 (s), af1 (s/s), af2 (s/s^2), iode, crs (m), delta_n (rad/s), m0 (rad), cuc (rad), e,
    cus (rad), sqrt_a (m^0.5), toe_sow_s (s of the system's week), cic (rad), omega0 (rad),
    cis (rad), i0 (rad), crc (m), omega (rad), omega_dot (rad/s), idot (rad/s), week (the
    system's), accuracy_m, health, tgd_s, tgd2_s, iodc, transmit_sow_s : ndarray, shape (n,)
        As broadcast. ``tgd_s`` is GPS's TGD, BeiDou's TGD1 (B1I) or Galileo's BGD E5b/E1 (the
        E1 single-frequency user's); ``tgd2_s`` BeiDou's TGD2 or Galileo's BGD E5a/E1.
    lines : ndarray of int, shape (n,)
        The file line of each record's first line.
    """

    sat: np.ndarray
    toc_s: np.ndarray
    toe_s: np.ndarray
    elements: dict[str, np.ndarray]
    source: str = "<array>"
    lines: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        n = len(self.sat)
        missing = [k for k in ELEMENTS if k not in self.elements]
        if missing:
            raise InputError(f"ephemerides without {', '.join(missing)}", source=self.source)
        _lengths_match(self.source, n, {"toc_s": self.toc_s, "toe_s": self.toe_s, **self.elements}, ("records", "sat"))

    def __len__(self) -> int:
        return len(self.sat)

    def __getattr__(self, name: str) -> np.ndarray:
        try:
            out: np.ndarray = self.__dict__["elements"][name]
            return out
        except KeyError:
            raise AttributeError(name) from None

    @property
    def system(self) -> np.ndarray:
        """The system letter of each record ("G", "E", "C")."""
        return np.array([s[0] for s in self.sat])

    @classmethod
    def from_records(cls, records: list[dict[str, Any]], source: str) -> Ephemerides:
        """Records (dicts of ``sat``, ``toc_s``, ``toe_s`` and the elements, a missing element
        NaN; ``line`` where a file gave them) in (satellite, toe, toc) order."""
        recs = sorted(records, key=lambda r: (r["sat"], r["toe_s"], r["toc_s"]))
        lines = np.array([r["line"] for r in recs]) if recs and all("line" in r for r in recs) else None
        return cls(np.array([r["sat"] for r in recs], dtype=str), np.array([r["toc_s"] for r in recs], dtype=float),
                   np.array([r["toe_s"] for r in recs], dtype=float),
                   {k: np.array([r.get(k, np.nan) for r in recs], dtype=float) for k in ELEMENTS}, source, lines)

    def select(self, keep: np.ndarray) -> Ephemerides:
        """The records where ``keep`` (a mask or indices)."""
        return Ephemerides(self.sat[keep], self.toc_s[keep], self.toe_s[keep],
                           {k: v[keep] for k, v in self.elements.items()}, self.source,
                           None if self.lines is None else self.lines[keep])


@dataclass(frozen=True)
class Klobuchar:
    """The broadcast ionosphere model's eight coefficients (IS-GPS-200 20.3.3.5.2.5):
    ``alpha`` (s, s/semicircle, s/semicircle^2, s/semicircle^3) and ``beta`` (s, ...)."""

    alpha: tuple[float, float, float, float]
    beta: tuple[float, float, float, float]


@dataclass(frozen=True)
class NavigationData:
    """What a navigation file holds: the Keplerian ephemerides (GPS, Galileo, BeiDou), the
    ionosphere parameters by system ("GPS", "BDS"), GPS - UTC in seconds where the header gives
    it, counts of the records not read (by system), and GLONASS's ephemerides where there are
    any."""

    ephemerides: Ephemerides
    klobuchar: dict[str, Klobuchar]
    leap_seconds: int | None
    skipped: dict[str, int]
    glonass: GlonassEphemerides | None = None


def merged(*navs: NavigationData) -> NavigationData:
    """Several sets of navigation data as one: the records of all, in (satellite, toe) order, a
    record given twice kept once; the first set's ionosphere parameters and leap seconds where
    two give them."""
    parts = [n.ephemerides for n in navs]
    sat = np.concatenate([e.sat.astype(str) for e in parts])
    toe = np.concatenate([e.toe_s for e in parts])
    toc = np.concatenate([e.toc_s for e in parts])
    el = {k: np.concatenate([e.elements[k] for e in parts]) for k in ELEMENTS}
    order = np.lexsort((el["iode"], toc, toe, sat))
    keep = [int(i) for j, i in enumerate(order)
            if j == 0 or (sat[i], toe[i], toc[i], el["iode"][i]) != (sat[order[j - 1]], toe[order[j - 1]],
                                                                   toc[order[j - 1]], el["iode"][order[j - 1]])]
    lines = [e.lines if e.lines is not None else np.full(len(e), -1) for e in parts]
    eph = Ephemerides(sat[keep], toc[keep], toe[keep], {k: v[keep] for k, v in el.items()},
                      ", ".join(dict.fromkeys(e.source for e in parts)), np.concatenate(lines)[keep])
    klob: dict[str, Klobuchar] = {}
    skipped: dict[str, int] = {}
    for n in reversed(navs):
        klob |= n.klobuchar
    for n in navs:
        for s, k in n.skipped.items():
            skipped[s] = skipped.get(s, 0) + k
    leap = next((n.leap_seconds for n in navs if n.leap_seconds is not None), None)
    glo = [n.glonass for n in navs if n.glonass is not None and len(n.glonass)]
    glonass = None
    if glo:
        g_sat = np.concatenate([g.sat.astype(str) for g in glo])
        g_toe = np.concatenate([g.toe_s for g in glo])
        c = {f: np.concatenate([getattr(g, f) for g in glo]) for f in
             ("pos_m", "vel_m_s", "acc_m_s2", "tau_n_s", "gamma_n", "channel", "health")}
        both = GlonassEphemerides(g_sat, g_toe, c["pos_m"], c["vel_m_s"], c["acc_m_s2"], c["tau_n_s"], c["gamma_n"],
                                  c["channel"], c["health"], ", ".join(dict.fromkeys(g.source for g in glo)))
        order = np.lexsort((g_toe, g_sat))
        first = [int(i) for j, i in enumerate(order)
                 if j == 0 or (g_sat[i], g_toe[i]) != (g_sat[order[j - 1]], g_toe[order[j - 1]])]
        glonass = both.select(np.array(first, dtype=int))
    return NavigationData(eph, klob, leap, skipped, glonass)


@dataclass(frozen=True, eq=False)
class GlonassEphemerides:
    """GLONASS broadcast ephemerides (ICD GLONASS 5.1, 4.4): per record the satellite's PZ-90
    position, velocity and luni-solar acceleration at ``toe_s``, its clock (``tau_n_s``,
    ``gamma_n``: offset -tau_n + gamma_n (t - toe)), its FDMA frequency channel and health.

    Attributes
    ----------
    sat : ndarray of str, shape (n,)
        "R01" ... by orbital slot.
    toe_s : ndarray, shape (n,)
        GPS seconds since the GPS epoch (the broadcast UTC(SU) time moved onto GPS time).
    pos_m, vel_m_s, acc_m_s2 : ndarray, shape (n, 3)
    tau_n_s, gamma_n, channel, health : ndarray, shape (n,)
    """

    sat: np.ndarray
    toe_s: np.ndarray
    pos_m: np.ndarray
    vel_m_s: np.ndarray
    acc_m_s2: np.ndarray
    tau_n_s: np.ndarray
    gamma_n: np.ndarray
    channel: np.ndarray
    health: np.ndarray
    source: str = "<array>"
    lines: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        _lengths_match(self.source, len(self.sat), {k: getattr(self, k) for k in (
            "toe_s", "pos_m", "vel_m_s", "acc_m_s2", "tau_n_s", "gamma_n", "channel", "health")}, ("records", "sat"))

    def __len__(self) -> int:
        return len(self.sat)

    def select(self, keep: np.ndarray) -> GlonassEphemerides:
        return GlonassEphemerides(self.sat[keep], self.toe_s[keep], self.pos_m[keep], self.vel_m_s[keep],
                                  self.acc_m_s2[keep], self.tau_n_s[keep], self.gamma_n[keep], self.channel[keep],
                                  self.health[keep], self.source, None if self.lines is None else self.lines[keep])

    @staticmethod
    def empty(source: str = "<array>") -> GlonassEphemerides:
        z = np.zeros(0)
        return GlonassEphemerides(np.zeros(0, dtype=str), z, np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)), z, z,
                                  np.zeros(0, dtype=int), z, source)
