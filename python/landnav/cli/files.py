"""``landnav convert`` and ``inspect``: any readable input to KF-GINS text, and what a file holds."""

import json
from pathlib import Path
from typing import Annotated, Optional

import typer

from landnav.cli.app import app, choice, console, fail, out as stdout, out_folder, table
from landnav.errors import InputError


@app.command()
def convert(
    input: Annotated[Path, typer.Argument(help="IMU or GNSS file in any format landnav reads")],
    out: Annotated[Path, typer.Option(help="output folder: imu.txt and/or gnss.txt (KF-GINS text)")],
    kind: Annotated[Optional[str], typer.Option(help="imu or gnss; found from the file where it holds one kind")] = None,
    config: Annotated[Optional[Path], typer.Option(help="TOML configuration: formats, column maps, [ubx], [nmea], time")] = None,
) -> None:
    """To the KF-GINS text layout, as OUT/imu.txt and OUT/gnss.txt: GNSS as seconds of week, lat, lon (deg), h (m), std n e d (m)
    [+ velocity and its std]; IMU as seconds of week and increments (rad, m/s), body
    forward-right-down. The fixes' stds are completed by the GNSS noise model as a run's are
    (HDOP x drive.gnss_uere_m where an NMEA fix has no GST, ...; each rule used is printed).
    Warnings (counted damage) go to stderr, one line each."""
    import warnings

    from landnav.config import defaults, load
    from landnav.io import write_gnss, write_imu
    from landnav.io.formats import file_readers
    from landnav.processing.gnss_noise import completed

    choice(kind, ("imu", "gnss"), "--kind")
    out = out_folder(out, "imu.txt and/or gnss.txt")
    written, filled = [], {}
    try:
        # the readers and the GNSS noise model use no IMU noise figures: a configuration need
        # not give them
        cfg = load(config, readers_only=True) if config else defaults(readers_only=True)
        read_imu_file, read_gnss_file, kinds_in, _notes = file_readers(cfg)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            for k in [kind] if kind else kinds_in(input):
                path = out / f"{k}.txt"
                if k == "imu":
                    data, week, _log = read_imu_file(input)
                    write_imu(path, data)
                else:
                    data, week, _odo = read_gnss_file(input)
                    notes: dict = {}
                    data = completed(data, cfg, notes)
                    filled = notes.get("gnss_noise", {})
                    write_gnss(path, data)
                written.append((k, len(data), path, week))
    except InputError as e:
        fail(e)
    for w in caught:
        console.print(f"[yellow]warning:[/] {w.message}", highlight=False)
    for rule in filled.values():
        console.print(f"noise model: {rule}", highlight=False)
    for k, n, path, week in written:
        console.print(f"{n} {k} records written to {path}" + (f" (GPS week {week})" if week is not None else ""),
                      highlight=False)


@app.command()
def inspect(
    input: Annotated[Path, typer.Argument(help="any input file")],
    as_json: Annotated[bool, typer.Option("--json", help="print the description as JSON")] = False,
) -> None:
    """The format found, record counts per message or sentence type, spans, rates, gaps, the
    time scale, and the readers' warnings with their counts."""
    from landnav.io.inspect import count_lines, inspect_file
    try:
        info = inspect_file(input)
    except InputError as e:
        fail(e)
    if as_json:
        stdout.print_json(json.dumps(info))
        return
    stdout.print(f"{input}: {info['format']}" + (f", {info['time_scale']}" if "time_scale" in info else ""), highlight=False)
    counts = count_lines(info)
    if counts:
        stdout.print(table("records by type", ("type", "count"), [(k, str(v)) for k, v in sorted(counts.items())]))
    if "raw_gnss" in info:
        _print_observations(info)
        stdout.print(f"ephemerides decoded: {', '.join(info['ephemerides']) or 'none'}; ionosphere "
                     f"{', '.join(info['ionosphere']) or 'none'}; leap seconds {info['leap_seconds']}",
                     highlight=False, soft_wrap=True)
        stdout.print(table("the log", ("what", "count"), [(k.replace("_", " "), str(v)) for k, v in info["counts"].items()]))
        info = {k: v for k, v in info.items() if k != "records"}
    if "rinex" in info:
        per = _per_system(info["records"])
        if info["rinex"] == "observations":
            _print_observations(info)
        else:      # a navigation file: records per system, satellites, the header's models
            stdout.print(f"{info['rinex']}: {per} records of {info['satellites']} satellites; ionosphere "
                         f"{', '.join(info['ionosphere']) or 'none'}; leap seconds {info['leap_seconds']}"
                         + "".join(f"; {n} {k} records skipped" for k, n in info["skipped_systems"].items()),
                         highlight=False, soft_wrap=True)
        info = {k: v for k, v in info.items() if k != "records"}
    for key in ("records", "gnss", "imu", "odometer"):
        if key in info:
            stdout.print(f"{key}: {info[key]}", highlight=False, soft_wrap=True)
    for key in ("segments", "blocks"):
        for k, s in enumerate(info.get(key, []), 1):
            stdout.print(f"{key[:-1]} {k}: {s}", highlight=False, soft_wrap=True)
    for reason, n in info.get("skipped", {}).items():
        console.print(f"[yellow]skipped:[/] {n} {reason}", highlight=False)
    for r in info.get("restarts", []):
        console.print(f"[yellow]restart:[/] {r}", highlight=False)
    for w in info["warnings"]:
        console.print(f"[yellow]warning:[/] {w}", highlight=False)


