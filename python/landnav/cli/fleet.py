"""``landnav outage``, ``score``, ``batch``, ``study`` and ``demo``: runs of one or many drives."""

from pathlib import Path
from typing import Annotated, Optional

import typer

from landnav.cli.app import app, coupling_override, choice, console, fail, floats, out as stdout, progress, spans, table
from landnav.errors import InputError


@app.command()
def outage(
    out: Annotated[Path, typer.Option(help="output folder: the run with the outages as landnav process writes it, outages.csv, outage_growth.csv/png")],
    config: Annotated[Optional[Path], typer.Option(help="KF-GINS YAML or landnav TOML configuration (default with --format: the preset's)")] = None,
    imu: Annotated[Optional[Path], typer.Option(help="IMU file, any supported format (default: from the configuration)")] = None,
    gnss: Annotated[Optional[Path], typer.Option(help="GNSS file, any supported format (default: from the configuration)")] = None,
    odometer: Annotated[Optional[Path], typer.Option(help="odometer file: seconds of week, speed (m/s)")] = None,
    fmt: Annotated[Optional[str], typer.Option("--format", help="a recorded drive's preset: nsr (Android Nav Sensor Recorder folder), comma2k19 (segment folder), wid (WID GNSS.csv)")] = None,
    drive: Annotated[Optional[Path], typer.Option(help="the recorded drive (folder or file) that --format reads")] = None,
    outages: Annotated[Optional[str], typer.Option(help="outage windows START:END,... (s from the start of the IMU data)")] = None,
    every: Annotated[Optional[float], typer.Option(help="one outage every this many seconds (s)")] = None,
    length: Annotated[Optional[float], typer.Option(help="length of each outage (s), with --every")] = None,
    truth: Annotated[Optional[Path], typer.Option(help="reference nav file; default: the smoothed full-GNSS solution")] = None,
) -> None:
    """GNSS-outage study: withhold the fixes in windows, process forward and smoothed, and report
    the horizontal error (m) of each pass in each outage and its growth with time."""
    from landnav.fleet.outage import study, windows_for, write_study
    from landnav.io import read_nav
    from landnav.processing.pipeline import load

    try:
        cfg, inputs = load(config, imu, gnss, odometer, drive=drive, fmt=fmt)
        wins = windows_for(inputs, spans(outages, "--outages") if outages is not None else None, every, length)
        ref = read_nav(truth) if truth else None
        with progress() as p:
            task = p.add_task(f"{len(wins)} outages: processing", total=None)
            res = study(inputs, cfg, wins, ref, progress=lambda stage, _f: p.update(task, description=stage))
        write_study(res, out)
    except InputError as e:
        fail(e)
    t0 = float(inputs.imu.time_s[0])
    stdout.print(table(f"GNSS outages against the {res.reference_kind}: horizontal error (m)",
                       ("outage", "start (s)", "length (s)", "forward max", "forward RMS", "smoothed max", "smoothed RMS"),
                       [(str(r.outage), f"{r.start_s - t0:.0f}", f"{r.length_s:.0f}", f"{r.forward_max_m:.2f}",
                         f"{r.forward_rms_m:.2f}", f"{r.smoothed_max_m:.2f}", f"{r.smoothed_rms_m:.2f}")
                        for r in res.table.itertuples()]))


