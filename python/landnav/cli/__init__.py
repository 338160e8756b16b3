"""The ``landnav`` command."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from landnav.errors import InputError
from landnav.units import DEG, G0_M_S2

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="landnav: land-vehicle INS/GNSS post-processing. SI units inside; "
                       "degrees, g and deg/h only at the edges, named in each option.")
console = Console(stderr=True)


def _floats(text: str, n: int | None, what: str) -> list[float]:
    try:
        vals = [float(x) for x in text.split(",")]
    except ValueError:
        raise typer.BadParameter(f"{what}: expected comma-separated numbers, got {text!r}") from None
    if n is not None and len(vals) != n:
        raise typer.BadParameter(f"{what}: expected {n} comma-separated numbers, got {len(vals)}")
    return vals


def _windows(texts: list[str]) -> list[tuple[float, float]]:
    out = []
    for t in texts:
        a = _floats(t.replace(":", ","), 2, "--outage")
        if not a[1] > a[0]:
            raise typer.BadParameter(f"--outage {t!r}: the end must be after the start")
        out.append((a[0], a[1]))
    return out


def _progress() -> Progress:
    return Progress(TextColumn("{task.description}"), BarColumn(), TextColumn("{task.percentage:>3.0f}%"),
                    TimeElapsedColumn(), console=console, transient=True)


def _fail(e: Exception) -> None:
    console.print(f"[bold red]error:[/] {e}")
    raise typer.Exit(2)


@app.command()
def simulate(
    out: Annotated[Path, typer.Option(help="output folder: imu.txt, gnss.txt, truth.nav, scenario.json")],
    scenario: Annotated[str, typer.Option(help="static, straight, survey, city or long")] = "city",
    grade: Annotated[str, typer.Option(help="perfect, rga300ca, mems-automotive, tactical or navigation")] = "rga300ca",
    seed: Annotated[int, typer.Option(help="random seed of the sensor and GNSS errors")] = 1,
    rate: Annotated[float, typer.Option(help="IMU rate (Hz)")] = 200.0,
    gnss_rate: Annotated[float, typer.Option(help="GNSS rate (Hz); the IMU rate must be a multiple")] = 1.0,
    gnss_std: Annotated[str, typer.Option(help="GNSS noise std north,east,down (m)")] = "0.5,0.5,1.0",
    lever_arm: Annotated[str, typer.Option(help="GNSS antenna in the body frame forward,right,down (m)")] = "0,0,-1",
    outage: Annotated[Optional[list[str]], typer.Option(help="GNSS outage START:END (s from the start); repeatable")] = None,
    outliers: Annotated[int, typer.Option(help="number of GNSS outliers (jumps of 5-50 m)")] = 0,
    duration: Annotated[Optional[float], typer.Option(help="length of the static scenario (s)")] = None,
    start: Annotated[str, typer.Option(help="start position lat,lon (deg),height (m)")] = "45,10,100",
    heading: Annotated[float, typer.Option(help="initial heading (deg from north)")] = 30.0,
    also: Annotated[Optional[str], typer.Option(help="also write the drive as receiver logs: ubx (drive.ubx: NAV-PVT + ESF-MEAS), nmea (gnss.nmea)")] = None,
) -> None:
    """Simulate a drive: exact IMU increments with a grade's errors, GNSS fixes, and the truth."""
    from landnav import sim

    try:
        with _progress() as p:
            task = p.add_task(f"simulating {scenario} ({grade})", total=None)
            res = sim.simulate(scenario, grade, seed, rate_hz=rate, gnss_rate_hz=gnss_rate,
                               gnss_std_ned_m=_floats(gnss_std, 3, "--gnss-std"),
                               lever_arm_b_m=_floats(lever_arm, 3, "--lever-arm"),
                               outages_s=_windows(outage or []), n_outliers=outliers,
                               start=_floats(start, 3, "--start"), heading_deg=heading, duration_s=duration,
                               progress=lambda k: p.advance(task, k))
            p.update(task, description="writing files")
            paths = sim.write(res, out)
            for fmt in [f.strip() for f in (also or "").split(",") if f.strip()]:
                if fmt == "ubx":
                    from landnav.io.ubx import write_ubx
                    paths["ubx"] = out / "drive.ubx"
                    write_ubx(paths["ubx"], res.gnss, res.info["week"], res.imu)
                elif fmt == "nmea":
                    from landnav.io.dgps import write_nmea
                    paths["nmea"] = out / "gnss.nmea"
                    write_nmea(paths["nmea"], res.gnss, res.info["week"])
                else:
                    raise InputError(f"--also {fmt!r}: ubx or nmea")
    except (ValueError, InputError) as e:
        _fail(e)
    info = res.info
    console.print(f"{info['scenario']}: {info['duration_s']:.0f} s, {info['distance_m']:.0f} m, "
                  f"{len(res.imu)} IMU records, {len(res.gnss)} GNSS fixes -> {out}/")
    for k, v in paths.items():
        console.print(f"  {k}: {v}")


def _read_imu(path: Path, strict: bool, gyro_range: float, accel_range: float):
    from landnav.io import read_imu

    imu = read_imu(path, strict=strict)
    imu.check_range(gyro_range * DEG, accel_range * G0_M_S2)
    return imu


