"""Which reader a run's files need: KF-GINS text, a mapped CSV/Parquet, a UBX log, a
Gyroview log (the RGA300CA) or NMEA,
from ``input.imu_format`` / ``input.gnss_format`` or, on "auto", from the file's content
(:func:`content_format`; its name does not matter). A file whose
layout is not recognised gets one loud message: what was expected, what its first lines hold,
and the configuration keys that would map it."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from landnav.errors import InputError
from landnav.io.gyroview import GyroviewLog
from landnav.types import GnssPositions, ImuIncrements, Odometer

KFGINS_IMU = "KF-GINS IMU text: 7 numbers a line (s of week, dtheta x y z in rad, dv x y z in m/s)"
KFGINS_GNSS = "KF-GINS GNSS text: 7 numbers a line (s of week, lat lon in deg, h in m, std n e d in m)"


@dataclass
class RunInputs:
    """A run's data in landnav's types, whatever files they came from."""

    imu: ImuIncrements
    gnss: GnssPositions
    odometer: Odometer | None = None
    week: int | None = None
    notes: dict = field(default_factory=dict)   # the readers' counts, the configuration file
    gyroview: GyroviewLog | None = None         # the log itself when the IMU is a Gyroview log
    # a long KF-GINS IMU file read in chunks (processing/stream.py); ``imu`` is then its first chunk
    imu_stream: Any = None
    # raw GNSS for the tightly coupled filter (gnss.tight.Satellites; ``gnss`` its single-point fixes)
    satellites: Any = None

    def describe(self) -> dict:
        """What the run was given, for its summary.json."""
        d = {"imu": self.imu.source, "gnss": self.gnss.source, "gps_week": self.week,
             "imu_records": len(self.imu) if self.imu_stream is None else None,
             "gnss_fixes": len(self.gnss), "imu_rate_hz": 1.0 / self.imu.nominal_dt_s,
             "reader_notes": {k: v for k, v in self.notes.items() if k != "configuration"}}
        if self.odometer is not None:
            d["odometer"] = self.odometer.source
        if "configuration" in self.notes:
            d["configuration"] = self.notes["configuration"]
        return d


def _first_lines(path: Path, n: int = 3) -> str:
    try:
        with path.open("rb") as f:
            head = f.read(400)
    except OSError:
        return "(unreadable)"
    if head[:2] == b"\xb5\x62":
        return "binary data starting B5 62 (a UBX log: set the format to \"ubx\" or name it .ubx)"
    text = head.decode(errors="replace").splitlines()[:n]
    return " | ".join(repr(line[:100]) for line in text)


HEAD_BYTES = 4096     # what content detection reads of a file
SNIFF_LINES = 20      # the data lines of the head in which an NMEA sentence is looked for
NMEA_SENTENCE = re.compile(r"[$!](?:[A-Z]{5},|P[A-Z0-9]{3,})")   # $GPGGA, ... or a proprietary $PSRF...


def content_format(path: Path) -> str | None:
    """The format a file's content shows, whatever its name: "ubx" (the sync bytes B5 62 of a
    frame in its head: a receiver's log may open with text), "parquet" (its magic PAR1),
    "nex" (the phone's raw GNSS log: messages that start with "NE" and chain by their lengths),
    "rinex" (its header's "RINEX VERSION / TYPE"), "nmea" (one of its first data lines, after
    blank and ``#`` comment lines, a ``$`` or ``!`` sentence), or None (a text table: KF-GINS, a
    Gyroview log or a CSV, told apart by their first lines)."""
    try:
        with path.open("rb") as f:
            head = f.read(HEAD_BYTES)
    except FileNotFoundError:
        raise InputError("file not found", source=path) from None
    except OSError as e:
        raise InputError(f"cannot read the file: {e.strerror}", source=path) from None
    if head.startswith(b"PAR1"):
        return "parquet"
    if _nex_head(head):
        return "nex"
    if b"\xb5\x62" in head:
        return "ubx"
    text = head.decode("ascii", errors="replace").lstrip("\ufeff")
    first = text.split("\n", 1)[0]
    if "RINEX VERSION / TYPE" in first[55:]:
        return "rinex"
    data = [s for s in (line.strip() for line in text.splitlines()) if s and not s.startswith("#")]
    # a capture may open mid-sentence, with binary noise, or with a proprietary banner
    if any(NMEA_SENTENCE.match(s) for s in data[:SNIFF_LINES]):
        return "nmea"
    if _binary(head):
        first = next((x for x in head.split(b"\n") if x.strip() and not x.startswith(b"#")), head)
        raise InputError("binary data, none of the formats landnav reads (UBX, the phone's .nex, Parquet; as text "
                         f"NMEA, RINEX, KF-GINS, CSV, a Gyroview log): its first data bytes are {first[:12].hex(' ')}",
                         source=path)
    return None


def _binary(head: bytes) -> bool:
    """Whether ``head`` is binary: a NUL, or more than 1 % control bytes (text of any encoding,
    UTF-8 included, has none but tab, newline and carriage return)."""
    control = sum(head.count(bytes([b])) for b in (*range(0, 9), 11, 12, *range(14, 32), 127))
    return b"\0" in head or control > 0.01 * len(head)


def _nex_head(head: bytes) -> bool:
    """Whether ``head`` opens with .nex messages: "NE", a CRC type of 0, and the next message
    (if within the head) where the length says."""
    i = 0
    while i + 9 <= len(head):
        if head[i:i + 2] != b"NE" or head[i + 4] != 0:
            return False
        i += 9 + int.from_bytes(head[i + 5:i + 9], "little")
    return i > 0


def _format(path: Path, declared: str, mapped: bool, imu: bool = False) -> str:
    if declared != "auto":
        return declared
    found = content_format(path)
    if found in ("rinex", "nex"):
        raise InputError(f"a {'RINEX' if found == 'rinex' else '.nex'} file of raw GNSS data: a run takes "
                         "receivers' fixes; make them with `landnav spp FILE --out DIR` and give DIR/gnss.txt",
                         source=path)
    if found is not None:
        return found
    if mapped and (path.suffix.lower() == ".csv" or _table_header(path)):
        return "csv"
    if imu and _gyroview_header(path):
        return "gyroview"
    return "kfgins"


def _table_header(path: Path) -> bool:
    """Whether the file's first data line is a header of column names (fields separated by
    commas, semicolons or tabs, one of them a name, not a number such as 1e-05): a CSV table
    whatever its name."""
    with path.open("rb") as f:
        text = f.read(HEAD_BYTES).decode(errors="replace")
    first = next((x for x in text.splitlines() if x.strip() and not x.lstrip().startswith("#")), "")
    sep = next((c for c in ",;\t" if c in first), None)
    return sep is not None and any(_is_name(f.strip()) for f in first.split(sep))


def _is_name(field: str) -> bool:
    try:
        float(field)
    except ValueError:
        return any(c.isalpha() for c in field)
    return False


def _gyroview_header(path: Path) -> bool:
    """Whether the file's first non-blank line is a Gyroview header (its columns found by name)."""
    from landnav.io.gyroview import _parse_header, _split
    try:
        with path.open("rb") as f:
            head = f.read(4096).decode(errors="replace")
    except OSError:
        return False
    for line in head.splitlines():
        if line.strip():
            try:
                _parse_header(_split(line), path, 1)
                return True
            except (InputError, ValueError):
                return False
    return False