@app.command()
def score(
    out: Annotated[Path, typer.Option(help="output folder: the run without the withheld fixes as landnav process writes it, scores.csv")],
    config: Annotated[Optional[Path], typer.Option(help="KF-GINS YAML or landnav TOML configuration (default with --format: the preset's)")] = None,
    withhold: Annotated[str, typer.Option(help="LENGTH:FIRST:EVERY (s): windows of LENGTH, the first FIRST after the vehicle first moves, one every EVERY")] = "20:20:50",
    imu: Annotated[Optional[Path], typer.Option(help="IMU file, any supported format (default: from the configuration)")] = None,
    gnss: Annotated[Optional[Path], typer.Option(help="GNSS file, any supported format (default: from the configuration)")] = None,
    odometer: Annotated[Optional[Path], typer.Option(help="odometer file: seconds of week, speed (m/s)")] = None,
    fmt: Annotated[Optional[str], typer.Option("--format", help="a recorded drive's preset: nsr (Android Nav Sensor Recorder folder), comma2k19 (segment folder), wid (WID GNSS.csv)")] = None,
    drive: Annotated[Optional[Path], typer.Option(help="the recorded drive (folder or file) that --format reads")] = None,
    coupling: Annotated[Optional[str], typer.Option(help="loose or tight (default: gnss.coupling); tight takes raw GNSS (a drive's .nex with --format nsr)")] = None,
    keep_satellites: Annotated[int, typer.Option(min=0, help="tight coupling: in the windows keep each epoch's N highest satellites (the rest withheld too)")] = 0,
    nav: Annotated[Optional[list[Path]], typer.Option(help="RINEX navigation file for raw GNSS (tight coupling; repeat for several)")] = None,
) -> None:
    """Withholding score on a drive without truth: withhold the GNSS fixes in windows and report
    the largest horizontal distance (m) of each pass from the withheld fixes per window, beside
    linear interpolation across the window (the floor an INS must beat). Tightly coupled
    (gnss.coupling = "tight"), the windows withhold the satellites as well, all but
    --keep-satellites of them."""
    from landnav.fleet.score import score as run_score, write_score
    from landnav.processing.pipeline import load

    try:
        cfg, inputs = load(config, imu, gnss, odometer, drive=drive, fmt=fmt, nav=nav,
                           overrides=coupling_override(coupling))
        with progress() as p:
            task = p.add_task("withholding and processing", total=None)
            res = run_score(inputs, cfg, withhold, progress=lambda stage, _f: p.update(task, description=stage),
                            keep_satellites=keep_satellites)
        write_score(res, out)
    except InputError as e:
        fail(e)
    s = res.summary()
    rows = [(str(r.window), f"{r.start_s:.1f}", str(r.fixes), f"{r.forward_max_m:.2f}", f"{r.smoothed_max_m:.2f}",
             f"{r.interpolation_max_m:.2f}") for r in res.table.itertuples()]
    rows.append(("mean", "", str(s["withheld_fixes"]), f"{s['forward_mean_of_max_m']:.2f}",
                 f"{s['smoothed_mean_of_max_m']:.2f}", f"{s['interpolation_mean_of_max_m']:.2f}"))
    stdout.print(table(f"withheld {withhold}: max horizontal error at the withheld fixes (m)",
                       ("window", "start (s of week)", "fixes", "forward", "smoothed", "interpolation"), rows))
    c = s["consistency"]
    stdout.print(table("consistency at the withheld fixes: z = error / sqrt(std_solution^2 + std_fix^2), north and "
                       "east (honest: RMS near 1; 68 / 95 / 99.7 % within 1 / 2 / 3)",
                       ("pass", "z values", "RMS(z)", "honest 95 % band", "within 1", "within 2", "within 3"),
                       [(k, str(v["z_samples"]), f"{v['rms_z']:.2f}",
                         "{:.2f}-{:.2f}".format(*v["rms_z_band_95"]),
                         *(f"{100 * v[f'z_within_{j}']:.0f} %" for j in (1, 2, 3))) for k, v in c.items()]))
    console.print(f"results in {out}/")


@app.command()
def demo(
    out: Annotated[Path, typer.Option(help="output folder")] = Path("landnav-demo"),
    simulated: Annotated[bool, typer.Option("--simulated", help="the simulated city drive with a known truth instead of the bundled phone drive")] = False,
    scenario: Annotated[str, typer.Option(help="with --simulated: static, straight, survey, city or long")] = "city",
    seed: Annotated[int, typer.Option(help="with --simulated: random seed")] = 1,
) -> None:
    """The main job on a drive that ships with landnav: a real 100 s drive of an Android phone in
    a car (its mounting and the fixes' lag estimated), processed forward and smoothed, scored by
    withholding its own fixes; writes the nav files, scores/, the map files and report.html. With
    --simulated: a simulated city drive with a MEMS IMU and two 30 s outages, evaluated against
    its truth (errors.png, outage_growth.png, outages.csv)."""
    from landnav.sim import SCENARIOS
    choice(scenario, SCENARIOS, "--scenario")
    try:
        with progress() as p:
            task = p.add_task("demo", total=5 if simulated else 4)
            def step(d: str) -> None:
                p.update(task, advance=1, description=d)
            if simulated:
                from landnav.demo import run_demo
                res = run_demo(out, scenario, seed, step=step)
            else:
                from landnav.demo_drive import run_drive_demo
                res = run_drive_demo(out, step=step)
    except (InputError, ValueError) as e:
        fail(e)
    stdout.print(table(res.title, res.header, res.rows))
    if simulated:
        console.print(f"results in {out}/: forward.nav, smoothed.nav, summary.md, errors.png, outages.csv, "
                      "outage_growth.png, track.geojson/.kml/.gpx/.parquet/.csv; the simulated input in data/")
    else:
        console.print(f"results in {out}/: forward.nav, smoothed.nav, summary.json, summary.md, scores/, "
                      "track.geojson/.kml/.gpx/.parquet/.csv")
    console.print(f"open {(out / 'report.html').resolve()} in a browser to see the drive")


WORKERS_HELP = "worker processes of the local cluster; default: one a core this process may use, at most one per 2 GiB of memory"
PIN_HELP = "hold each local worker to cores of its own (Linux); off by default: pinned workers were no faster than the kernel's placement and cannot leave a core other work keeps busy"


