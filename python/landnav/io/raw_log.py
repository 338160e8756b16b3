"""What a raw GNSS log holds once read: its observations, the navigation data decoded from it,
and the reader's counts (the phone's .nex, a u-blox log's RXM-RAWX and RXM-SFRBX)."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from landnav.ephemeris import NavigationData, merged
from landnav.observations import Observations


@dataclass
class RawLog:
    observations: Observations
    navigation: NavigationData
    counts: dict[str, int]


def navigation_of(source: str, lnav: Any, d1: Any, inav: Any) -> tuple[NavigationData, dict[str, int]]:
    """The Keplerian navigation data the GPS, BeiDou (D1, and D2 of the GEO satellites) and
    Galileo I/NAV collectors decoded, merged, and their counts of what failed its check."""
    parts = [lnav.navigation(source), d1.navigation(source), inav.navigation(source)]
    nav = merged(*[x for x in parts if len(x.ephemerides)] or parts[:1])
    return nav, {"gps_subframes_failed_parity": lnav.bad_parity, "beidou_subframes_failed_parity": d1.bad_parity,
                 "gps_subframes_incomplete": lnav.unreceived, "beidou_subframes_incomplete": d1.unreceived,
                 "galileo_pages_failed_crc": inav.bad_crc,
                 "ephemerides": len(nav.ephemerides)}


def with_glonass(nav: NavigationData, glo: Any, source: str,
                 channels: dict[str, int] | None = None) -> tuple[NavigationData, dict[str, int]]:
    """``nav`` with the GLONASS collector's ephemerides (each channel from ``channels`` where the
    strings gave none), and its counts."""
    glonass = glo.ephemerides(source, channels)
    return (replace(nav, glonass=glonass) if len(glonass) else nav,
            {"glonass_strings_failed_hamming": glo.bad_hamming, "glonass_ephemerides": len(glonass)})


def observations_from_rows(t: list[float], sat: list[str], code: list[str], pr: list[float], dop: list[float],
                           cn0: list[float], source: str, phase: list[float] | None = None,
                           lli: list[int] | None = None) -> Observations:
    """One row per (epoch, satellite) from one entry per signal (its pseudorange code "C1C",
    ...): the pseudorange, Doppler (D..), C/N0 (S..) and, where given, carrier phase (L..) with
    its loss-of-lock indicator; a satellite tracked on two signals has both in its row."""
    keys = sorted({(tt, s) for tt, s in zip(t, sat)})
    row = {key: i for i, key in enumerate(keys)}
    n = len(keys)
    at = np.array([row[(tt, s)] for tt, s in zip(t, sat)], dtype=np.int64)
    codes = np.asarray(code, dtype=str)
    values: dict[str, np.ndarray] = {}
    flags: dict[str, np.ndarray] = {}
    columns = [("C", pr), ("D", dop), ("S", cn0)] + ([("L", phase)] if phase is not None else [])
    for c in dict.fromkeys(code):        # the signals in the order first seen
        m = codes == c
        for letter, src in columns:
            name = c if letter == "C" else letter + c[1:]
            a = values.setdefault(name, np.full(n, np.nan))
            a[at[m]] = np.asarray(src, dtype=float)[m]
        if phase is not None:
            f = flags.setdefault("L" + c[1:], np.zeros(n, dtype=np.int8))
            if lli is not None:
                f[at[m]] = np.asarray(lli, dtype=np.int8)[m]
    for name in [c for c, v in values.items() if c[0] == "L" and not np.isfinite(v).any()]:
        del values[name]                 # no carrier phase tracked on that signal
        flags.pop(name, None)
    for name in values:
        if name[0] == "L":
            flags.setdefault(name, np.zeros(n, dtype=np.int8))
    return Observations(np.array([k[0] for k in keys], dtype=float), np.array([k[1] for k in keys], dtype=str),
                        values, flags, np.zeros(n, dtype=np.int8), source)
