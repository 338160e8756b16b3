"""Generic CSV and Parquet files, mapped by the configuration's ``[imu_columns]`` and
``[gnss_columns]``: which column is time (unit, epoch, time zone), which are the gyro and
accelerometer axes (rates or increments, in the named units), how the sensor is mounted
(``axes``: where the sensor's x, y, z point, e.g. "right,forward,up"), and the GNSS position,
std and velocity columns. Everything leaves here in landnav's frames and SI units, on GPS
time (seconds of week)."""

from __future__ import annotations

import difflib
from pathlib import Path

import numpy as np

from landnav.errors import InputError
from landnav.gpstime import GPS_EPOCH_UNIX_S, WEEK_S, leap_seconds
from landnav.types import GnssPositions, ImuIncrements
from landnav.units import DEG, G0_M_S2

DIRECTIONS = {"forward": (1, 0, 0), "back": (-1, 0, 0), "right": (0, 1, 0), "left": (0, -1, 0),
              "down": (0, 0, 1), "up": (0, 0, -1)}
TIME_SCALE = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}
GYRO_UNITS = {"rad/s": (1.0, True), "deg/s": (DEG, True), "rad": (1.0, False), "deg": (DEG, False)}
ACCEL_UNITS = {"m/s^2": (1.0, True), "g": (G0_M_S2, True), "mg": (G0_M_S2 * 1e-3, True), "m/s": (1.0, False)}


def axes_matrix(axes: str, source: str = "axes") -> np.ndarray:
    """``C_bs``: body (forward-right-down) from sensor axes, given where the sensor's x, y and
    z point ("forward,right,down" is the identity)."""
    names = [a.strip().lower() for a in axes.split(",")]
    if len(names) != 3 or any(n not in DIRECTIONS for n in names):
        raise InputError(f"axes = {axes!r}: expected three of {', '.join(DIRECTIONS)} (where the sensor's x, y, z "
                         "point), e.g. \"right,forward,up\"", source=source)
    c = np.array([DIRECTIONS[n] for n in names], dtype=float).T
    det = np.linalg.det(c)
    if abs(abs(det) - 1) > 1e-9:
        raise InputError(f"axes = {axes!r}: two sensor axes point along one line", source=source)
    if det < 0:
        raise InputError(f"axes = {axes!r} is a left-handed frame: one axis has the wrong sign "
                         "(a mirrored sensor cannot be mounted)", source=source)
    return c


def _read_parquet(path: Path) -> dict[str, np.ndarray]:
    import pyarrow.parquet as pq
    try:
        t = pq.read_table(path)
        return {str(n): t.column(n).to_numpy() for n in t.column_names}
    except Exception as e:   # pyarrow raises many kinds (ArrowInvalid, OSError, KeyError in its metadata) on damage
        raise InputError(f"not a readable Parquet file: {type(e).__name__}: {e}", source=path) from None


def _read_csv_core(raw: bytes, delimiter: str, text_columns: tuple) -> tuple[dict[str, np.ndarray], np.ndarray] | None:
    """An all-numeric CSV (the file's bytes) by the Rust core's parser (no pyarrow import, 0.4 s
    of a run): the columns and the file line of each row; None for a file it does not take
    (text columns, quoted or empty fields, a delimiter of more than one byte), which the
    readers below then read."""
    from landnav import _core
    if len(delimiter.encode()) != 1:
        return None
    if raw.startswith(b"\xef\xbb\xbf"):
        raw = raw[3:]
    end = raw.find(b"\n")
    if end < 0:
        return None
    try:
        names = [c.strip() for c in raw[:end].decode("utf-8").rstrip("\r").split(delimiter)]
    except UnicodeDecodeError:
        return None
    if len(set(names)) != len(names) or any(n in text_columns for n in names) or '"' in "".join(names):
        return None
    fast = _core.parse_table(raw[end + 1:], [len(names)], delimiter.encode()[0])
    if fast is None:
        return None
    values = np.ascontiguousarray(fast[0].T)   # one contiguous array per column
    return dict(zip(names, values)), fast[1].astype(np.int64) + 1