def _print_observations(info: dict) -> None:
    stdout.print(f"observations: {_per_system(info['records'])} satellite records of {info['satellites']} satellites; "
                 "values by code: " + ", ".join(f"{c} {n}" for c, n in info["codes"].items()), highlight=False,
                 soft_wrap=True)
    stdout.print(f"epochs: {info['epochs']}", highlight=False, soft_wrap=True)


def _per_system(records: dict[str, int]) -> str:
    """Counts by system ("3 GPS, 1 Galileo, 2 BeiDou"): GPS, Galileo, BeiDou first, others by letter."""
    from landnav.ephemeris import SYSTEMS
    order = [k for k in SYSTEMS if k in records] + sorted(set(records) - set(SYSTEMS))
    names = SYSTEMS | {"R": "GLONASS", "J": "QZSS", "S": "SBAS", "I": "NavIC"}
    return ", ".join(f"{records[k]} {names.get(k, k)}" for k in order)


@app.command()
def spp(
    observations: Annotated[Path, typer.Argument(help="raw GNSS observations: a RINEX 2 or 3 observation file, a u-blox log with RXM-RAWX, or the phone's .nex")],
    out: Annotated[Path, typer.Option(help="output folder: gnss.txt (KF-GINS GNSS with velocity), epochs.csv, summary.json")],
    nav: Annotated[Optional[list[Path]], typer.Option(help="RINEX navigation file (GPS, Galileo, BeiDou, GLONASS); repeat for several. "
                                                           "Optional where the file carries its own (a .nex, RXM-SFRBX)")] = None,
    date: Annotated[Optional[str], typer.Option(help="YYYY-MM-DD near the recording: dates a .nex's ten-bit broadcast week "
                                                     "(default today: right for recordings of the last ten years)")] = None,
    smooth: Annotated[float, typer.Option(help="Doppler-smoothing window of the code pseudoranges (s); 0: none")] = 100.0,
    kinematic: Annotated[bool, typer.Option("--kinematic", help="one filter and smoother over all epochs (a car's motion and the "
                                                             "clock between them, each satellite tested against the prediction), "
                                                             "not epoch by epoch; --smooth does not apply")] = False,
    max_horizontal_std: Annotated[Optional[float], typer.Option(help="keep only fixes whose horizontal std (m) is at most this "
                                                                     "(default: all; a filter weights them by their std)")] = None,
) -> None:
    """Single-point fixes from raw GNSS: the code Doppler-smoothed, per epoch weighted least squares
    (C/N0 weights, Klobuchar and Saastamoinen, a clock per system), chi-square fault exclusion, velocity
    from Doppler, a std per fix; with --kinematic, fixes from one filter and smoother over the epochs.
    OUT/gnss.txt is what `landnav process --gnss` takes."""
    import datetime as dt
    import warnings

    from landnav.gnss import kinematic as multi_epoch
    from landnav.gnss import spp as single_point
    from landnav.gpstime import gps_seconds_of_week
    from landnav.io.raw_gnss import read_raw_gnss
    from landnav.output.fixes import write_fixes

    if kinematic and smooth != 100.0:
        console.print("[yellow]warning:[/] --smooth does not apply with --kinematic (its filter smooths the code "
                      "with the Doppler itself): ignored", highlight=False)
    folder = out_folder(out, "gnss.txt, epochs.csv and summary.json")
    pivot = None
    if date is not None:
        try:
            pivot = gps_seconds_of_week(dt.datetime.fromisoformat(date).replace(tzinfo=dt.timezone.utc))[0]
        except ValueError:
            fail(InputError(f"--date {date!r}: expected YYYY-MM-DD"))
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            raw = read_raw_gnss(observations, nav or [], pivot)
            klob_from = "GPS" if "GPS" in raw.navigation.klobuchar else next(iter(raw.navigation.klobuchar), None)
            klob = raw.navigation.klobuchar.get(klob_from) if klob_from else None
            nav_args = (raw.observations, raw.navigation.ephemerides, klob, raw.observations.approx_position_ecef_m,
                        raw.navigation.glonass)
            fixes, counts = (multi_epoch.solve(*nav_args) if kinematic
                             else single_point.solve(*nav_args, smooth_s=smooth))
        if max_horizontal_std is not None and fixes:
            from landnav.gnss.fixes import horizontal_std_m
            kept = [f for f, h in zip(fixes, horizontal_std_m(fixes)) if h <= max_horizontal_std]
            counts["above_max_horizontal_std"] = len(fixes) - len(kept)
            fixes = kept
        if not fixes:
            raise InputError(f"no epoch could be solved ({counts['epochs']} epochs, none with enough satellites "
                             "that have an ephemeris)", source=observations)
        paths = write_fixes(folder, fixes, counts, raw.sources | {"reader_counts": raw.counts}, klob_from)
    except InputError as e:
        fail(e)
    for w in caught:
        console.print(f"[yellow]warning:[/] {w.message}", highlight=False)
    c = counts
    stdout.print(f"{c['solved']} of {c['epochs']} epochs solved ({c['no_fix']} without a fix); satellites used "
                 f"{c['satellites_used']}, excluded {c['satellites_excluded']}"
                 + (f"; {c['above_max_horizontal_std']} fixes above --max-horizontal-std left out"
                    if "above_max_horizontal_std" in c else ""), highlight=False, soft_wrap=True)
    for k, p in paths.items():
        stdout.print(f"  {k}: {p}", highlight=False)