def _initial_state(imu, init_from: Optional[Path], init: Optional[str], init_time: Optional[float]):
    from landnav.io import read_nav
    from landnav.types import NavState

    if (init_from is None) == (init is None):
        raise typer.BadParameter("give exactly one of --init-from and --init")
    if init_from is not None:
        truth = read_nav(init_from)
        lo = imu.time_s[0] - 1.01 * imu.nominal_dt_s
        k = np.flatnonzero((truth.time_s >= lo) & (truth.time_s <= imu.time_s[-1]))
        if init_time is not None:
            k = k[np.abs(truth.time_s[k] - init_time) < 1e-6]
        if not len(k):
            raise InputError(f"no epoch at the start of the IMU data ({float(imu.time_s[0])!r} s)"
                             + (f" or at --init-time {init_time!r}" if init_time is not None else ""),
                             source=init_from)
        return truth.state(int(k[0])), truth.week
    t0 = init_time if init_time is not None else float(imu.time_s[0])
    return NavState.from_degrees(t0, _floats(init, 9, "--init"), source="--init"), None


@app.command()
def mechanize(
    imu: Annotated[Path, typer.Option(help="IMU increment file (KF-GINS format)")],
    out: Annotated[Path, typer.Option(help="output navigation file (.nav)")],
    init_from: Annotated[Optional[Path], typer.Option(help="take the initial state from this nav file (truth) at the IMU start")] = None,
    init: Annotated[Optional[str], typer.Option(help="initial state lat,lon (deg),h (m),vn,ve,vd (m/s),roll,pitch,yaw (deg)")] = None,
    init_time: Annotated[Optional[float], typer.Option(help="time of the initial state (s of week); default: the first IMU record")] = None,
    week: Annotated[Optional[int], typer.Option(help="GNSS week written to the nav file")] = None,
    strict: Annotated[bool, typer.Option(help="make IMU gaps (> 5 intervals) errors instead of warnings")] = False,
    gyro_range: Annotated[float, typer.Option(help="gyro range (deg/s): a larger rate is an error")] = 2000.0,
    accel_range: Annotated[float, typer.Option(help="accelerometer range (g): a larger specific force is an error")] = 50.0,
) -> None:
    """Free-inertial navigation from an initial state (no aiding)."""
    from landnav.io import write_nav
    from landnav.processing.mechanize import mechanize as run

    try:
        with _progress() as p:
            task = p.add_task("reading IMU", total=3)
            data = _read_imu(imu, strict, gyro_range, accel_range)
            state, truth_week = _initial_state(data, init_from, init, init_time)
            p.update(task, advance=1, description="mechanizing")
            traj = run(data, state, week if week is not None else truth_week)
            p.update(task, advance=1, description="writing")
            write_nav(out, traj)
            p.update(task, advance=1)
    except InputError as e:
        _fail(e)
    console.print(f"{len(traj)} epochs, {traj.time_s[-1] - traj.time_s[0]:.1f} s -> {out}")


@app.command()
def evaluate(
    nav: Annotated[Path, typer.Option(help="navigation file to assess")],
    truth: Annotated[Path, typer.Option(help="reference navigation file")],
    json_out: Annotated[Optional[Path], typer.Option("--json", help="write the summary as JSON here")] = None,
    at: Annotated[Optional[str], typer.Option(help="also report the errors at these times (s since the first common epoch), comma-separated")] = None,
) -> None:
    """Horizontal, vertical, velocity and attitude errors (m, m/s, deg) against a reference."""
    from landnav.evaluate import compare, summary
    from landnav.io import read_nav

    try:
        s = summary(compare(read_nav(nav), read_nav(truth)), _floats(at, None, "--at") if at else ())
    except InputError as e:
        _fail(e)
    table = Table(title=f"{nav} vs {truth}: {s['epochs']} epochs over {s['span_s']:.1f} s")
    table.add_column("error")
    for c in ("RMS", "max", "final"):
        table.add_column(c, justify="right")
    for k in ("horizontal_m", "vertical_m", "speed_error_m_s", "roll_deg", "pitch_deg", "yaw_deg"):
        table.add_row(k, *(f"{s[k][c]:.6g}" for c in ("rms", "max", "final")))
    Console().print(table)
    for a, v in s.get("at", {}).items():
        Console().print(f"at {a} s: horizontal {v['horizontal_m']:.6g} m, vertical {v['vertical_m']:.6g} m, "
                        f"yaw {v['yaw_deg']:.6g} deg")
    if json_out:
        json_out.write_text(json.dumps(s, indent=1) + "\n")


def _load_run(config: Path, imu: Optional[Path], gnss: Optional[Path], odometer: Optional[Path], strict: bool):
    """The configuration and the run's data in landnav's types (any supported format)."""
    from landnav import config as cfgmod
    from landnav.io.formats import read_run

    cfg = cfgmod.load(config)
    imu_p = imu or cfg.path("imu")
    gnss_p = gnss or cfg.path("gnss")
    if imu_p is None or gnss_p is None:
        raise InputError("no IMU or GNSS file: give --imu and --gnss or name them in the configuration", source=config)
    run = read_run(cfg, Path(imu_p), Path(gnss_p), odometer or cfg.path("odometer"), strict)
    if run.week is None and cfg.get("input", "gps_week") >= 0:
        run.week = cfg.get("input", "gps_week")
    return cfg, run


def _summary_table(summary: dict, title: str) -> Table:
    t = Table(title=title)
    for c in ("update", "accepted", "rejected"):
        t.add_column(c, justify="right")
    for k, v in summary["updates"].items():
        t.add_row(k, str(v["accepted"]), str(v["rejected"]))
    return t