def _read_csv_arrow(path: Path, delimiter: str, text_columns: tuple) -> dict[str, np.ndarray] | None:
    """The table by pyarrow's CSV reader (multi-threaded, no pandas), when every column that is
    not text reads as numbers without a gap; None otherwise (the pandas path then finds the bad
    field and names its line)."""
    import pyarrow as pa
    import pyarrow.csv as pcsv
    try:
        with path.open("rb") as f:
            head = f.readline().decode("utf-8")
        names = [c.strip() for c in head.rstrip("\r\n").split(delimiter)]
        t = pcsv.read_csv(path, read_options=pcsv.ReadOptions(column_names=names, skip_rows=1),
                          parse_options=pcsv.ParseOptions(delimiter=delimiter, ignore_empty_lines=False),
                          convert_options=pcsv.ConvertOptions(column_types={c: pa.string() for c in text_columns if c in names}))
    except (pa.ArrowInvalid, UnicodeDecodeError, OSError, ValueError, IndexError):
        return None
    out: dict[str, np.ndarray] = {}
    for n in names:
        col = t.column(n)
        if n in text_columns:
            out[n] = col.to_numpy(zero_copy_only=False)
        elif pa.types.is_floating(col.type) or pa.types.is_integer(col.type):
            if col.null_count:
                return None
            out[n] = col.to_numpy()
        else:
            return None
    return out if len(t) else None


def _read_csv_pandas(path: Path, delimiter: str, text_columns: tuple) -> dict[str, np.ndarray]:
    import pandas as pd
    try:
        df = pd.read_csv(path, sep=delimiter, skipinitialspace=True, dtype={c: str for c in text_columns if c})
    except pd.errors.EmptyDataError:
        raise InputError("empty file: no header and no data rows", source=path) from None
    except (pd.errors.ParserError, UnicodeDecodeError, OSError, ValueError) as e:
        raise InputError(f"not a readable table: {e}", source=path) from None
    return {str(c).strip(): df[c].to_numpy() for c in df.columns}


def _data_lines(raw: bytes, rows: int) -> np.ndarray | None:
    """The file line of each data row when blank lines (which pandas skips) lie among them;
    None when the rows are the lines after the header (or the count does not match: a quoted
    field over several lines)."""
    if b"\n\n" not in raw and b"\n\r\n" not in raw:
        return None
    nonblank = np.array([i + 1 for i, line in enumerate(raw.split(b"\n")) if line.strip()], dtype=np.int64)
    return nonblank[1:] if len(nonblank) - 1 == rows else None


class Table:
    """A CSV or Parquet file's columns (``data``: name -> array), with the file line of each row
    for messages. An all-numeric CSV is read by the Rust core, one with text columns by
    pyarrow, one with a damaged field by pandas, whose values name the bad line."""

    def __init__(self, path: str | Path, delimiter: str = ",", text_columns: tuple = ()):
        self.path = Path(path)
        self._lines: np.ndarray | None = None   # each row's file line, when the reader knows them
        counted_by_pandas: bytes | None = None  # the bytes whose blank lines pandas skipped
        if not self.path.exists():
            raise InputError("file not found", source=self.path)
        if self.path.suffix.lower() == ".parquet":
            self.data = _read_parquet(self.path)
            self.first_line: int | None = None
        else:
            try:
                raw = self.path.read_bytes()    # once: the core's parse and the blank-line count
            except OSError as e:
                raise InputError(f"not a readable table: {e.strerror}", source=self.path) from None
            core = _read_csv_core(raw, delimiter, text_columns) if raw else None
            if core is not None:
                self.data, self._lines = core
            else:
                fast = _read_csv_arrow(self.path, delimiter, text_columns) if raw else None
                self.data = fast if fast is not None else _read_csv_pandas(self.path, delimiter, text_columns)
                counted_by_pandas = raw
            self.first_line = 2
        self.columns = list(self.data)
        self.rows = len(next(iter(self.data.values()))) if self.data else 0
        if counted_by_pandas is not None:
            self._lines = _data_lines(counted_by_pandas, self.rows)
        if not self.rows:
            raise InputError("no data rows", source=self.path)

    @property
    def lines(self) -> np.ndarray | None:
        if self._lines is not None:
            return self._lines
        return None if self.first_line is None else np.arange(self.rows) + self.first_line

    def where(self, row: int) -> dict:
        if self.first_line is None:
            return {"source": f"{self.path}, row {row}"}
        line = self._lines[row] if self._lines is not None else row + self.first_line
        return {"source": self.path, "line": int(line)}

    def column(self, name: str, section: str, key: str, numeric: bool = True) -> np.ndarray:
        if name not in self.data:
            cols = self.columns
            near = difflib.get_close_matches(name, cols, n=1, cutoff=0.5)
            near = near or [c for c in cols if c and (name.lower().startswith(c.lower()) or c.lower().startswith(name.lower()))][:1]
            hint = f"; did you mean {near[0]!r}?" if near else "."
            raise InputError(f"{section}.{key} names column {name!r}, which is not in the file{hint} The columns are: "
                             f"{', '.join(map(repr, self.columns))}", source=self.path, line=1 if self.first_line else None)
        col = self.data[name]
        if not numeric:
            return col
        try:
            vals = col.astype(float, copy=False)
        except (ValueError, TypeError):
            import pandas as pd   # text in a numeric column: pandas coerces and the bad field is named
            vals = pd.to_numeric(pd.Series(col), errors="coerce").to_numpy(dtype=float)
        bad = ~np.isfinite(vals)
        if bad.any():
            i = int(np.argmax(bad))
            raise InputError(f"column {name!r} ({section}.{key}): {col[i]!r} is not a finite number", **self.where(i))
        return vals