def _unrecognised(path: Path, what: str, expected: str, section: str, e: Exception) -> InputError:
    keys = {"imu_columns": "time, time_unit, time_epoch, gyro = [x, y, z], gyro_unit, accel = [x, y, z], accel_unit, axes",
            "gnss_columns": "time, time_epoch, lat, lon, height, std = [n, e, d] or horizontal_std + vertical_std"}[section]
    fmt_key = "imu_format" if section == "imu_columns" else "gnss_format"
    return InputError(f"the {what} file's layout is not recognised. Expected {expected}; found: {_first_lines(path)}. "
                      f"For a CSV or Parquet file set input.{fmt_key} = \"csv\" and map its columns in [{section}] "
                      f"({keys}); for u-blox logs use \"ubx\", for NMEA \"nmea\". (The reader said: {e})", source=path)


def file_readers(cfg, strict: bool = False):
    """Per-file readers sharing one UBX decoding: (read IMU, read GNSS, the kinds a file
    holds, notes)."""
    from landnav.io import read_gnss, read_imu
    from landnav.io.ubx import read_ubx
    v = cfg.values
    leap = v["time"]["leap_seconds"]
    notes: dict = {}
    ubx_cache: dict = {}

    def ubx(path):
        if path not in ubx_cache:
            ubx_cache[path] = read_ubx(path, v["ubx"] | {"axes": v["imu_columns"]["axes"]}, leap)
            notes[f"ubx {path.name}"] = ubx_cache[path].counts
        return ubx_cache[path]

    def imu(path: Path):
        """(ImuIncrements, GPS week or None, the Gyroview log or None)."""
        fmt = imu_format(cfg, path)
        if fmt == "gyroview":
            from landnav.io.gyroview import increments, read_gyroview
            log = read_gyroview(path)
            return increments(log), None, log
        if fmt == "ubx":
            u = ubx(path)
            if u.imu is None:
                raise InputError("no ESF-MEAS gyro/accelerometer samples in the UBX log", source=path)
            return u.imu, u.week, None
        if fmt in ("csv", "parquet"):
            from landnav.io.columns import read_imu_columns   # pandas: only for tables
            return (*read_imu_columns(path, v["imu_columns"], leap), None)
        try:
            return read_imu(path, strict=strict), None, None
        except InputError as e:
            if "not found" in str(e):
                raise
            raise _unrecognised(path, "IMU", KFGINS_IMU, "imu_columns", e) from None

    def nmea(path: Path):
        import datetime as dt

        from landnav.io.nmea import read_nmea
        n = v["nmea"]
        try:
            day = dt.date.fromisoformat(n["date"]) if n["date"] else None
        except ValueError:
            raise InputError(f"nmea.date = {n['date']!r}: expected YYYY-MM-DD", source=cfg.source) from None
        g, w = read_nmea(path, True, day, leap if leap >= 0 else None, n["segments"])
        return g, w, None

    def gnss(path: Path):
        """(GnssPositions, GPS week or None, odometer or None)."""
        fmt = _format(path, v["input"]["gnss_format"], bool(v["gnss_columns"]["lat"]))
        if fmt == "ubx":
            u, why = _ubx_or_why(ubx, path)
            if u is not None and u.gnss is not None:
                return u.gnss, u.week, u.odometer
            if _holds_nmea(path):          # a receiver's log of UBX measurements and NMEA fixes
                return nmea(path)
            raise why or InputError("no NAV-PVT or NAV-SOL fix in the UBX log", source=path)
        if fmt == "nmea":
            return nmea(path)
        if fmt in ("csv", "parquet"):
            from landnav.io.columns import read_gnss_columns
            return (*read_gnss_columns(path, v["gnss_columns"], leap), None)
        try:
            return read_gnss(path), None, None
        except InputError as e:
            if "not found" in str(e):
                raise
            raise _unrecognised(path, "GNSS", KFGINS_GNSS, "gnss_columns", e) from None

    def kinds(path: Path) -> list[str]:
        """"imu" and/or "gnss": what the file holds, from its content (a UBX log decoded once,
        for this and the reading); a table (CSV, Parquet) could hold either and is an error."""
        from landnav.io.inspect import sniff
        fmt = sniff(path)
        if fmt in ("nmea", "kfgins_gnss"):
            return ["gnss"]
        if fmt in ("kfgins_imu", "gyroview"):
            return ["imu"]
        if fmt == "ubx":
            u, why = _ubx_or_why(ubx, path)
            found = [k for k, x in (("imu", u and u.imu), ("gnss", u and u.gnss)) if x is not None]
            if (u is None or u.gnss is None) and _holds_nmea(path):
                found.append("gnss")
            if why is not None and not found:
                raise why
            if not found:
                raise InputError("a UBX log with neither ESF sensor samples nor NAV-PVT or NAV-SOL fixes", source=path)
            return found
        raise InputError(f"a {fmt} table could hold either kind: give --kind imu or gnss (and map its columns)",
                         source=path)

    return imu, gnss, kinds, notes


