"""A batch's manifest: the drives it lists (KF-GINS text files with a configuration, or
recorded drives read by a format's preset), checked whole before any task runs."""

from __future__ import annotations

import csv
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from landnav.errors import InputError


@dataclass
class Drive:
    """One drive of a manifest: KF-GINS text files (``imu``, ``gnss``, with a ``config``), or a
    recorded drive (``drive``, a folder or file, read by the preset ``fmt`` as ``landnav process
    --format`` reads it; ``config`` then defaults to the preset's). Paths are absolute."""
    name: str
    imu: str
    gnss: str
    config: str
    odometer: str = ""
    truth: str = ""
    overrides: dict = field(default_factory=dict)
    drive: str = ""
    fmt: str = ""


# the keys of a manifest's drive (TOML table or CSV column): KF-GINS text files, or a recorded
# drive and its format
DRIVE_KEYS = ("name", "imu", "gnss", "config", "odometer", "truth", "overrides", "drive", "format")


def _resolve(base: Path, p: str) -> str:
    return str((base / p).resolve()) if p else ""


def read_manifest(path: str | Path) -> list[Drive]:
    """A TOML (``config = ...``, ``format = ...`` and ``[[drive]]`` tables) or CSV manifest
    (columns name, imu, gnss, config, odometer, truth, drive, format, and ``section.key``
    override columns). A drive is KF-GINS text (imu, gnss, config) or a recorded drive (drive:
    its folder or file, format: its preset; the top-level format is the default for drives that
    name one). Paths are relative to the manifest. Missing files, duplicate names, unknown keys
    and columns, and drives that are neither or both are errors naming the drive."""
    path = Path(path)
    base = path.parent
    if not path.exists():
        raise InputError("manifest not found", source=path)
    rows: list[dict] = []
    if path.suffix.lower() == ".toml":
        try:
            doc = tomllib.loads(path.read_text())
        except tomllib.TOMLDecodeError as e:
            raise InputError(f"not valid TOML: {e}", source=path) from None
        unknown = set(doc) - {"config", "format", "drive"}
        if unknown:
            raise InputError(f"unknown top-level keys {sorted(unknown)}; expected 'config', 'format' and [[drive]] "
                             "tables", source=path)
        for d in doc.get("drive", []):
            bad = set(d) - set(DRIVE_KEYS)
            if bad:
                raise InputError(f"drive {d.get('name', '?')!r}: unknown keys {sorted(bad)}", source=path)
            # the default format is for the recorded drives only: a drive of text files has none
            fmt = d.get("format", doc.get("format", "") if d.get("drive") else "")
            rows.append({"config": doc.get("config", ""), **d, "format": fmt})
    elif path.suffix.lower() == ".csv":
        with path.open(newline="") as f:
            reader = csv.DictReader(f)
            # overrides come as section.key columns: a column "overrides" would be dropped below
            columns = [k for k in DRIVE_KEYS if k != "overrides"]
            bad = [c for c in reader.fieldnames or [] if c and "." not in c and c not in columns]
            if bad:
                raise InputError(f"unknown columns {bad}; expected {', '.join(columns)} and section.key overrides",
                                 source=path)
            for r in reader:
                ov: dict = {}
                for k, v in list(r.items()):
                    if k and "." in k and v not in (None, ""):
                        sec, key = k.split(".", 1)
                        ov.setdefault(sec, {})[key] = _csv_value(v)
                rows.append({k: v for k, v in r.items() if k and "." not in k} | {"overrides": ov})
    else:
        raise InputError("manifest must be .toml or .csv", source=path)
    if not rows:
        raise InputError("the manifest lists no drives", source=path)
    drives, seen = [], set()
    for r in rows:
        name = str(r.get("name") or "").strip()
        if not name:
            raise InputError("a drive without a name", source=path)
        if name in seen:
            raise InputError(f"duplicate drive name {name!r}", source=path)
        seen.add(name)
        check_drive_keys(name, r, path)
        d = Drive(name, *(_resolve(base, r.get(k) or "") for k in ("imu", "gnss", "config", "odometer", "truth")),
                  r.get("overrides") or {}, _resolve(base, r.get("drive") or ""), r.get("format") or "")
        for key in ("imu", "gnss", "config", "odometer", "truth", "drive"):
            p = getattr(d, key)
            if p and not Path(p).exists():
                what = "recorded drive" if key == "drive" else f"{key} file"
                raise InputError(f"drive {name!r}: {what} {p} not found", source=path)
        drives.append(d)
    return drives


def check_drive_keys(name: str, r: dict, path: Path) -> None:
    """A drive is KF-GINS text files with a configuration, or a recorded drive in a known format
    (its configuration the preset's unless given), never a mix."""
    from landnav.presets import NAMES

    if r.get("drive") or r.get("format"):
        if r.get("imu") or r.get("gnss"):
            raise InputError(f"drive {name!r}: either imu and gnss files or a recorded drive and its format, "
                             "not both", source=path)
        if not r.get("drive"):
            raise InputError(f"drive {name!r}: format {r['format']!r} but no recorded drive (drive = its folder "
                             "or file)", source=path)
        if r.get("format") not in NAMES:
            got = f"format {r['format']!r}" if r.get("format") else "no format"
            raise InputError(f"drive {name!r}: {got} for the recorded drive; the formats are {', '.join(NAMES)}",
                             source=path)
        return
    for key in ("imu", "gnss", "config"):
        if not r.get(key):
            raise InputError(f"drive {name!r}: no {key} file", source=path)


def _csv_value(v: str):
    for conv in (int, float):
        try:
            return conv(v)
        except ValueError:
            pass
    return {"true": True, "false": False}.get(v.lower(), v)


def check_overrides(drives: list[Drive], manifest: str) -> None:
    """Every drive's configuration and overrides load (unknown keys named) before any task runs."""
    from landnav import config as cfgmod
    from landnav.presets import config_path
    for d in drives:
        cfgmod.with_overrides(cfgmod.load(d.config or config_path(d.fmt)), d.overrides, f"{manifest}, drive {d.name!r}")
