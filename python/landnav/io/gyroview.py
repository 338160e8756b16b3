"""Gyroview ASCII logs of the Crossbow RGA300CA (the 2004 study's unit).

No original file survives, so columns are found by their header names, tolerating case,
spacing and unit-suffix variants ("Yaw Rate (deg/s)", "yaw_rate_deg_s", "YawRate[deg/s]"),
separated by tabs, commas or spaces; time in s or ms. Degrees and g exist only in the file:
the returned :class:`GyroviewLog` is SI (rad, rad/s, m/s^2 with standard gravity). A restart of
logging (a header block again) starts a new block; a truncated last line is a counted warning;
a missing column, an unknown unit or a value beyond the sensor's range is an error naming the
file and line.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from landnav.errors import InputError, warn_counted
from landnav.types import ImuIncrements, check_time
from landnav.units import DEG, G0_M_S2

CANONICAL = ("time", "roll", "pitch", "yaw_rate", "accel_x", "accel_y", "accel_z")
_NAMES = {
    "time": "time", "t": "time", "timestamp": "time",
    "roll": "roll", "rollangle": "roll", "pitch": "pitch", "pitchangle": "pitch",
    "yawrate": "yaw_rate", "yaw": "yaw_rate", "zrate": "yaw_rate", "ratez": "yaw_rate",
    "xaccel": "accel_x", "accelx": "accel_x", "xacc": "accel_x", "ax": "accel_x",
    "yaccel": "accel_y", "accely": "accel_y", "yacc": "accel_y", "ay": "accel_y",
    "zaccel": "accel_z", "accelz": "accel_z", "zacc": "accel_z", "az": "accel_z",
}
# unit spellings -> (kind, factor to SI)
_UNITS = {
    "s": ("time", 1.0), "sec": ("time", 1.0), "ms": ("time", 1e-3), "msec": ("time", 1e-3),
    "deg": ("angle", DEG), "degrees": ("angle", DEG), "rad": ("angle", 1.0),
    "deg/s": ("rate", DEG), "degs": ("rate", DEG), "deg/sec": ("rate", DEG), "dps": ("rate", DEG),
    "rad/s": ("rate", 1.0), "rads": ("rate", 1.0),
    "g": ("accel", G0_M_S2), "mg": ("accel", 1e-3 * G0_M_S2), "m/s^2": ("accel", 1.0), "m/s2": ("accel", 1.0),
    "ms2": ("accel", 1.0),
}
_KIND = {"time": "time", "roll": "angle", "pitch": "angle", "yaw_rate": "rate",
         "accel_x": "accel", "accel_y": "accel", "accel_z": "accel"}
_DEFAULT_UNIT = {"time": "s", "angle": "deg", "rate": "deg/s", "accel": "g"}
HEADER = ("Time (s)", "Roll (deg)", "Pitch (deg)", "Yaw Rate (deg/s)", "X Accel (g)", "Y Accel (g)", "Z Accel (g)")


@dataclass(frozen=True, eq=False)
class GyroviewLog:
    """One logging block: time (s), roll and pitch outputs (rad), yaw rate (rad/s), specific
    force (m/s^2, body forward-right-down), and the file lines of the records."""

    time_s: np.ndarray
    roll_rad: np.ndarray
    pitch_rad: np.ndarray
    yaw_rate_rad_s: np.ndarray
    f_b: np.ndarray
    source: str = "<array>"
    lines: np.ndarray | None = field(default=None, repr=False)

    def __len__(self) -> int:
        return len(self.time_s)

    @property
    def rate_hz(self) -> float:
        return 1.0 / float(np.median(np.diff(self.time_s)))

    def between(self, a: float, b: float) -> GyroviewLog:
        """The records at times ``a <= t <= b`` (the log itself when that is all of it)."""
        keep = (self.time_s >= a - 1e-9) & (self.time_s <= b + 1e-9)
        if keep.all():
            return self
        return GyroviewLog(self.time_s[keep], self.roll_rad[keep], self.pitch_rad[keep], self.yaw_rate_rad_s[keep],
                           self.f_b[keep], self.source, None if self.lines is None else self.lines[keep])


def _split(line: str) -> list[str]:
    if "\t" in line:
        return [f.strip() for f in line.split("\t")]
    if "," in line:
        return [f.strip() for f in line.split(",")]
    return line.split()


def _parse_header(fields: list[str], path, lineno) -> list[tuple[str, float]]:
    cols = []
    for f in fields:
        m = re.match(r"^\s*(.*?)\s*(?:[\(\[]\s*([^\)\]]*?)\s*[\)\]])?\s*$", f)
        name, unit = m.group(1), m.group(2)
        key = re.sub(r"[\s_\-]", "", name.lower())
        canon = _NAMES.get(key)
        if canon is None and unit is None:
            # a unit glued on with underscores: yaw_rate_deg_s, x_accel_g, time_ms
            for u in sorted(_UNITS, key=len, reverse=True):
                tail = u.replace("/", "_").replace("^", "")
                if name.lower().endswith("_" + tail):
                    base = re.sub(r"[\s_\-]", "", name.lower()[: -len(tail) - 1])
                    if base in _NAMES:
                        canon, unit = _NAMES[base], u
                        break
        if canon is None:
            cols.append((None, 1.0))
            continue
        kind = _KIND[canon]
        unit = (unit or _DEFAULT_UNIT[kind]).lower().replace(" ", "")
        if unit not in _UNITS or _UNITS[unit][0] != kind:
            raise InputError(f"column {f!r}: unknown unit {unit!r} for {canon.replace('_', ' ')} (expected one of "
                             f"{', '.join(u for u, (k, _) in _UNITS.items() if k == kind)})", source=path, line=lineno)
        cols.append((canon, _UNITS[unit][1]))
    found = [c for c, _ in cols if c]
    missing = [c for c in CANONICAL if c not in found]
    if missing:
        raise InputError(f"header lacks {', '.join(missing)}: found columns {fields}", source=path, line=lineno)
    return cols


def _is_header(fields: list[str]) -> bool:
    try:
        [float(f) for f in fields]
        return False
    except ValueError:
        return True


def read_gyroview_blocks(path: str | Path, *, yaw_rate_range_deg_s: float = 100.0,
                         accel_range_g: float = 2.0) -> list[GyroviewLog]:
    """All logging blocks of a Gyroview file (a repeated header starts a new block)."""
    path = Path(path)
    try:
        text = path.read_text(errors="replace")
    except FileNotFoundError:
        raise InputError("file not found", source=path) from None
    lines = text.splitlines()
    if not text.strip():
        raise InputError("file is empty", source=path)
    blocks: list[tuple[list, list, list]] = []   # (columns, rows, line numbers)
    cols = None
    truncated = []
    for lineno, line in enumerate(lines, 1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        fields = _split(line)
        if _is_header(fields):
            if cols is not None and blocks and not blocks[-1][1]:
                pass  # two header lines in a row: the second wins
            cols = _parse_header(fields, path, lineno)
            blocks.append((cols, [], []))
            continue
        if cols is None:
            raise InputError("data before any header line (Time, Roll, Pitch, Yaw Rate, X/Y/Z Accel)", source=path, line=lineno)
        if len(fields) != len(cols):
            if lineno == len(lines) and len(fields) < len(cols):
                truncated.append(f"line {lineno}")
                continue
            raise InputError(f"expected {len(cols)} columns like the header, found {len(fields)}", source=path, line=lineno)
        try:
            vals = [float(f) for f in fields]
        except ValueError:
            bad = next(f for f in fields if not _is_float(f))
            raise InputError(f"{bad!r} is not a number", source=path, line=lineno) from None
        if not all(np.isfinite(vals)):
            raise InputError("a value is not finite", source=path, line=lineno)
        blocks[-1][1].append(vals)
        blocks[-1][2].append(lineno)
    if truncated:
        warn_counted("truncated last line left out", truncated, source=path)
    out = []
    if len([b for b in blocks if b[1]]) > 1:
        warn_counted("logging blocks (the header repeats: logging restarted)",
                     [f"line {b[2][0] - 1}" for b in blocks if b[1]], source=path)
    for cols, rows, nums in blocks:
        if not rows:
            continue
        d = np.array(rows)
        lines_a = np.array(nums)
        get = {c: d[:, i] * s for i, (c, s) in enumerate(cols) if c}
        t = get["time"]
        check_time(t, str(path), lines_a)
        f = np.stack([get["accel_x"], get["accel_y"], get["accel_z"]], -1)
        for name, vals, lim, unit, scale in (
            ("roll", get["roll"], 180.0, "deg", 1 / DEG), ("pitch", get["pitch"], 90.0, "deg", 1 / DEG),
            ("yaw rate", get["yaw_rate"], yaw_rate_range_deg_s, "deg/s", 1 / DEG),
            ("acceleration", f, accel_range_g, "g", 1 / G0_M_S2)):
            beyond = np.abs(vals) * scale > lim * (1 + 1e-9)
            if beyond.any():
                i = int(np.argmax(beyond.reshape(len(vals), -1).any(axis=1)))
                raise InputError(f"{name} {float(np.max(np.abs(vals[i])) * scale):.6g} {unit} is beyond the range "
                                 f"{lim:g} {unit}", source=path, line=int(lines_a[i]))
        out.append(GyroviewLog(t, get["roll"], get["pitch"], get["yaw_rate"], f, str(path), lines_a))
    if not out:
        raise InputError("no data lines", source=path)
    return out


def _is_float(s: str) -> bool:
    try:
        float(s)
        return True
    except ValueError:
        return False


def read_gyroview(path: str | Path, **ranges) -> GyroviewLog:
    """A Gyroview file of one logging block."""
    blocks = read_gyroview_blocks(path, **ranges)
    if len(blocks) > 1:
        raise InputError(f"{len(blocks)} logging blocks (logging restarted); read them with read_gyroview_blocks",
                         source=path)
    return blocks[0]


def write_gyroview(path: str | Path, log: GyroviewLog, sep: str = "\t") -> None:
    """The same layout: a header with units, then one record a line (s, deg, deg/s, g)."""
    from landnav.io.table import atomic_write_text
    cols = np.column_stack([log.time_s, log.roll_rad / DEG, log.pitch_rad / DEG, log.yaw_rate_rad_s / DEG,
                            log.f_b / G0_M_S2])
    fmt = sep.join(["%.6f"] * 4 + ["%.8f"] * 3) + "\n"
    atomic_write_text(path, sep.join(HEADER) + "\n" + "".join(map(fmt.__mod__, map(tuple, cols.tolist()))))


def increments(log: GyroviewLog) -> ImuIncrements:
    """The log as IMU increments: rates times the sample intervals, zero roll and pitch rates."""
    dt = np.diff(log.time_s, prepend=log.time_s[0] - 1.0 / log.rate_hz)
    dtheta = np.zeros((len(log), 3))
    dtheta[:, 2] = log.yaw_rate_rad_s * dt
    return ImuIncrements(log.time_s, dtheta, log.f_b * dt[:, None], log.source, log.lines,
                         first_dt_s=float(dt[0]))