@app.command()
def process(
    config: Annotated[Path, typer.Option(help="KF-GINS YAML (taken as it is) or landnav TOML configuration")],
    out: Annotated[Optional[Path], typer.Option(help="output folder (default: the configuration's outputpath)")] = None,
    imu: Annotated[Optional[Path], typer.Option(help="IMU file: KF-GINS text, mapped CSV/Parquet or UBX (default: from the configuration)")] = None,
    gnss: Annotated[Optional[Path], typer.Option(help="GNSS file: KF-GINS text, mapped CSV/Parquet, UBX or NMEA (default: from the configuration)")] = None,
    odometer: Annotated[Optional[Path], typer.Option(help="odometer file: seconds of week, speed (m/s)")] = None,
    strict: Annotated[bool, typer.Option(help="make IMU gaps (> 5 intervals) errors instead of warnings")] = False,
    export: Annotated[Optional[str], typer.Option(help="also export: geojson,kml,gpx,parquet,csv (default: export.formats)")] = None,
    report: Annotated[bool, typer.Option("--report", help="also write report.html (plots and tables, self-contained)")] = False,
    truth: Annotated[Optional[Path], typer.Option(help="reference nav file for the plots and report's errors")] = None,
) -> None:
    """GNSS/INS processing: forward filter and RTS smoother. Writes forward.nav, smoothed.nav,
    imu_err.txt and std.txt (and their smoothed_ twins), updates.csv and summary.json; with
    --export the map formats, with --report the plots and report.html."""
    from landnav.processing.pipeline import filter_run, thesis_run
    from landnav.output.results import read_results, write_solution

    try:
        with _progress() as p:
            task = p.add_task("reading", total=4)
            cfg, run = _load_run(config, imu, gnss, odometer, strict)
            out_dir = out or cfg.path("output")
            if out_dir is None:
                raise InputError("no output folder: give --out or outputpath in the configuration", source=config)
            if cfg.get("processing", "mechanization") == "thesis":
                p.update(task, description="thesis mechanization")
                table = thesis_run(run, cfg)
                Path(out_dir).mkdir(parents=True, exist_ok=True)
                from landnav.io.table import atomic_write_text
                atomic_write_text(Path(out_dir) / "thesis.csv", table.to_csv(index=False, float_format="%.6f"))
                p.update(task, completed=4)
        if cfg.get("processing", "mechanization") == "thesis":
            r = table.iloc[-1]
            console.print(f"thesis mode ({cfg.get('processing', 'thesis_denoiser')}): {len(table)} samples, end at "
                          f"x {r.x_m:.2f} m, y {r.y_m:.2f} m -> {out_dir}/thesis.csv")
            return
        with _progress() as p:
            task = p.add_task("filtering and smoothing", total=3)
            sol = filter_run(run, cfg)
            p.update(task, advance=1, description="writing")
            write_solution(sol, out_dir, {"configuration": str(config), "imu": run.imu.source, "gnss": run.gnss.source,
                                          "gps_week": run.week, "imu_records": len(run.imu), "gnss_fixes": len(run.gnss),
                                          "imu_rate_hz": 1.0 / run.imu.nominal_dt_s, "reader_notes": run.notes,
                                          "configuration_values": cfg.values})
            p.update(task, advance=1, description="exports and report")
            formats = export if export is not None else cfg.get("export", "formats")
            if formats or report or cfg.get("export", "report"):
                res = read_results(out_dir)
                _export_and_report(res, Path(out_dir), formats, cfg.get("export", "solution"),
                                   report or cfg.get("export", "report"), truth, cfg.get("time", "leap_seconds"))
            p.update(task, advance=1)
    except InputError as e:
        _fail(e)
    s = sol.summary()
    Console().print(_summary_table(s, f"{s['span_s']:.1f} s processed, {s['epochs']} epochs at {s['output_rate_hz']:.2f} Hz"))
    k = s["solution_kinds"]
    console.print(f"solution: {100 * k['gnss']:.1f} % GNSS-aided, {100 * k['constrained']:.1f} % constrained only, "
                  f"{100 * k['free']:.1f} % free-inertial")
    console.print(f"results in {out_dir}/")


def _export_and_report(res, out_dir: Path, formats: str, solution: str, report: bool, truth: Optional[Path],
                       leap_s: int) -> None:
    from landnav.output.export import export as write_exports
    if formats:
        write_exports(res, out_dir, formats, solution, leap_s)
    if report:
        from landnav.output.report import write_report
        write_report(res, out_dir / "report.html", truth_path=truth)


def _list_files(paths: dict) -> None:
    for k, v in paths.items():
        console.print(f"  {k}: {v}")


@app.command("export")
def export_cmd(
    folder: Annotated[Path, typer.Argument(help="a results folder of landnav process")],
    to: Annotated[str, typer.Option(help="formats, comma-separated: geojson,kml,gpx,parquet,csv")] = "geojson,kml,gpx,parquet,csv",
    out: Annotated[Optional[Path], typer.Option(help="where to write (default: the results folder)")] = None,
    solution: Annotated[str, typer.Option(help="smoothed or forward")] = "smoothed",
    leap_seconds: Annotated[int, typer.Option(help="GPS - UTC (s) for the ISO 8601 times")] = 18,
) -> None:
    """Map-ready files of a solution: track.geojson (LineString + points with time, std and
    kind), track.kml (coloured by horizontal std), track.gpx, track.parquet (units in the
    schema), track.csv (units in the header)."""
    from landnav.output.export import export as write_exports
    from landnav.output.results import read_results

    if solution not in ("smoothed", "forward"):
        _fail(InputError(f"--solution {solution!r}: smoothed or forward"))
    try:
        paths = write_exports(read_results(folder), out or folder, to, solution, leap_seconds)
    except InputError as e:
        _fail(e)
    _list_files(paths)


