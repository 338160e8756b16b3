"""Checks the data types run on construction: shapes, finite values, strictly increasing
time, geodetic ranges; each failure is an InputError naming the file line or sample."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from landnav.errors import InputError
from landnav.units import DEG


def where(source: str, lines: np.ndarray | None, i: int) -> dict[str, Any]:
    """Keyword arguments for InputError locating record ``i`` (file line or sample index)."""
    if lines is not None:
        return {"source": source, "line": int(lines[i])}
    return {"source": f"{source}, sample {i}"}


def _float_array(name: str, a: ArrayLike, shape_tail: tuple[int, ...], source: str) -> np.ndarray:
    arr = np.asarray(a, dtype=np.float64)  # views stay views; the core makes its own contiguous
    if arr.ndim != 1 + len(shape_tail) or arr.shape[1:] != shape_tail:
        want = "(n" + "".join(f", {s}" for s in shape_tail) + ")"
        raise InputError(f"{name}: expected shape {want}, got {arr.shape}", source=source)
    return arr


def check_finite(name: str, arr: ArrayLike, source: str, lines: np.ndarray | None,
                 time_s: np.ndarray | None = None, allow_inf: bool = False) -> None:
    """An InputError at the first record with a non-finite value, naming its file line or
    sample index, and its time when ``time_s`` is given (a time that is not finite counts
    too). ``allow_inf``: only NaN is bad (an infinite std marks a sample not to be used)."""
    a = np.asarray(arr, dtype=float)
    # a finite sum proves every value finite (a NaN or an infinity would carry into it): one
    # pass without a temporary, the usual case; an overflowing sum falls through to the scan
    if np.isfinite(a.sum()) and (time_s is None or np.isfinite(np.sum(time_s, dtype=float))):
        return
    rows = a.reshape(len(a), -1)
    bad = (np.isnan(rows) if allow_inf else ~np.isfinite(rows)).any(axis=1)
    if time_s is not None:
        bad |= ~np.isfinite(np.asarray(time_s, dtype=float))
    if bad.any():
        i = int(np.argmax(bad))
        value = rows[i].tolist()[0] if a.ndim == 1 else rows[i].tolist()
        at = f" at {float(time_s[i]):.3f} s" if time_s is not None else ": not finite"
        raise InputError(f"{name} is {value}{at}", **where(source, lines, i))


def check_time(time_s: np.ndarray, source: str, lines: np.ndarray | None) -> None:
    """Finite and strictly increasing; a repeated stamp and a step back are told apart."""
    check_finite("time", time_s, source, lines)
    if len(time_s) < 2:
        return
    d = np.diff(time_s)
    bad = d <= 0
    if bad.any():
        i = int(np.argmax(bad)) + 1
        what = "duplicate time stamp" if d[i - 1] == 0 else "time goes backwards"
        raise InputError(f"{what}: {float(time_s[i])!r} s after {float(time_s[i - 1])!r} s",
                         **where(source, lines, i))


def _lengths_agree(source: str, n: int, **arrays: np.ndarray | None) -> None:
    _lengths_match(source, n, arrays)


def _lengths_match(source: str, n: int, arrays: Mapping[str, np.ndarray | None],
                   counted: tuple[str, str] = ("rows", "time")) -> None:
    """Every array ``n`` long, else one error naming it: "lat_rad has 9 rows, time has 10"
    (``counted``: what a length counts and what ``n`` is the length of)."""
    unit, of = counted
    for name, a in arrays.items():
        if a is not None and len(a) != n:
            raise InputError(f"{name} has {len(a)} {unit}, {of} has {n}", source=source)


def _check_geodetic(lat_rad: ArrayLike, lon_rad: ArrayLike, source: str, lines: np.ndarray | None) -> None:
    for name, a, lo, hi in (("latitude", lat_rad, -90.0, 90.0), ("longitude", lon_rad, -180.0, 360.0)):
        r = np.atleast_1d(a)
        # the range by the extremes first: two passes, no temporary (a whole trajectory's check)
        if len(r) and (lo - 1e-9) * DEG <= r.min() and r.max() <= (hi + 1e-9) * DEG:
            continue
        deg = r / DEG
        bad = (deg < lo - 1e-9) | (deg > hi + 1e-9)
        if bad.any():
            i = int(np.argmax(bad))
            raise InputError(f"{name} {float(deg[i])!r} deg is outside [{lo:g}, {hi:g}]", **where(source, lines, i))


def _check_columns(obj: Any, names: tuple[str, ...]) -> None:
    src = obj.source
    object.__setattr__(obj, "time_s", _float_array("time", obj.time_s, (), src))
    n = len(obj.time_s)
    if n == 0:
        raise InputError("no records", source=src)
    for name in names:
        object.__setattr__(obj, name, _float_array(name, getattr(obj, name), (3,), src))
    _lengths_agree(src, n, lines=obj.lines, **{k: getattr(obj, k) for k in names})
    check_time(obj.time_s, src, obj.lines)
    for name in names:
        a = getattr(obj, name)
        # a column that is NaN throughout is a quantity the engine does not estimate (thesis mode
        # has no covariance); NaN among numbers is damage, and an error
        if not (len(a) and np.isnan(a).all()):
            check_finite(name, a, src, obj.lines)
