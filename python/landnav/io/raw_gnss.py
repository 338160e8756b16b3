"""Raw GNSS inputs by content, whatever their names: observations from a RINEX 3 observation
file, a u-blox log's RXM-RAWX or the phone's .nex, navigation data from RINEX navigation files
and from the observation file itself where it carries its own (RXM-SFRBX, a .nex's subframes),
merged."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from landnav.ephemeris import NavigationData, merged
from landnav.errors import InputError
from landnav.io.formats import content_format
from landnav.observations import Observations


@dataclass
class RawGnss:
    """Observations, the navigation data to solve them with, and the readers' counts."""

    observations: Observations
    navigation: NavigationData
    sources: dict[str, list[str]]
    counts: dict[str, dict[str, int]] = field(default_factory=dict)


def _rinex_head(path: Path) -> tuple[str, str]:
    """A RINEX file's version and type (its first line's columns 1-9 and 21)."""
    with path.open("rb") as f:
        head = f.readline().decode("ascii", "replace")
    return head[:9].strip(), head[20:21]


def read_rinex_observations(path: str | Path) -> Observations:
    """A RINEX 2 or 3 observation file, by its version."""
    path = Path(path)
    if _rinex_head(path)[0].startswith("2"):
        from landnav.io.rinex2_obs import read_rinex2_obs
        return read_rinex2_obs(path)
    from landnav.io.rinex_obs import read_rinex_obs
    return read_rinex_obs(path)


def read_raw_gnss(obs_path: str | Path, nav_paths: Sequence[str | Path] = (),
                  pivot_week: int | None = None) -> RawGnss:
    """The observations of ``obs_path`` and every navigation file's data merged with its own.
    ``pivot_week`` dates a .nex's ten-bit broadcast week (see ``io.nex``)."""
    obs_path = Path(obs_path)
    fmt = content_format(obs_path)
    navs: list[NavigationData] = []
    counts: dict[str, dict[str, int]] = {}
    if fmt == "nex":
        from landnav.io.nex import read_nex
        log = read_nex(obs_path, pivot_week)
        obs = log.observations
        counts[obs_path.name] = log.counts
        if len(log.navigation.ephemerides):
            navs.append(log.navigation)
    elif fmt == "ubx":
        from landnav.io.ubx_raw import read_ubx_raw
        log = read_ubx_raw(obs_path)
        obs = log.observations
        counts[obs_path.name] = log.counts
        if len(log.navigation.ephemerides):
            navs.append(log.navigation)
    elif fmt == "rinex" and _rinex_head(obs_path)[1] == "O":
        obs = read_rinex_observations(obs_path)
    elif fmt == "rinex":
        raise InputError("a RINEX navigation file: give it as --nav, and the observations as the file", source=obs_path)
    else:
        raise InputError("not a raw GNSS observation file landnav reads (RINEX 3 observations, a u-blox log with "
                         "RXM-RAWX, or the phone's .nex)"
                         + (f"; its content is {fmt}" if fmt else ""), source=obs_path)
    from landnav.io.rinex_nav import read_rinex_nav
    for p in nav_paths:
        p = Path(p)
        if content_format(p) != "rinex" or _rinex_head(p)[1] != "N":
            raise InputError("not a RINEX navigation file (its first line must be a 'RINEX VERSION / TYPE' of type N)",
                             source=p, line=1)
        navs.append(read_rinex_nav(p))
    if not navs:
        raise InputError("no navigation data: the file carries no ephemerides; give RINEX navigation files with --nav",
                         source=obs_path)
    nav = merged(*navs) if len(navs) > 1 else navs[0]
    return RawGnss(obs, nav, {"observations": [str(obs_path)], "navigation": [str(Path(p)) for p in nav_paths]},
                   counts)