@app.command("plot")
def plot_cmd(
    folder: Annotated[Path, typer.Argument(help="a results folder of landnav process")],
    truth: Annotated[Optional[Path], typer.Option(help="reference nav file: error plots with +-3 sigma")] = None,
    out: Annotated[Optional[Path], typer.Option(help="where to write the PNGs (default: the results folder)")] = None,
) -> None:
    """Figures of a solution: track (coloured by std, outages marked), IMU error estimates,
    normalised innovations per update kind with the gate; with --truth the errors with +-3
    sigma and the error growth in outages."""
    from landnav.output.report import make_figures
    from landnav.output.results import read_results

    try:
        figs = make_figures(read_results(folder), out or folder, truth)
    except InputError as e:
        _fail(e)
    _list_files(figs)


@app.command("report")
def report_cmd(
    folder: Annotated[Path, typer.Argument(help="a results folder of landnav process")],
    truth: Annotated[Optional[Path], typer.Option(help="reference nav file: errors in the report")] = None,
    out: Annotated[Optional[Path], typer.Option(help="the HTML file (default: FOLDER/report.html)")] = None,
) -> None:
    """One self-contained HTML report (figures embedded; opens without a network): run and
    accuracy summaries, update statistics, outages, all plots."""
    from landnav.output.report import write_report
    from landnav.output.results import read_results

    try:
        path = write_report(read_results(folder), out or folder / "report.html", truth_path=truth)
    except InputError as e:
        _fail(e)
    console.print(f"report: {path}")


@app.command()
def outage(
    config: Annotated[Path, typer.Option(help="KF-GINS YAML or landnav TOML configuration")],
    out: Annotated[Path, typer.Option(help="output folder: outages.csv, outage_growth.csv/png, summary.json")],
    imu: Annotated[Optional[Path], typer.Option(help="IMU increment file (default: from the configuration)")] = None,
    gnss: Annotated[Optional[Path], typer.Option(help="GNSS position file (default: from the configuration)")] = None,
    odometer: Annotated[Optional[Path], typer.Option(help="odometer file: seconds of week, speed (m/s)")] = None,
    outages: Annotated[Optional[str], typer.Option(help="outage windows START:END,... (s from the start of the IMU data)")] = None,
    every: Annotated[Optional[float], typer.Option(help="one outage every this many seconds (s)")] = None,
    length: Annotated[Optional[float], typer.Option(help="length of each outage (s), with --every")] = None,
    truth: Annotated[Optional[Path], typer.Option(help="reference nav file; default: the smoothed full-GNSS solution")] = None,
) -> None:
    """GNSS-outage study: remove the fixes in windows, process forward and smoothed, and report
    the horizontal error (m) of each pass in each outage and its growth with time."""
    import json

    from landnav.io import read_nav
    from landnav.fleet.outage import study, windows_every
    from landnav.plotting.analysis import plot_outage_growth

    try:
        cfg, run = _load_run(config, imu, gnss, odometer, False)
        data, fixes, odo = run.imu, run.gnss, run.odometer
        t0, t1 = float(data.time_s[0]), float(data.time_s[-1])
        if outages is not None and every is None:
            wins = [(t0 + a, t0 + b) for a, b in _windows([w for w in outages.split(",") if w])]
        elif every is not None and length is not None and outages is None:
            wins = windows_every(t0, t1, every, length)
        else:
            raise typer.BadParameter("give --outages, or --every with --length")
        ref = read_nav(truth) if truth else None
        with _progress() as p:
            task = p.add_task(f"{len(wins)} outages: processing", total=None)
            res = study(data, fixes, cfg, wins, ref, odo)
            p.update(task, description="writing")
        Path(out).mkdir(parents=True, exist_ok=True)
        res.table.to_csv(Path(out) / "outages.csv", index=False, float_format="%.4f")
        res.growth.to_csv(Path(out) / "outage_growth.csv", index=False, float_format="%.4f")
        plot_outage_growth(res.growth, Path(out) / "outage_growth.png")
        summ = {"reference": res.reference_kind, "outages": len(wins),
                "forward_max_m": float(res.table.forward_max_m.max()),
                "smoothed_max_m": float(res.table.smoothed_max_m.max()),
                "forward_mean_of_max_m": float(res.table.forward_max_m.mean()),
                "smoothed_mean_of_max_m": float(res.table.smoothed_max_m.mean())}
        (Path(out) / "summary.json").write_text(json.dumps(summ, indent=1) + "\n")
    except InputError as e:
        _fail(e)
    t = Table(title=f"GNSS outages against the {res.reference_kind}: horizontal error (m)")
    for c in ("outage", "start (s)", "length (s)", "forward max", "forward RMS", "smoothed max", "smoothed RMS"):
        t.add_column(c, justify="right")
    for r in res.table.itertuples():
        t.add_row(str(r.outage), f"{r.start_s - t0:.0f}", f"{r.length_s:.0f}", f"{r.forward_max_m:.2f}",
                  f"{r.forward_rms_m:.2f}", f"{r.smoothed_max_m:.2f}", f"{r.smoothed_rms_m:.2f}")
    Console().print(t)


@app.command()
def demo(
    out: Annotated[Path, typer.Option(help="output folder")] = Path("landnav-demo"),
    scenario: Annotated[str, typer.Option(help="static, straight, survey, city or long")] = "city",
    seed: Annotated[int, typer.Option(help="random seed")] = 1,
) -> None:
    """The main job on an embedded drive: a simulated city drive with a MEMS IMU and 1 Hz GNSS with
    two 30 s outages, processed forward and smoothed, evaluated against the truth; writes the
    nav files, errors.png, outage_growth.png, outages.csv and summary.md."""
    from landnav.demo import run_demo

    try:
        table = run_demo(out, scenario, seed, _progress)
    except (InputError, ValueError) as e:
        _fail(e)
    Console().print(table)
    console.print(f"results in {out}/: forward.nav, smoothed.nav, summary.md, errors.png, outages.csv, "
                  "outage_growth.png, track.geojson/.kml/.gpx/.parquet/.csv; the simulated input in data/")
    console.print(f"open {(out / 'report.html').resolve()} in a browser to see the drive")


