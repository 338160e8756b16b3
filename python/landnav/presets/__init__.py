"""The configurations of the drive presets (``input.format``): what a phone, a comma2k19
segment or a WID trial needs, in landnav's TOML, each with why in its comments. A user's
configuration replaces them whole; ``landnav process --format NAME DRIVE`` without
``--config`` uses the preset's."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

NAMES = ("nsr", "comma2k19", "wid")


def config_path(name: str) -> Path:
    """The preset's configuration file, shipped in the package."""
    return Path(str(resources.files("landnav.presets") / f"{name}.toml"))
