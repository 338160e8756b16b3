"""Map-ready outputs of a results folder: GeoJSON, KML, GPX, Parquet and CSV.

Every epoch carries its time (GPS seconds of week, and ISO 8601 UTC when the GPS week is
known), its horizontal and vertical std and its solution kind: "gnss" (an accepted fix
within 1.5 fix intervals), "constrained" (vehicle constraints only), "free" (free-inertial)
or, of the smoothed pass, "forward_fallback" (the smoother gave no finite state: the forward
one). The GNSS gaps (no accepted fix within 1.5 fix intervals, whatever bridged them) are
features of their own in the GeoJSON and a folder in the KML.
Coordinates are written with 10 decimals of a degree (0.01 mm) and round-trip to 1e-9 deg."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from landnav.errors import InputError
from landnav.gpstime import LEAP_SECONDS, utc_datetime64, utc_iso
from landnav.io.table import atomic_write_bytes, atomic_write_text
from landnav.output.results import Results
from landnav.units import DEG

FORMATS = ("geojson", "kml", "gpx", "parquet", "csv")
# KML colours (aabbggrr) by horizontal std: green below 0.1 m ... red beyond 2 m
STD_CLASSES_M = ((0.1, "ff00c000", "< 0.1 m"), (0.3, "ff00ffc0", "0.1-0.3 m"), (1.0, "ff00c0ff", "0.3-1 m"),
                 (2.0, "ff0080ff", "1-2 m"), (np.inf, "ff0000ff", "> 2 m"))
NO_STD_CLASS = (np.nan, "ff808080", "no std (thesis mode)")    # grey: an engine without an error figure
UNITS = {"gps_week": "week", "sow_s": "s", "lat_deg": "deg", "lon_deg": "deg", "height_m": "m (ellipsoidal, WGS84)",
         "v_north_m_s": "m/s", "v_east_m_s": "m/s", "v_down_m_s": "m/s", "roll_deg": "deg", "pitch_deg": "deg",
         "yaw_deg": "deg", "std_north_m": "m", "std_east_m": "m", "std_down_m": "m", "std_horizontal_m": "m",
         "std_yaw_deg": "deg", "kind": "gnss | constrained | free | forward_fallback", "time_utc": "ISO 8601 UTC"}


def epochs_table(res: Results, solution: str = "smoothed", leap_s: int = LEAP_SECONDS) -> pd.DataFrame:
    """One row per epoch of the chosen pass, columns named with their units."""
    tr, sd = res.solution(solution)
    n = len(tr.time_s)
    week = res.week
    d = {
        "gps_week": np.full(n, -1 if week is None else week, dtype=np.int32), "sow_s": tr.time_s,
        "lat_deg": tr.lat_rad / DEG, "lon_deg": tr.lon_rad / DEG, "height_m": tr.height_m,
        "v_north_m_s": tr.v_n[:, 0], "v_east_m_s": tr.v_n[:, 1], "v_down_m_s": tr.v_n[:, 2],
        "roll_deg": tr.rpy_rad[:, 0] / DEG, "pitch_deg": tr.rpy_rad[:, 1] / DEG, "yaw_deg": tr.rpy_rad[:, 2] / DEG,
        "std_north_m": sd.pos_ned_m[:, 0], "std_east_m": sd.pos_ned_m[:, 1], "std_down_m": sd.pos_ned_m[:, 2],
        "std_horizontal_m": np.hypot(sd.pos_ned_m[:, 0], sd.pos_ned_m[:, 1]),
        "std_yaw_deg": sd.att_rpy_rad[:, 2] / DEG, "kind": res.kinds(tr.time_s, solution),
    }
    df = pd.DataFrame(d)
    if week is not None:
        df.insert(0, "time_utc", utc_iso(week, tr.time_s, leap_s))
    df.attrs["gaps"] = res.gaps()
    return df


def _gap_rows(df: pd.DataFrame) -> list[tuple[dict, slice]]:
    """Each GNSS gap of the run and the rows of ``df`` that bridge it (the fixes either side
    included, so that the gap's line joins the track)."""
    t = df.sow_s.to_numpy()
    out = []
    for g in df.attrs.get("gaps", []):
        a = max(int(np.searchsorted(t, g["start_s"], side="right")) - 1, 0)
        b = min(int(np.searchsorted(t, g["end_s"], side="left")) + 1, len(t))
        if b - a >= 2:
            out.append((g, slice(a, b)))
    return out


def _gap_name(g: dict) -> str:
    how = "bridged by the vehicle constraints" if g.get("constrained_share", 0.0) >= 0.5 else "free-inertial"
    return f"GNSS gap {g['start_s']:.1f}-{g['end_s']:.1f} s ({g['length_s']:.1f} s, {how})"


def _coords(df: pd.DataFrame) -> list[list[float]]:
    return np.round(np.stack([df.lon_deg, df.lat_deg, df.height_m], -1), 10).tolist()


def write_geojson(df: pd.DataFrame, path: Path, name: str) -> Path:
    """RFC 7946: a FeatureCollection of the track (LineString) and one Point per epoch."""
    coords = _coords(df)
    props = [c for c in df.columns if c not in ("lat_deg", "lon_deg", "height_m")]
    records = df[props].to_dict("records")
    feats = [{"type": "Feature", "geometry": {"type": "LineString", "coordinates": coords},
              "properties": {"name": name, "epochs": len(df)}}]
    feats += [{"type": "Feature", "geometry": {"type": "Point", "coordinates": c},
               "properties": {k: (v.item() if hasattr(v, "item") else v) for k, v in r.items()}}
              for c, r in zip(coords, records)]
    feats += [{"type": "Feature", "geometry": {"type": "LineString", "coordinates": coords[rows]},
               "properties": {"name": _gap_name(g), "kind": "gnss_gap", **{k: float(v) for k, v in g.items()}}}
              for g, rows in _gap_rows(df)]
    atomic_write_text(path, json.dumps({"type": "FeatureCollection", "features": feats}, separators=(",", ":")))
    return path


def write_kml(df: pd.DataFrame, path: Path, name: str) -> Path:
    """The track as LineStrings coloured by horizontal std class (simplekml), outages (free
    epochs) as their own dashed-style folder."""
    import simplekml
    kml = simplekml.Kml(name=name)
    std = df.std_horizontal_m.to_numpy()
    cls = np.searchsorted([c[0] for c in STD_CLASSES_M], std, side="right")
    cls = np.where(np.isnan(std), len(STD_CLASSES_M), np.minimum(cls, len(STD_CLASSES_M) - 1))
    classes = (*STD_CLASSES_M, NO_STD_CLASS)
    coords = [tuple(c) for c in _coords(df)]
    folder = kml.newfolder(name="track by horizontal std")
    start = 0
    for k in range(1, len(df) + 1):
        if k == len(df) or cls[k] != cls[start]:
            seg = coords[start:min(k + 1, len(df))]    # overlap one point: no gaps in the line
            if len(seg) >= 2:
                ls = folder.newlinestring(name=classes[cls[start]][2], coords=seg)
                ls.altitudemode = simplekml.AltitudeMode.absolute
                ls.style.linestyle.color = classes[cls[start]][1]
                ls.style.linestyle.width = 4
            start = k
    gaps = _gap_rows(df)
    if gaps:
        gf = kml.newfolder(name="GNSS gaps (no accepted fix within 1.5 fix intervals)")
        for g, rows in gaps:
            ls = gf.newlinestring(name=_gap_name(g), coords=coords[rows])
            ls.altitudemode = simplekml.AltitudeMode.absolute
            ls.style.linestyle.color = "ffff00ff"     # magenta over the std colours
            ls.style.linestyle.width = 7
    free = df.kind.to_numpy() == "free"
    if free.any():
        out = kml.newfolder(name="free-inertial (no GNSS)")
        from landnav.processing.standstill import runs_of
        for a, b in runs_of(free):
            p = out.newpoint(name=f"outage {df.sow_s.iloc[a]:.1f}-{df.sow_s.iloc[b - 1]:.1f} s", coords=[coords[a]])
            p.style.iconstyle.color = "ff0000ff"
    shown = classes if np.isnan(std).any() else STD_CLASSES_M
    kml.document.description = "Colour: horizontal std " + ", ".join(f"{c[2]}" for c in shown)
    atomic_write_text(path, kml.kml())
    return path


def write_gpx(df: pd.DataFrame, path: Path, name: str) -> Path:
    """A GPX 1.1 track (gpxpy): positions, ellipsoidal heights, UTC times when known."""
    import datetime as dt

    import gpxpy.gpx
    gpx = gpxpy.gpx.GPX()
    gpx.creator = "landnav"
    track = gpxpy.gpx.GPXTrack(name=name)
    gpx.tracks.append(track)
    seg = gpxpy.gpx.GPXTrackSegment()
    track.segments.append(seg)
    times = [None] * len(df)
    if "time_utc" in df:
        ns = utc_datetime64(int(df.gps_week.iloc[0]), df.sow_s.to_numpy())
        times = [dt.datetime.fromtimestamp(int(x) / 1e9, dt.timezone.utc) for x in ns.astype("int64")]
    for (lon, lat, h), t, s in zip(_coords(df), times, df.std_horizontal_m):
        pt = gpxpy.gpx.GPXTrackPoint(latitude=lat, longitude=lon, elevation=h, time=t)
        pt.horizontal_dilution = None
        pt.comment = f"std_h {s:.3f} m"
        seg.points.append(pt)
    atomic_write_text(path, gpx.to_xml(version="1.1"))
    return path


def write_parquet(df: pd.DataFrame, path: Path, info: dict) -> Path:
    """Typed columns, each field's unit in its metadata, the run's summary in the schema's."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    t = pa.Table.from_pandas(df, preserve_index=False)
    fields = [f.with_metadata({"unit": UNITS.get(f.name, "")}) for f in t.schema]
    if "time_utc" in df:
        ts = pa.array(utc_datetime64(int(df.gps_week.iloc[0]), df.sow_s.to_numpy()), type=pa.timestamp("ns", tz="UTC"))
        i = t.schema.get_field_index("time_utc")
        t = t.set_column(i, pa.field("time_utc", ts.type, metadata={"unit": "UTC"}), ts)
        fields[i] = t.schema.field(i)
    schema = pa.schema(fields, metadata={"landnav": json.dumps(info)})
    buf = pa.BufferOutputStream()
    pq.write_table(t.cast(schema), buf)
    atomic_write_bytes(path, buf.getvalue().to_pybytes())
    return path


def write_csv(df: pd.DataFrame, path: Path) -> Path:
    """CSV, units in the column names (lat_deg, std_horizontal_m, ...)."""
    atomic_write_text(path, df.to_csv(index=False, float_format="%.10f"))
    return path


def export(res: Results, out: str | Path, formats, solution: str = "smoothed", leap_s: int = LEAP_SECONDS) -> dict[str, Path]:
    """Write the chosen pass in each format to ``out`` (track.geojson, track.kml, ...)."""
    formats = [f.strip().lower() for f in (formats.split(",") if isinstance(formats, str) else formats) if f.strip()]
    bad = [f for f in formats if f not in FORMATS]
    if bad:
        raise InputError(f"unknown export format {', '.join(map(repr, bad))}; choose from {', '.join(FORMATS)}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    df = epochs_table(res, solution, leap_s)
    name = f"landnav {solution} solution"
    info = {"solution": solution, "source": str(res.folder), "gps_week": res.week, "leap_seconds": leap_s}
    paths = {}
    for f in formats:
        p = out / f"track.{f}"
        paths[f] = {"geojson": lambda: write_geojson(df, p, name), "kml": lambda: write_kml(df, p, name),
                    "gpx": lambda: write_gpx(df, p, name), "parquet": lambda: write_parquet(df, p, info),
                    "csv": lambda: write_csv(df, p)}[f]()
    return paths


def export_and_report(out_dir: str | Path, formats: str, solution: str = "smoothed", report: bool = False,
                      truth: str | Path | None = None, leap_s: int = LEAP_SECONDS) -> dict[str, Path]:
    """The map formats (comma-separated) and, with ``report``, report.html of a results folder."""
    from landnav.output.report import write_report
    from landnav.output.results import read_results
    out_dir = Path(out_dir)
    res = read_results(out_dir)
    paths = export(res, out_dir, formats, solution, leap_s) if formats else {}
    if report:
        paths["report"] = write_report(res, out_dir / "report.html", truth_path=truth)
    return paths