@app.command()
def characterize(
    static_log: Annotated[Path, typer.Argument(help="IMU increment file of the unit at rest (KF-GINS format)")],
    out: Annotated[Path, typer.Option(help="output folder: allan.csv, noise.csv, allan.png")] = Path("characterization"),
    write_config: Annotated[Optional[Path], typer.Option(help="write the filter's noise block here (.toml or KF-GINS .yaml)")] = None,
    grade: Annotated[Optional[str], typer.Option(help="compare with this preset's figures (rga300ca, mems-automotive, ...)")] = None,
    max_tau: Annotated[Optional[float], typer.Option(help="longest cluster time (s); the log must last twice as long")] = None,
    gyro_range: Annotated[Optional[float], typer.Option(help="gyro range (deg/s), to count saturated samples")] = None,
    accel_range: Annotated[Optional[float], typer.Option(help="accelerometer range (g), to count saturated samples")] = None,
) -> None:
    """Allan deviation of every axis with confidence intervals, fitted noise terms in filter
    units (deg/sqrt(h), m/s/sqrt(h), deg/h, mGal), and the filter's noise block."""
    from landnav import characterize as ch
    from landnav.io import read_imu
    from landnav.plotting.analysis import plot_allan
    from landnav.sim import GRADES

    try:
        with _progress() as p:
            task = p.add_task("reading", total=3)
            imu = read_imu(static_log, strict=True)
            ch.check_static(imu, gyro_range * DEG if gyro_range else None,
                            accel_range * G0_M_S2 if accel_range else None)
            p.update(task, advance=1, description="Allan deviation")
            a = ch.allan(imu, max_tau)
            terms = ch.fit(a)
            p.update(task, advance=1, description="writing")
            out.mkdir(parents=True, exist_ok=True)
            import pandas as pd
            cols = {f"adev_{n}": a.adev[:, k] for k, n in enumerate(ch.AXES)}
            cols |= {f"lo_{n}": a.lo[:, k] for k, n in enumerate(ch.AXES)} | {f"hi_{n}": a.hi[:, k] for k, n in enumerate(ch.AXES)}
            pd.DataFrame({"tau_s": a.tau_s, **cols, "edf": a.edf}).to_csv(out / "allan.csv", index=False, float_format="%.6g")
            units = ch.in_filter_units(terms)
            units.to_csv(out / "noise.csv", float_format="%.6g")
            plot_allan(a, terms, out / "allan.png", f"Allan deviation of {static_log.name}")
            block = ch.noise_config(a, terms)
            if write_config:
                ch.write_noise_config(write_config, block, str(static_log))
            p.update(task, advance=1)
    except InputError as e:
        _fail(e)
    t = Table(title=f"Noise terms of {static_log.name} ({len(imu) * imu.nominal_dt_s / 3600:.2f} h)")
    for c in ("axis", "random walk", "bias instability", "rate random walk"):
        t.add_column(c, justify="right")
    for axis, r in units.iterrows():
        t.add_row(axis, f"{r.random_walk:.4g} {r.random_walk_unit}", f"{r.bias_instability:.4g} {r.bias_instability_unit}",
                  f"{r.rate_random_walk:.4g} {r.rate_random_walk_unit}")
    Console().print(t)
    if grade:
        chk = ch.datasheet_check(terms, GRADES[grade])
        chk.to_csv(out / "datasheet.csv", index=False, float_format="%.6g")
        t = Table(title=f"against the {grade} figures")
        for c in ("axis", "term", "fitted", "datasheet", "unit", "pass"):
            t.add_column(c)
        for r in chk.itertuples():
            t.add_row(r.axis, r.term, f"{r.fitted:.4g}", f"{r.datasheet:.4g}", r.unit, "pass" if r._6 else "FAIL")
        Console().print(t)
    console.print(f"results in {out}/" + (f"; noise block in {write_config}" if write_config else ""))


@app.command()
def calibrate(
    log: Annotated[Path, typer.Argument(help="IMU increment file (KF-GINS format)")],
    six_position: Annotated[bool, typer.Option("--six-position", help="accelerometers from six static orientations")] = False,
    rotations: Annotated[Optional[str], typer.Option(help="gyros from rotations of these angles (deg), comma-separated, in order")] = None,
    lat: Annotated[float, typer.Option(help="latitude of the test site (deg), for the local gravity")] = 45.0,
    height: Annotated[float, typer.Option(help="ellipsoidal height of the test site (m)")] = 0.0,
) -> None:
    """Calibration: accelerometer bias (mg), scale factor (ppm) and non-orthogonality from six
    static positions, or gyro scale factor (ppm) and bias (deg/h) from rotations of known angle."""
    from landnav import _core
    from landnav import characterize as ch
    from landnav.io import read_imu

    try:
        imu = read_imu(log)
        if six_position == (rotations is not None):
            raise typer.BadParameter("give --six-position or --rotations")
        if six_position:
            g = float(_core.normal_gravity(np.array([lat * DEG]), np.array([height]))[0])
            r = ch.six_position(imu, g)
            t = Table(title=f"six-position calibration (g = {g:.6f} m/s^2)")
            for c in ("axis", "bias (mg)", "scale factor (ppm)", "non-orthogonality (mrad)", "max residual (mg)"):
                t.add_column(c, justify="right")
            for k in range(3):
                mis = ", ".join(f"{1e3 * r['misalignment'][k, j]:.3f}" for j in range(3) if j != k)
                t.add_row("xyz"[k], f"{r['bias_m_s2'][k] / 9.80665e-3:.4f}", f"{r['scale'][k] * 1e6:.1f}", mis,
                          f"{np.abs(r['residual_m_s2'][:, k]).max() / 9.80665e-3:.4f}")
        else:
            r = ch.rotation_calibration(imu, _floats(rotations, None, "--rotations"))
            t = Table(title="gyro calibration from rotations")
            for c in ("axis", "rotations", "scale factor (ppm)", "bias (deg/h)", "max residual (deg)"):
                t.add_column(c, justify="right")
            for ax, v in r.items():
                t.add_row(ax, str(v["rotations"]), f"{v['scale'] * 1e6:.1f}", f"{v['bias_rad_s'] * 3600 / DEG:.3f}",
                          f"{np.abs(v['residual_deg']).max():.4f}")
    except InputError as e:
        _fail(e)
    Console().print(t)


