"""Recorded drives as their loggers write them, read whole by a named preset
(``input.format``): ``nsr`` (an Android phone's Nav Sensor Recorder folder), ``comma2k19`` (a
comma2k19 segment, its ``.npy`` folders or their CSV copies) and ``wid`` (a Wheel Inertial
Dataset ``GNSS.csv``). What their readers share is io/recorded.py."""

from __future__ import annotations

from pathlib import Path

from landnav.errors import InputError
from landnav.io.formats import RunInputs


def read_drive(fmt: str, path: str | Path, cfg) -> RunInputs:
    """The drive at ``path`` read by the preset ``fmt`` (see the module docstring)."""
    path = Path(path)
    if not path.exists():
        raise InputError("file or folder not found", source=path)
    if fmt == "nsr":
        from landnav.io.phone import read_nsr
        return read_nsr(path, cfg)
    if fmt == "comma2k19":
        from landnav.io.comma import read_comma2k19
        return read_comma2k19(path, cfg)
    if fmt == "wid":
        from landnav.io.wid import read_wid
        return read_wid(path, cfg)
    from landnav.presets import NAMES
    raise InputError(f"input.format = {fmt!r}: expected one of {', '.join(NAMES)}", source=cfg.source)