def _text_time(m: dict) -> tuple:
    """The time column read as text where its digits must be split exactly (Unix or GPS
    seconds since 1980, ISO 8601); seconds of week read as numbers."""
    return () if m["time_epoch"] == "gps_week_seconds" else (m["time"],)


def _split_seconds(raw, unit: str) -> tuple[np.ndarray, np.ndarray]:
    """Whole seconds (int64) and their fraction from a time column, without passing the whole
    value through a double: Unix seconds as a double keep only 0.24 us, which at 200 Hz is
    5e-5 of an interval and would show in every increment made from a rate."""
    per_s = {"s": 1, "ms": 1000, "us": 1_000_000, "ns": 1_000_000_000}[unit]
    a = np.asarray(raw)
    if a.dtype.kind in "iu":
        ints, frac = a.astype(np.int64), np.zeros(len(a))
    else:
        text = a.astype(str)
        head, _dot, tail = (np.char.partition(np.char.strip(text), ".")[:, k] for k in range(3))
        plain = (a.dtype.kind != "f" and np.char.isdigit(np.char.lstrip(head, "-")).all()
                 and np.char.isdigit(np.where(tail == "", "0", tail)).all())
        if plain and np.char.str_len(tail).max(initial=0) <= 18:
            neg = np.char.startswith(head, "-")
            ints = head.astype(np.int64)
            # the fraction's digits as one integer over its power of ten (up to 18 digits: an int64)
            frac = np.where(tail == "", "0", tail).astype(np.int64) / 10.0 ** np.char.str_len(tail)
            ints, frac = np.where(neg & (frac > 0), ints - 1, ints), np.where(neg & (frac > 0), 1 - frac, frac)
        else:   # exponents, ".5", "+1": through a double (the column is checked finite)
            x = a.astype(float)
            ints = np.floor(x).astype(np.int64)
            frac = x - ints
    whole, rest = np.divmod(ints, per_s)
    return whole, (rest + frac) / per_s


def _times(t: Table, m: dict, section: str, leap_s: int) -> tuple[np.ndarray, int | None]:
    """Seconds of week and the GPS week (None when the file gives seconds of week without
    ``gps_week``)."""
    if not m["time"]:
        raise InputError(f"[{section}] needs time = \"<column>\"", source=t.path)
    epoch = m["time_epoch"]
    if epoch == "iso8601":
        import pandas as pd
        raw = t.column(m["time"], section, "time", numeric=False)
        try:
            stamps = pd.to_datetime(pd.Series(raw), format="ISO8601")
        except (ValueError, TypeError) as e:
            raise InputError(f"column {m['time']!r} is not ISO 8601 time: {e}", source=t.path) from None
        if stamps.dt.tz is None:
            stamps = stamps.dt.tz_localize(m["time_zone"])
        # pandas may keep s or us resolution: make it ns explicitly before taking the integers
        ns = stamps.dt.tz_convert("UTC").dt.tz_localize(None).to_numpy().astype("datetime64[ns]").astype(np.int64)
        whole, frac = np.divmod(ns, 1_000_000_000)
        frac = frac * 1e-9
    else:
        sec = t.column(m["time"], section, "time")      # checks: present, numbers, finite
        if epoch == "gps_week_seconds":
            # below a week a double keeps 0.1 ns: no need to split the digits
            week = m["gps_week"] if m["gps_week"] >= 0 else None
            return sec * TIME_SCALE[m["time_unit"]], week
        whole, frac = _split_seconds(t.data[m["time"]], m["time_unit"])
    offset = 0 if epoch == "gps" else -int(GPS_EPOCH_UNIX_S) + leap_seconds(leap_s, unix_s=float(whole[0]) if len(whole) else None)
    g = whole + offset
    weeks = g // int(WEEK_S)
    if len(np.unique(weeks)) > 1:
        i = int(np.argmax(weeks != weeks[0]))
        raise InputError(f"the data cross into GPS week {int(weeks[i])}: one week per run", **t.where(i))
    return (g - weeks * int(WEEK_S)) + frac, int(weeks[0])