def _ubx_or_why(read, path: Path):
    """(``read(path)``, None), or (None, its error) where the log holds none of the messages that
    reader decodes (it may hold NMEA fixes instead); other errors are raised."""
    from landnav.io.ubx import NoUbxData
    try:
        return read(path), None
    except NoUbxData as e:
        return None, e


def _holds_nmea(path: Path) -> bool:
    """Whether a binary log also holds NMEA fix sentences (GGA, GNS, RMC or GLL)."""
    return re.search(rb"\$[A-Z]{2}(GGA|GNS|RMC|GLL),", path.read_bytes()) is not None


def imu_format(cfg, path: Path) -> str:
    """The reader an IMU file needs (``input.imu_format``, or found from the file)."""
    v = cfg.values
    return _format(path, v["input"]["imu_format"], bool(v["imu_columns"]["gyro"]), imu=True)


def read_run(cfg, imu_path: Path, gnss_path: Path, odometer_path: Path | None = None, strict: bool = False) -> RunInputs:
    """The IMU, GNSS and odometer data of a run in landnav's types; a long KF-GINS IMU file
    as a stream (``processing.stream``), its first chunk read."""
    from landnav.io.imu_chunks import stream_of, wants_stream
    read_imu_file, read_gnss_file, _kinds, notes = file_readers(cfg, strict)
    stream = None
    if wants_stream(cfg, imu_path, imu_format(cfg, imu_path)):
        stream = stream_of(cfg, imu_path, strict)
        imu, w_imu, gyroview = stream.head(), None, None
    else:
        imu, w_imu, gyroview = read_imu_file(imu_path)
    gnss, w_gnss, odo = read_gnss_file(gnss_path)
    if odometer_path is not None:
        from landnav.io.odometer import read_odometer
        odo = read_odometer(odometer_path)
    known = {x for x in (w_imu, w_gnss) if x is not None}
    if len(known) > 1:
        raise InputError(f"the IMU and GNSS files are in different GPS weeks ({sorted(known)})", source=gnss_path)
    week = known.pop() if known else None
    return RunInputs(imu, gnss, odo, week, notes, gyroview, stream)
