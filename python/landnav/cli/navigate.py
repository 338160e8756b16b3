"""``landnav simulate``, ``mechanize``, ``evaluate`` and ``process``: parse, one library call, print."""

import json
from pathlib import Path
from typing import Annotated, Optional

import typer

from landnav.cli.app import app, coupling_override, console, fail, floats, out as stdout, out_folder, progress, spans, table, updates_table
from landnav.errors import InputError
from landnav.units import DEG, G0_M_S2


@app.command()
def simulate(
    out: Annotated[Path, typer.Option(help="output folder: imu.txt, gnss.txt, truth.nav, scenario.json")],
    scenario: Annotated[str, typer.Option(help="static, straight, survey, city or long")] = "city",
    grade: Annotated[str, typer.Option(help="perfect, rga300ca, mems-automotive, tactical or navigation")] = "rga300ca",
    seed: Annotated[int, typer.Option(help="random seed of the sensor and GNSS errors")] = 1,
    imu_rate: Annotated[float, typer.Option(help="IMU rate (Hz)")] = 200.0,
    gnss_rate: Annotated[float, typer.Option(help="GNSS rate (Hz); the IMU rate must be a multiple")] = 1.0,
    gnss_std: Annotated[str, typer.Option(help="GNSS noise std north,east,down (m)")] = "0.5,0.5,1.0",
    lever_arm: Annotated[str, typer.Option(help="GNSS antenna in the body frame forward,right,down (m)")] = "0,0,-1",
    outage: Annotated[Optional[list[str]], typer.Option(help="GNSS outage START:END (s from the start); repeatable")] = None,
    outliers: Annotated[int, typer.Option(help="number of GNSS outliers (jumps of 5-50 m)")] = 0,
    duration: Annotated[Optional[float], typer.Option(help="length of the static or long scenario (s; long: to the nearest 20 min)")] = None,
    start: Annotated[str, typer.Option(help="start position lat,lon (deg),height (m)")] = "45,10,100",
    heading: Annotated[float, typer.Option(help="initial heading (deg from north)")] = 30.0,
    also: Annotated[Optional[str], typer.Option(help="also write the drive as receiver logs: ubx (drive.ubx: NAV-PVT + ESF-MEAS), nmea (gnss.nmea), csv (imu.csv: a logger's IMU table, deg/s and g, axes forward,left,up)")] = None,
    raw_gnss: Annotated[Optional[str], typer.Option(help="also raw GNSS from generated constellations, these systems (GEC: GPS, Galileo, BeiDou): obs.rnx, nav.rnx, raw_truth.csv")] = None,
    scene: Annotated[Optional[list[str]], typer.Option(help="with --raw-gnss: KIND:START:END (s from the start), KIND orchard, city (reflections) or tunnel; repeatable")] = None,
    carrier: Annotated[bool, typer.Option("--carrier", help="with --raw-gnss: the carrier phase too (L1C, L2I), with its loss-of-lock flags")] = False,
) -> None:
    """Simulate a drive: exact IMU increments with a grade's errors, GNSS fixes, and the truth."""
    from landnav import sim

    try:
        with progress() as p:
            task = p.add_task(f"simulating {scenario} ({grade})", total=None)
            res = sim.simulate(scenario, grade, seed, rate_hz=imu_rate, gnss_rate_hz=gnss_rate,
                               gnss_std_ned_m=floats(gnss_std, 3, "--gnss-std"),
                               lever_arm_b_m=floats(lever_arm, 3, "--lever-arm"),
                               outages_s=spans(",".join(outage or []), "--outage") or [], n_outliers=outliers,
                               start=floats(start, 3, "--start"), heading_deg=heading, duration_s=duration,
                               progress=lambda k: p.advance(task, k))
            raw = eph = None
            if raw_gnss is not None:
                from landnav.sim.raw_gnss import scenes_from
                bad = set(raw_gnss) - set("GEC")
                if bad or not raw_gnss:
                    raise InputError(f"--raw-gnss {raw_gnss!r}: letters of G (GPS), E (Galileo), C (BeiDou)")
                p.update(task, description="raw GNSS")
                res, raw, eph = sim.with_raw_gnss(res, raw_gnss, scenes_from(scene), seed, carrier=carrier)
            elif scene or carrier:
                raise InputError(f"--{'scene' if scene else 'carrier'} needs --raw-gnss")
            p.update(task, description="writing files")
            paths = sim.write(res, out) | sim.write_receiver_logs(res, out, also or "")
            if raw is not None:
                paths |= sim.write_raw_gnss(raw, eph, out)
    except (ValueError, InputError) as e:
        fail(e)
    info = res.info
    console.print(f"{info['scenario']}: {info['duration_s']:.0f} s, {info['distance_m']:.0f} m, "
                  f"{len(res.imu)} IMU records, {len(res.gnss)} GNSS fixes -> {out}/")
    for k, v in paths.items():
        console.print(f"  {k}: {v}")


