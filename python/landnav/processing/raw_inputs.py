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

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pymap3d

from landnav.errors import InputError
from landnav.gpstime import WEEK_S
from landnav.gnss import fixes as gnss_fixes
from landnav.gnss import spp
from landnav.gnss.tight import Satellites, satellites
from landnav.types import GnssPositions

if TYPE_CHECKING:
    from landnav.config import Config


def read_tight(gnss_path: Path, nav_paths: list[Path], pivot_week: int | None = None,
               rough: GnssPositions | None = None, rough_week: int | None = None
               ) -> tuple[GnssPositions, Satellites, int, dict[str, Any]]:
    """The fixes (single-point ones, or ``rough`` where given), the satellites, the GPS week and
    the counts of a raw GNSS file. ``rough``: the receiver's own fixes (seconds of week
    ``rough_week``), for each epoch's rough position instead of single-point fixes."""
    from landnav.io.raw_gnss import read_raw_gnss
    raw = read_raw_gnss(gnss_path, nav_paths, pivot_week)
    nav = raw.navigation
    klob_from = "GPS" if "GPS" in nav.klobuchar else next(iter(nav.klobuchar), None)
    klob = nav.klobuchar.get(klob_from) if klob_from else None
    notes: dict[str, Any] = {"sources": raw.sources, "reader_counts": raw.counts, "klobuchar_from": klob_from}
    if rough is None:
        fixes, counts = spp.solve(raw.observations, nav.ephemerides, klob, raw.observations.approx_position_ecef_m,
                                  nav.glonass)
        if not fixes:
            raise InputError(f"no epoch of the raw GNSS could be solved ({counts['epochs']} epochs): tight coupling "
                             "needs single-point fixes to start from", source=gnss_path)
        gnss, week = gnss_fixes.positions(fixes, f"single-point fixes of {gnss_path}")
        notes["single_point"] = counts
        rough_t, rough_ecef = gnss.time_s + week * WEEK_S, np.array([f.ecef_m for f in fixes])
    else:
        gnss = rough
        week = int(rough_week) if rough_week is not None else int(raw.observations.time_s[0] // WEEK_S)
        x, y, z = pymap3d.geodetic2ecef(rough.lat_rad, rough.lon_rad, rough.height_m, deg=False)
        rough_t, rough_ecef = rough.time_s + week * WEEK_S, np.column_stack([x, y, z])
    # the filter's code is not smoothed (gnss.tight): the fixes are only where it starts
    sats = satellites(raw.observations, nav.ephemerides, klob, rough_t, rough_ecef, nav.glonass)
    if sats.week != week:
        raise InputError(f"the raw GNSS is in GPS week {sats.week}, the fixes in week {week}: one week per run",
                         source=gnss_path)
    notes["satellites"] = sats.counts
    return gnss, sats, week, {"raw_gnss": notes}


def nav_paths(cfg: Config, given: Sequence[str | Path] = ()) -> list[Path]:
    """The navigation files of a run: ``input.gnss_nav`` (separated by commas, relative to the
    configuration), then those ``given`` on the command line."""
    out = []
    for item in (p.strip() for p in cfg.get("input", "gnss_nav").split(",")):
        if item:
            p = Path(item)
            out.append(p if p.is_absolute() or cfg.base_dir is None else cfg.base_dir / p)
    return out + [Path(p) for p in given]