@app.command()
def batch(
    manifest: Annotated[Path, typer.Argument(help="TOML or CSV list of drives: imu, gnss, config (KF-GINS text) or drive, format (a recorded drive, as process --format reads it); optional odometer, truth, overrides")],
    out: Annotated[Path, typer.Option(help="output folder: <drive>/ as landnav process writes it, summary.parquet")],
    scheduler: Annotated[Optional[str], typer.Option(help="Dask scheduler address, e.g. tcp://host:8786; default: a local cluster")] = None,
    workers: Annotated[Optional[int], typer.Option(help=WORKERS_HELP)] = None,
    threads: Annotated[int, typer.Option(help="threads per worker of the local cluster")] = 1,
    force: Annotated[bool, typer.Option(help="redo drives already done")] = False,
    pin: Annotated[bool, typer.Option(help=PIN_HELP)] = False,
    listed_order: Annotated[bool, typer.Option(help="start the drives in the manifest's order; default: the largest "
                                               "input files first, so that a long drive does not start last")] = False,
) -> None:
    """Process many drives on Dask, one task per drive; failing drives are recorded, done drives skipped."""
    from landnav.fleet.batch import dask_client, run_batch
    from landnav.fleet.manifest import check_overrides, read_manifest

    try:
        drives = read_manifest(manifest)
        check_overrides(drives, str(manifest))
        with dask_client(scheduler, workers, threads, pin=pin) as client, progress() as p:
            task = p.add_task(f"{len(drives)} drives", total=len(drives))
            done = run_batch(drives, out, client, force, on_end=lambda name: p.advance(task), listed_order=listed_order)
    except InputError as e:
        fail(e)
    records = done.to_dict("records")
    rows = [(r["drive"], r["status"], f"{r.get('span_s', float('nan')):.0f}", str(r.get("updates_used", "")),
             str(r.get("updates_rejected", "")), str(r.get("warnings", "")), f"{r.get('wall_s', float('nan')):.2f}",
             str(r.get("error", ""))[:60]) for r in records]
    stdout.print(table(f"batch: {len(done)} drives -> {out}/summary.parquet",
                       ("drive", "status", "span (s)", "updates used", "rejected", "warnings", "wall (s)", "error"),
                       rows, "left"))
    failed = sum(r[1] == "failed" for r in rows)
    if failed:
        console.print(f"[yellow]{failed} drive(s) failed; see summary.parquet[/]")
    # a drive skipped as done by a landnav without the column has NaN: not known to have any
    warned = sum(r.get("warnings", 0) > 0 for r in records)
    if warned:
        console.print(f"[yellow]{warned} drive(s) with recoverable damage in their input, counted and repaired or "
                      "left out as landnav process does; the messages are in summary.parquet (warning_text)[/]")


@app.command()
def study(
    out: Annotated[Path, typer.Option(help="output folder: study.parquet, study_summary.parquet/csv, study.png")],
    grades: Annotated[str, typer.Option(help="IMU grades, comma-separated")] = "rga300ca,mems-automotive,tactical",
    outage_lengths: Annotated[str, typer.Option(help="outage lengths (s), comma-separated")] = "10,30,60,120",
    seeds: Annotated[int, typer.Option(help="seeds per grade (simulated drives)")] = 100,
    scenario: Annotated[str, typer.Option(help="static, straight, survey, city or long")] = "city",
    scheduler: Annotated[Optional[str], typer.Option(help="Dask scheduler address; default: a local cluster")] = None,
    workers: Annotated[Optional[int], typer.Option(help=WORKERS_HELP)] = None,
    pin: Annotated[bool, typer.Option(help=PIN_HELP)] = False,
) -> None:
    """Monte-Carlo outage study: distribution of the maximum horizontal error per outage (m),
    median, 68 % and 95 %, per grade and outage length (one outage every 300 s of each drive)."""
    from landnav.fleet.batch import dask_client
    from landnav.plotting.analysis import plot_study
    from landnav.fleet.study import check_study, run_study

    try:
        gl = [g.strip() for g in grades.split(",") if g.strip()]
        lengths = floats(outage_lengths, None, "--outage-lengths")
        check_study(gl, lengths, seeds, scenario)     # before a cluster starts
        with dask_client(scheduler, workers, pin=pin) as client, progress() as p:
            task = p.add_task(f"{len(gl) * seeds} simulated drives", total=len(gl) * seeds)
            summ = run_study(gl, lengths, seeds, scenario, out, client, on_done=lambda: p.advance(task))
        plot_study(summ, out / "study.png")
    except InputError as e:
        fail(e)
    stdout.print(table(f"maximum horizontal error per outage (m), {seeds} seeds, '{scenario}' drives",
                       ("grade", "length (s)", "pass", "outages", "median", "68 %", "95 %"),
                       [(r["grade"], f"{r['length_s']:g}", r["pass"], str(r["outages"]), f"{r['median_m']:.2f}",
                         f"{r['p68_m']:.2f}", f"{r['p95_m']:.2f}") for r in summ.to_dict("records")]))