@app.command()
def mechanize(
    imu: Annotated[Path, typer.Option(help="IMU increment file (KF-GINS format)")],
    out: Annotated[Path, typer.Option(help="output folder: mechanized.nav")],
    init_from: Annotated[Optional[Path], typer.Option(help="take the initial state from this nav file (truth) at the IMU start")] = None,
    init: Annotated[Optional[str], typer.Option(help="initial state lat,lon (deg),h (m),vn,ve,vd (m/s),roll,pitch,yaw (deg)")] = None,
    init_time: Annotated[Optional[float], typer.Option(help="time of the initial state (s of week); default: the first IMU record")] = None,
    week: Annotated[Optional[int], typer.Option(help="GNSS week written to the nav file")] = None,
    strict: Annotated[bool, typer.Option(help="make IMU gaps (> 5 intervals) errors instead of warnings")] = False,
    gyro_range: Annotated[float, typer.Option(help="gyro range (deg/s): a larger rate is an error")] = 2000.0,
    accel_range: Annotated[float, typer.Option(help="accelerometer range (g): a larger specific force is an error")] = 50.0,
) -> None:
    """Free-inertial navigation from an initial state (no aiding), as OUT/mechanized.nav."""
    from landnav.io import read_imu, write_nav
    from landnav.processing.mechanize import initial_state_from, mechanize as run

    nav = out_folder(out, "mechanized.nav") / "mechanized.nav"
    try:
        with progress() as p:
            task = p.add_task("reading IMU", total=3)
            data = read_imu(imu, strict=strict)
            data.check_range(gyro_range * DEG, accel_range * G0_M_S2)
            state, truth_week = initial_state_from(data, init_from, floats(init, 9, "--init") if init else None,
                                                   init_time)
            p.update(task, advance=1, description="mechanizing")
            traj = run(data, state, week if week is not None else truth_week)
            p.update(task, advance=1, description="writing")
            write_nav(nav, traj)
            p.update(task, advance=1)
    except InputError as e:
        fail(e)
    console.print(f"{len(traj)} epochs, {traj.time_s[-1] - traj.time_s[0]:.1f} s -> {nav}")