@app.command()
def batch(
    manifest: Annotated[Path, typer.Argument(help="TOML or CSV list of drives (imu, gnss, config, optional odometer, truth, overrides)")],
    out: Annotated[Path, typer.Option(help="output folder: <drive>/ as landnav process writes it, summary.parquet")],
    scheduler: Annotated[Optional[str], typer.Option(help="Dask scheduler address, e.g. tcp://host:8786; default: a local cluster")] = None,
    workers: Annotated[int, typer.Option(help="worker processes of the local cluster")] = 2,
    threads: Annotated[int, typer.Option(help="threads per worker of the local cluster")] = 1,
    force: Annotated[bool, typer.Option(help="redo drives already done")] = False,
) -> None:
    """Process many drives on Dask, one task per drive; failing drives are recorded, done drives skipped."""
    from landnav.fleet.batch import check_overrides, dask_client, read_manifest, run_batch

    try:
        drives = read_manifest(manifest)
        check_overrides(drives, str(manifest))
        with dask_client(scheduler, workers, threads) as client, _progress() as p:
            task = p.add_task(f"{len(drives)} drives", total=len(drives))
            table = run_batch(drives, out, client, force, on_done=lambda row: p.advance(task))
    except InputError as e:
        _fail(e)
    t = Table(title=f"batch: {len(table)} drives -> {out}/summary.parquet")
    for c in ("drive", "status", "span (s)", "updates used", "rejected", "wall (s)", "error"):
        t.add_column(c)
    for r in table.to_dict("records"):
        t.add_row(r["drive"], r["status"], f"{r.get('span_s', float('nan')):.0f}", str(r.get("updates_used", "")),
                  str(r.get("updates_rejected", "")), f"{r.get('wall_s', float('nan')):.2f}", str(r.get("error", ""))[:60])
    Console().print(t)
    if (table.status == "failed").any():
        console.print(f"[yellow]{int((table.status == 'failed').sum())} drive(s) failed; see summary.parquet[/]")


@app.command()
def study(
    out: Annotated[Path, typer.Option(help="output folder: study.parquet, study_summary.parquet/csv, study.png")],
    grades: Annotated[str, typer.Option(help="IMU grades, comma-separated")] = "rga300ca,mems-automotive,tactical",
    outage_lengths: Annotated[str, typer.Option(help="outage lengths (s), comma-separated")] = "10,30,60,120",
    seeds: Annotated[int, typer.Option(help="seeds per grade (simulated drives)")] = 100,
    scenario: Annotated[str, typer.Option(help="static, straight, survey, city or long")] = "city",
    scheduler: Annotated[Optional[str], typer.Option(help="Dask scheduler address; default: a local cluster")] = None,
    workers: Annotated[int, typer.Option(help="worker processes of the local cluster")] = 2,
) -> None:
    """Monte-Carlo outage study: distribution of the maximum horizontal error per outage (m),
    median, 68 % and 95 %, per grade and outage length (one outage every 300 s of each drive)."""
    from landnav.fleet.batch import dask_client
    from landnav.plotting.analysis import plot_study
    from landnav.sim import GRADES, SCENARIOS
    from landnav.fleet.study import run_study

    try:
        gl = [g.strip() for g in grades.split(",") if g.strip()]
        for g in gl:
            if g not in GRADES:
                raise InputError(f"unknown grade {g!r}; choose from {', '.join(GRADES)}")
        if scenario not in SCENARIOS:
            raise InputError(f"unknown scenario {scenario!r}; choose from {', '.join(SCENARIOS)}")
        lengths = _floats(outage_lengths, None, "--outage-lengths")
        with dask_client(scheduler, workers) as client, _progress() as p:
            task = p.add_task(f"{len(gl) * seeds} simulated drives", total=len(gl) * seeds)
            summ = run_study(gl, lengths, seeds, scenario, out, client, on_done=lambda: p.advance(task))
        plot_study(summ, out / "study.png")
    except InputError as e:
        _fail(e)
    t = Table(title=f"maximum horizontal error per outage (m), {seeds} seeds, '{scenario}' drives")
    for c in ("grade", "length (s)", "pass", "outages", "median", "68 %", "95 %"):
        t.add_column(c, justify="right")
    for r in summ.itertuples():
        t.add_row(r.grade, f"{r.length_s:g}", r._3, str(r.outages), f"{r.median_m:.2f}", f"{r.p68_m:.2f}", f"{r.p95_m:.2f}")
    Console().print(t)


thesis_app = typer.Typer(add_completion=False, no_args_is_help=True,
                         help="The 2004 study's experiments on Gyroview logs, printed beside the study's tables.")
app.add_typer(thesis_app, name="thesis")


