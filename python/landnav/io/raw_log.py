"""What a raw GNSS log holds once read: its observations, the navigation data decoded from it,
and the reader's counts (the phone's .nex, a u-blox log's RXM-RAWX and RXM-SFRBX)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from landnav.ephemeris import NavigationData
from landnav.observations import Observations


@dataclass
class RawLog:
    observations: Observations
    navigation: NavigationData
    counts: dict[str, int]


def observations_from_rows(t: list[float], sat: list[str], code: list[str], pr: list[float], dop: list[float],
                           cn0: list[float], source: str, phase: list[float] | None = None,
                           lli: list[int] | None = None) -> Observations:
    """One row per (epoch, satellite) from one entry per signal (its pseudorange code "C1C",
    ...): the pseudorange, Doppler (D..), C/N0 (S..) and, where given, carrier phase (L..) with
    its loss-of-lock indicator; a satellite tracked on two signals has both in its row."""
    keys = sorted({(tt, s) for tt, s in zip(t, sat)})
    row = {key: i for i, key in enumerate(keys)}
    n = len(keys)
    values: dict[str, np.ndarray] = {}
    flags: dict[str, np.ndarray] = {}
    for j, (tt, s, c, p, d, q) in enumerate(zip(t, sat, code, pr, dop, cn0)):
        i = row[(tt, s)]
        for name, v in ((c, p), ("D" + c[1:], d), ("S" + c[1:], q)):
            values.setdefault(name, np.full(n, np.nan))[i] = v
        if phase is not None:
            values.setdefault("L" + c[1:], np.full(n, np.nan))[i] = phase[j]
            flags.setdefault("L" + c[1:], np.zeros(n, dtype=np.int8))[i] = lli[j] if lli is not None else 0
    for name in [c for c, v in values.items() if c[0] == "L" and not np.isfinite(v).any()]:
        del values[name]                 # no carrier phase tracked on that signal
        flags.pop(name, None)
    for name in values:
        if name[0] == "L":
            flags.setdefault(name, np.zeros(n, dtype=np.int8))
    return Observations(np.array([k[0] for k in keys], dtype=float), np.array([k[1] for k in keys], dtype=str),
                        values, flags, np.zeros(n, dtype=np.int8), source)