@app.command()
def evaluate(
    nav: Annotated[Path, typer.Option(help="navigation file to assess")],
    truth: Annotated[Optional[Path], typer.Option(help="reference navigation file (.nav)")] = None,
    reference: Annotated[Optional[Path], typer.Option(help="or a u-blox log whose own fused solution is the reference (NAV-PVAT, or NAV/HNR-PVT with NAV/HNR-ATT)")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print the summary as JSON instead of the table")] = False,
    times: Annotated[Optional[str], typer.Option(help="also report the errors at these times (s from the first common epoch), comma-separated")] = None,
) -> None:
    """Horizontal, vertical, velocity and attitude errors (m, m/s, deg) against a reference."""
    from landnav.evaluate import compare, summary
    from landnav.io import read_nav

    try:
        if (truth is None) == (reference is None):
            raise InputError("give one reference: --truth FILE.nav or --reference LOG.ubx")
        if reference is not None:
            from landnav.io.ubx import read_ubx
            ref = read_ubx(reference).reference
            if ref is None:
                raise InputError("no fused solution in the log (NAV-PVAT, or NAV-PVT/HNR-PVT with NAV-ATT/HNR-ATT)",
                                 source=reference)
        else:
            ref = read_nav(truth)
        s = summary(compare(read_nav(nav), ref), floats(times, None, "--times") if times else ())
    except InputError as e:
        fail(e)
    truth = truth or reference
    if as_json:
        stdout.print_json(json.dumps(s))
        return
    keys = ("horizontal_m", "vertical_m", "speed_error_m_s", "roll_deg", "pitch_deg", "yaw_deg")
    stdout.print(table(f"{nav} vs {truth}: {s['epochs']} epochs over {s['span_s']:.1f} s", ("error", "RMS", "max", "final"),
                       [(k, *(f"{s[k][c]:.6g}" for c in ("rms", "max", "final"))) for k in keys]))
    for a, v in s.get("at", {}).items():
        stdout.print(f"at {a} s: horizontal {v['horizontal_m']:.6g} m, vertical {v['vertical_m']:.6g} m, "
                     f"yaw {v['yaw_deg']:.6g} deg")


@app.command()
def process(
    config: Annotated[Optional[Path], typer.Option(help="KF-GINS YAML (taken as it is) or landnav TOML configuration (default with --format: the preset's)")] = None,
    out: Annotated[Optional[Path], typer.Option(help="output folder (default: the configuration's outputpath)")] = None,
    imu: Annotated[Optional[Path], typer.Option(help="IMU file: KF-GINS text, mapped CSV/Parquet, UBX or Gyroview (default: from the configuration)")] = None,
    gnss: Annotated[Optional[Path], typer.Option(help="GNSS file: KF-GINS text, mapped CSV/Parquet, UBX or NMEA; with gnss.coupling = \"tight\" raw GNSS: RINEX observations, a u-blox RXM log or a phone's .nex (default: from the configuration)")] = None,
    odometer: Annotated[Optional[Path], typer.Option(help="odometer file: seconds of week, speed (m/s)")] = None,
    nav: Annotated[Optional[list[Path]], typer.Option(help="RINEX navigation file for raw GNSS (tight coupling; repeat for several)")] = None,
    coupling: Annotated[Optional[str], typer.Option(help="loose or tight (default: gnss.coupling); tight takes raw GNSS (a drive's .nex with --format nsr)")] = None,
    fmt: Annotated[Optional[str], typer.Option("--format", help="a recorded drive's preset: nsr (Android Nav Sensor Recorder folder), comma2k19 (segment folder), wid (WID GNSS.csv)")] = None,
    drive: Annotated[Optional[Path], typer.Option(help="the recorded drive (folder or file) that --format reads")] = None,
    strict: Annotated[bool, typer.Option(help="make IMU gaps (> 5 intervals) errors instead of warnings")] = False,
    export: Annotated[Optional[str], typer.Option(help="also export: geojson,kml,gpx,parquet,csv (default: export.formats)")] = None,
    report: Annotated[bool, typer.Option("--report", help="also write report.html (plots and tables, self-contained)")] = False,
    truth: Annotated[Optional[Path], typer.Option(help="reference nav file for the plots and report's errors")] = None,
    rate: Annotated[Optional[str], typer.Option(help="output rate: imu (every IMU record) or Hz dividing the IMU rate; default output.rate_hz or the 5 Hz covariance epochs")] = None,
    at: Annotated[Optional[Path], typer.Option(help="event times file (s of week, one a line): events.nav with the smoothed pose and std at each")] = None,
) -> None:
    """GNSS/INS processing: forward filter and RTS smoother. Writes forward.nav, smoothed.nav,
    imu_err.txt and std.txt (and their smoothed_ twins), updates.csv and summary.json; with
    --export the map formats, with --report the plots and report.html. With
    processing.mechanization = "thesis" the 2004 study's pipeline instead (the same files; no std)."""
    from landnav.gpstime import leap_seconds
    from landnav.processing.pipeline import load, run

    try:
        with progress() as p:
            task = p.add_task("reading", total=4)
            cfg, inputs = load(config, imu, gnss, odometer, strict, drive=drive, fmt=fmt, nav=nav,
                               overrides=coupling_override(coupling))
            out_dir = out or cfg.path("output")
            if out_dir is None:
                raise InputError("no output folder: give --out or outputpath in the configuration", source=config)
            p.update(task, advance=1, description="filtering and smoothing")
            want = rate if rate is not None else (cfg.get("output", "rate_hz") or None)
            def told(stage: str, done: float | None) -> None:
                p.update(task, description=stage if done is None else f"{stage} {100 * done:.0f} %")
            sol = run(inputs, cfg, nominal=bool(want or at), scratch_dir=Path(out_dir), progress=told)
            p.update(task, advance=1, description="writing")
            # the writers imported once the work has begun (the run reaches its reading first), the
            # exports (and pandas, 0.4-0.6 s) only when asked for
            from landnav.output.events import read_events, write_events
            from landnav.output.results import write_run
            from landnav.processing.poses import output_times
            times = output_times(sol, inputs.imu.time_s, want) if want else None
            write_run(sol, out_dir, times=times, states_at_times=bool(cfg.get("output", "states_at_rate")))
            if at is not None:
                counts = write_events(sol, read_events(at), Path(out_dir) / "events.nav")
                if counts["outside"]:
                    console.print(f"[yellow]warning:[/] {counts['outside']} of {counts['events']} events lie outside the "
                                  "processed span (kind \"outside\" in events.nav)", highlight=False)
            p.update(task, advance=1, description="exports and report")
            formats = export if export is not None else cfg.get("export", "formats")
            want_report = report or cfg.get("export", "report")
            if formats or want_report:
                from landnav.output.export import export_and_report
                export_and_report(out_dir, formats, cfg.get("export", "solution"), want_report, truth,
                                  leap_seconds(cfg.get("time", "leap_seconds"), inputs.week))
            p.update(task, advance=1)
    except InputError as e:
        fail(e)
    s = sol.summary()
    head = f"{s['span_s']:.1f} s processed, {s['epochs']} epochs at {s['output_rate_hz']:.2f} Hz"
    if len(sol.updates):
        stdout.print(updates_table(s, head))
    else:
        stdout.print(f"{head}; no updates (the study's mechanization uses no fixes and has no std)")
    k = s["solution_kinds"]
    console.print(f"solution: {100 * k['gnss']:.1f} % GNSS-aided, {100 * k['constrained']:.1f} % constrained only, "
                  f"{100 * k['free']:.1f} % free-inertial")
    console.print(f"results in {out_dir}/")