def read_imu_columns(path: str | Path, m: dict, leap_s: int = -1) -> tuple[ImuIncrements, int | None]:
    """IMU increments (body frame, SI) from a mapped CSV or Parquet file, and its GPS week."""
    t = Table(path, m["delimiter"], _text_time(m))
    for key in ("gyro", "accel"):
        if not m[key]:
            raise InputError(f"[imu_columns] needs {key} = [\"x\", \"y\", \"z\"] (three column names)", source=t.path)
    sow, week = _times(t, m, "imu_columns", leap_s)
    if len(sow) > 1:
        d = np.diff(sow)
        if (d <= 0).any():
            i = int(np.argmax(d <= 0)) + 1
            raise InputError(f"time {sow[i]!r} s does not come after {sow[i - 1]!r} s: the time column must increase "
                             "(sort the file or check imu_columns.time)", **t.where(i))
    dt = np.diff(sow, prepend=sow[0] - (np.median(np.diff(sow)) if len(sow) > 1 else 0.01))
    c_bs = axes_matrix(m["axes"], str(t.path))
    out = []
    for key, units in (("gyro", GYRO_UNITS), ("accel", ACCEL_UNITS)):
        scale, is_rate = units[m[f"{key}_unit"]]
        x = np.stack([t.column(c, "imu_columns", key) for c in m[key]], -1) * scale
        if is_rate:
            x = x * dt[:, None]
        out.append(x @ c_bs.T)
    return ImuIncrements(sow, out[0], out[1], source=str(t.path), lines=t.lines, first_dt_s=float(dt[0])), week


def read_gnss_columns(path: str | Path, m: dict, leap_s: int = -1) -> tuple[GnssPositions, int | None]:
    """GNSS antenna positions from a mapped CSV or Parquet file, and its GPS week."""
    t = Table(path, m["delimiter"], _text_time(m))
    for key in ("lat", "lon", "height"):
        if not m[key]:
            raise InputError(f"[gnss_columns] needs {key} = \"<column>\"", source=t.path)
    sow, week = _times(t, m, "gnss_columns", leap_s)
    scale = DEG if m["latlon_unit"] == "deg" else 1.0
    lat = t.column(m["lat"], "gnss_columns", "lat") * scale
    lon = t.column(m["lon"], "gnss_columns", "lon") * scale
    bad = np.abs(lat) > np.pi / 2 + 1e-12
    if bad.any():
        i = int(np.argmax(bad))
        swapped = bool((np.abs(lon) <= np.pi / 2).all())
        raise InputError(f"latitude column {m['lat']!r} holds {lat[i] / scale!r} {m['latlon_unit']}, beyond +-90 deg"
                         + (f": are lat and lon swapped? Column {m['lon']!r} stays within +-90 deg, so map "
                            f"lat = {m['lon']!r}, lon = {m['lat']!r}" if swapped else ""), **t.where(i))
    h = t.column(m["height"], "gnss_columns", "height")
    k = 1e-3 if m["std_unit"] == "mm" else 1.0
    if m["std"]:
        std = np.stack([t.column(c, "gnss_columns", "std") for c in m["std"]], -1) * k
    elif m["horizontal_std"] and m["vertical_std"]:
        hs = t.column(m["horizontal_std"], "gnss_columns", "horizontal_std") * k / np.sqrt(2)
        std = np.stack([hs, hs, t.column(m["vertical_std"], "gnss_columns", "vertical_std") * k], -1)
    else:
        raise InputError("[gnss_columns] needs std = [\"n\", \"e\", \"d\"] or horizontal_std and vertical_std "
                         "(the filter weighs each fix by its std)", source=t.path)
    v = vs = None
    if m["velocity"]:
        v = np.stack([t.column(c, "gnss_columns", "velocity") for c in m["velocity"]], -1)
        if not m["velocity_std"]:
            raise InputError("[gnss_columns] velocity needs velocity_std too", source=t.path)
        vs = np.stack([t.column(c, "gnss_columns", "velocity_std") for c in m["velocity_std"]], -1)
    return GnssPositions(sow, lat, lon, h, std, v, vs, source=str(t.path), lines=t.lines), week