@thesis_app.command("static-drift")
def thesis_static_drift(
    log: Annotated[Path, typer.Argument(help="Gyroview log of the unit at rest")],
    durations: Annotated[str, typer.Option(help="run lengths (s), comma-separated")] = "10,30,50,70,100",
    start: Annotated[Optional[float], typer.Option(help="time of the log (s) where the runs start; default its start")] = None,
    out: Annotated[Optional[Path], typer.Option(help="write the table as CSV here, and its figure as PNG beside it")] = None,
) -> None:
    """Thesis-mode position drift (m) after each duration, per denoiser, beside the study's Table 3."""
    from landnav.thesis import experiments as te
    from landnav.io.gyroview import read_gyroview
    from landnav.plotting.thesis import plot_static_drift

    try:
        table = te.static_drift(read_gyroview(log), [float(d) for d in _floats(durations, None, "--durations")], start)
    except InputError as e:
        _fail(e)
    if out:
        table.to_csv(out, index=False, float_format="%.4f")
        plot_static_drift(table, out.with_suffix(".png"), f"Static drift of {log.name}, thesis mode")
    t = Table(title=f"static drift of {log.name} (m); low-pass: Butterworth {te.LOWPASS_CUTOFF_HZ:g} Hz, zero-phase")
    for c in ("duration (s)", "none", "low-pass", "study low-pass", "wavelet", "study wavelet"):
        t.add_column(c, justify="right")
    for r in table.itertuples():
        t.add_row(f"{r.duration_s:g}", f"{r.none_m:.3f}", f"{r.lowpass_m:.3f}", f"{r.study_lowpass_m:.3f}",
                  f"{r.wavelet_m:.3f}", f"{r.study_wavelet_m:.3f}")
    Console().print(t)


@thesis_app.command("turntable")
def thesis_turntable(
    log: Annotated[Path, typer.Argument(help="Gyroview log of yaw rotations between standstills")],
    angles: Annotated[str, typer.Option(help="the rotations' true angles (deg), comma-separated, in order")] = "15,30,45,60,75,90",
    spans: Annotated[Optional[str], typer.Option(help="the rotations as start:end times (s), comma-separated; default found between standstills")] = None,
    out: Annotated[Optional[Path], typer.Option(help="write the table as CSV here, and its figure as PNG beside it")] = None,
) -> None:
    """Measured angle per rotation (deg) beside the study's Table 6, and the yaw-rate scale factor and bias."""
    from landnav.thesis import experiments as te
    from landnav.io.gyroview import read_gyroview
    from landnav.plotting.thesis import plot_turntable

    try:
        table, fit = te.turntable(read_gyroview(log), _floats(angles, None, "--angles"), _spans(spans, "--spans"))
    except InputError as e:
        _fail(e)
    if out:
        table.to_csv(out, index=False, float_format="%.4f")
        plot_turntable(table, out.with_suffix(".png"), f"Turntable {log.name}")
    t = Table(title=f"turntable {log.name}: scale factor {fit['scale_factor'] * 100:.3f} %, bias {fit['bias_deg_s']:.4f} deg/s")
    for c in ("angle (deg)", "measured", "error", "study measured"):
        t.add_column(c, justify="right")
    for r in table.itertuples():
        t.add_row(f"{r.angle_deg:g}", f"{r.measured_deg:.3f}", f"{r.error_deg:+.3f}", f"{r.study_measured_deg:.3f}")
    Console().print(t)


THESIS_SURVEY_KW = {"rate_hz": 132.0, "gnss_std_ned_m": (0.5, 0.5, 1.0), "lever_arm_b_m": (0.3, 0.0, -0.3)}
THESIS_MOUNTING_DEG = (0.5, -0.5, 3.0)


@thesis_app.command("simulate")
def thesis_simulate(
    out: Annotated[Path, typer.Argument(help="output folder")],
    experiment: Annotated[str, typer.Option(help="static (110 s at rest, 100 Hz), turntable (15..90 deg) or survey (straight runs, 132 Hz)")] = "survey",
    seed: Annotated[int, typer.Option(help="random seed of the sensor and DGPS errors")] = 1,
    scale: Annotated[float, typer.Option(help="turntable: yaw-rate scale-factor error added (ratio)")] = 0.02,
    bias: Annotated[float, typer.Option(help="turntable: yaw-rate bias added (deg/s)")] = 0.05,
    grade: Annotated[str, typer.Option(help="sensor grade: rga300ca-typical (fitted to the study's static test) or rga300ca (datasheet maxima)")] = "rga300ca-typical",
) -> None:
    """Simulated RGA300CA Gyroview logs for the study's experiments: gyroview.txt, and for the
    survey dgps.txt (1 Hz, 0.5 m noise), truth.nav and the unit mounted 0.5/-0.5/3 deg
    (roll/pitch/yaw) on the car."""
    from landnav import sim
    from landnav.io import write_gnss, write_nav
    from landnav.io.gyroview import GyroviewLog, write_gyroview
    from landnav.sim.gyroview import gyroview_log
    from landnav.sim.motion import stand, turn

    out.mkdir(parents=True, exist_ok=True)
    if experiment == "static":
        write_gyroview(out / "gyroview.txt", gyroview_log(sim.simulate("static", grade, seed, rate_hz=100.0,
                                                                       duration_s=110.0), seed=seed))
    elif experiment == "turntable":
        segs = [stand(10)]
        for a in (15, 30, 45, 60, 75, 90):
            segs += [turn(a / 15, a), stand(10)]
        g = gyroview_log(sim.simulate(segs, "perfect", seed, rate_hz=132.0), seed=seed)
        write_gyroview(out / "gyroview.txt", GyroviewLog(g.time_s, g.roll_rad, g.pitch_rad,
                                                         g.yaw_rate_rad_s * (1 + scale) + bias * DEG, g.f_b))
    elif experiment == "survey":
        s = sim.simulate("survey", grade, seed, **THESIS_SURVEY_KW)
        write_gyroview(out / "gyroview.txt", gyroview_log(s, zero_time=False, mounting_rpy_deg=THESIS_MOUNTING_DEG,
                                                          seed=seed))
        write_gnss(out / "dgps.txt", s.gnss)
        write_nav(out / "truth.nav", s.truth)
    else:
        _fail(InputError(f"unknown experiment {experiment!r}: static, turntable or survey"))
    console.print(f"{experiment} (seed {seed}) -> {out}/")


