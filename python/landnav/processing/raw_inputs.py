"""Raw GNSS as a run's GNSS input, for the tightly coupled filter (``gnss.coupling = "tight"``):
the observations and navigation data read (``io.raw_gnss``: RINEX, a u-blox RXM log, the
phone's .nex), the single-point fixes of every epoch (``gnss.spp``, the code Doppler-smoothed as
``landnav spp`` does) and the filter's satellites (``gnss.tight``).

The fixes find what a run needs before its filter starts (the initial state, the standstills,
the mounting's first pass); the tightly coupled filter then takes the satellites instead of
them. A fix's time and every satellite epoch's is GPS time (the receiver's tag less its clock),
so no lag is estimated between them.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from landnav.errors import InputError
from landnav.gnss import fixes as gnss_fixes
from landnav.gnss import spp
from landnav.gnss.tight import Satellites, satellites
from landnav.types import GnssPositions


def read_tight(gnss_path: Path, nav_paths: list[Path], pivot_week: int | None = None
               ) -> tuple[GnssPositions, Satellites, int, dict[str, Any]]:
    """The single-point fixes, the satellites, the GPS week and the counts of a raw GNSS file."""
    from landnav.io.raw_gnss import read_raw_gnss
    raw = read_raw_gnss(gnss_path, nav_paths, pivot_week)
    nav = raw.navigation
    klob_from = "GPS" if "GPS" in nav.klobuchar else next(iter(nav.klobuchar), None)
    klob = nav.klobuchar.get(klob_from) if klob_from else None
    fixes, counts = spp.solve(raw.observations, nav.ephemerides, klob, raw.observations.approx_position_ecef_m,
                              nav.glonass)
    if not fixes:
        raise InputError(f"no epoch of the raw GNSS could be solved ({counts['epochs']} epochs): tight coupling needs "
                         "single-point fixes to start from", source=gnss_path)
    gnss, week = gnss_fixes.positions(fixes, f"single-point fixes of {gnss_path}")
    # the filter's code is not smoothed (gnss.tight): the fixes are only where it starts
    sats = satellites(raw.observations, nav.ephemerides, klob, fixes, nav.glonass)
    if sats.week != week:
        raise InputError(f"the raw GNSS spans GPS weeks {week} and {sats.week}: one week per run", source=gnss_path)
    notes = {"raw_gnss": {"sources": raw.sources, "reader_counts": raw.counts, "single_point": counts,
                          "klobuchar_from": klob_from, "satellites": sats.counts}}
    return gnss, sats, week, notes


def nav_paths(text: str, base: Path | None) -> list[Path]:
    """``input.gnss_nav``: navigation files separated by commas, relative to the configuration."""
    out = []
    for item in (p.strip() for p in text.split(",")):
        if item:
            p = Path(item)
            out.append(p if p.is_absolute() or base is None else base / p)
    return out