def _spans(text: str | None, option: str) -> list[tuple[float, float]] | None:
    """``"a:b,c:d"`` as [(a, b), (c, d)] (seconds), or None."""
    if not text:
        return None
    out = []
    for part in text.split(","):
        try:
            a, b = (float(x) for x in part.split(":"))
        except ValueError:
            raise InputError(f"{option}: {part.strip()!r} is not start:end in seconds") from None
        if not b > a:
            raise InputError(f"{option}: {part.strip()!r} ends before it starts")
        out.append((a, b))
    return out


@thesis_app.command("straight")
def thesis_straight(
    imu: Annotated[Path, typer.Option(help="Gyroview log of the survey (one time base with the DGPS)")],
    gnss: Annotated[Path, typer.Option(help="DGPS: NMEA (.nmea), Trimble CSV (.csv) or KF-GINS gnss.txt")],
    out: Annotated[Optional[Path], typer.Option(help="write the table as CSV here, and its figure as PNG beside it")] = None,
    speed_min: Annotated[float, typer.Option(help="DGPS speed (m/s) above which the vehicle is on a run")] = 1.5,
    runs: Annotated[Optional[str], typer.Option(help="the runs as start:end times (s), comma-separated; default found from the DGPS speed")] = None,
    full: Annotated[bool, typer.Option(help="also run the log through full mode (the GNSS/INS filter on the reduced sensor set)")] = False,
    config: Annotated[Optional[Path], typer.Option(help="full mode's TOML configuration; default the RGA300CA datasheet noise")] = None,
    truth: Annotated[Optional[Path], typer.Option(help="reference trajectory (.nav) for the errors instead of the DGPS distances")] = None,
) -> None:
    """Per straight run: DGPS distance, thesis-mode along-track error (DGPS minus INS, m) and
    lateral drift (m) per denoiser, beside the study's Table 8; with --full, full mode's errors
    DGPS-aided and with no DGPS from each run's start on."""
    from landnav.thesis import experiments as te
    from landnav.io import read_gnss, read_nav
    from landnav.io.dgps import read_nmea, read_trimble_csv
    from landnav.io.gyroview import read_gyroview
    from landnav.plotting.thesis import plot_straight

    try:
        suffix = gnss.suffix.lower()
        fixes = read_nmea(gnss) if suffix == ".nmea" else read_trimble_csv(gnss) if suffix == ".csv" else read_gnss(gnss)
        log = read_gyroview(imu)
        spans = _spans(runs, "--runs")
        if full:
            from landnav.config import load as load_config
            from landnav.sim import GRADES
            from landnav.fleet.study import config_for_grade
            cfg = load_config(config) if config else config_for_grade(GRADES["rga300ca"])
            table = te.full_mode_comparison(log, fixes, cfg, read_nav(truth) if truth else None, spans)
        else:
            table = te.straight_runs(log, fixes, speed_min, runs=spans)
    except InputError as e:
        _fail(e)
    if out:
        table.to_csv(out, index=False, float_format="%.4f")
        plot_straight(table, out.with_suffix(".png"), f"Straight runs of {imu.name}: along-track error")
    if full:
        ref = table.attrs["reference"]
        t = Table(title=f"straight runs of {imu.name}: along-track error, {ref} minus measured (m)")
        for c in ("run", f"{ref} (m)", "thesis low-pass", "thesis wavelet", "full, DGPS", "full, no DGPS", "study low-pass",
                  "study wavelet"):
            t.add_column(c, justify="right")
        for r in table.itertuples():
            key = int(round(r.reference_m / 10.0) * 10)
            t.add_row(str(r.run), f"{r.reference_m:.2f}", f"{r.thesis_lowpass_m:+.2f}", f"{r.thesis_wavelet_m:+.2f}",
                      f"{r.full_dgps_m:+.3f}", f"{r.full_free_m:+.2f}",
                      f"{te.STUDY_STRAIGHT_M['lowpass'].get(key, float('nan')):.2f}",
                      f"{te.STUDY_STRAIGHT_M['wavelet'].get(key, float('nan')):.2f}")
        Console().print(t)
        return
    t = Table(title=f"straight runs of {imu.name}: along-track error, DGPS minus INS (m); Table 8 prints unsigned means")
    for c in ("run", "DGPS (m)", "none", "low-pass", "wavelet", "lateral, low-pass (m)", "study low-pass", "study wavelet"):
        t.add_column(c, justify="right")
    for r in table.itertuples():
        key = int(round(r.gps_distance_m / 10.0) * 10)
        t.add_row(str(r.run), f"{r.gps_distance_m:.2f}", f"{r.none_dx_m:+.2f}", f"{r.lowpass_dx_m:+.2f}", f"{r.wavelet_dx_m:+.2f}",
                  f"{r.lowpass_y_m:+.2f}", f"{te.STUDY_STRAIGHT_M['lowpass'].get(key, float('nan')):.2f}",
                  f"{te.STUDY_STRAIGHT_M['wavelet'].get(key, float('nan')):.2f}")
    Console().print(t)


def main() -> None:
    try:
        app()
    except KeyboardInterrupt:
        sys.exit(130)
