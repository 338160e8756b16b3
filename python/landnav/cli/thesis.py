"""``landnav thesis ...``: the 2004 study's experiments on Gyroview logs."""

from pathlib import Path
from typing import Annotated, Optional

import typer

from landnav.cli.app import choice, console, fail, floats, out as stdout, out_folder, spans as parse_spans, thesis_app
from landnav.errors import InputError
from landnav.cli.app import table as make_table


@thesis_app.command("static-drift")
def thesis_static_drift(
    log: Annotated[Path, typer.Argument(help="Gyroview log of the unit at rest")],
    durations: Annotated[str, typer.Option(help="run lengths (s), comma-separated")] = "10,30,50,70,100",
    start: Annotated[Optional[float], typer.Option(help="where the runs start: s from the start of the log; default 0")] = None,
    out: Annotated[Optional[Path], typer.Option(help="output folder for the table (CSV) and its figure (PNG)")] = None,
) -> None:
    """Thesis-mode position drift (m) after each duration, per denoiser, beside the study's Table 3."""
    from landnav.io.gyroview import read_gyroview
    from landnav.processing.preprocess import LOWPASS_CUTOFF_HZ
    from landnav.thesis import experiments as te
    from landnav.thesis.plots import plot_static_drift

    try:
        g = read_gyroview(log)
        t0 = float(g.time_s[0])        # options count from the start of the IMU data, as --outages does
        table = te.static_drift(g, [float(d) for d in floats(durations, None, "--durations")],
                                None if start is None else t0 + start)
    except InputError as e:
        fail(e)
    if out:
        out = out_folder(out, "static_drift.csv and .png") / "static_drift.csv"
        table.to_csv(out, index=False, float_format="%.4f")
        plot_static_drift(table, out.with_suffix(".png"), f"Static drift of {log.name}, thesis mode")
    def cell(r, name: str) -> str:
        first = f"{getattr(r, name + '_m'):.3f}"
        if r.pieces < 2:
            return first
        return f"{first} (mean of {r.pieces}: {getattr(r, name + '_mean_m'):.3f} +- {getattr(r, name + '_se_m'):.3f})"

    stdout.print(make_table(f"static drift of {log.name} (m), the first run and, where the log holds more, the mean of "
                            f"all runs +- its standard error; low-pass: Butterworth {LOWPASS_CUTOFF_HZ:g} Hz, zero-phase",
                            ("duration (s)", "none", "low-pass", "study low-pass", "wavelet", "study wavelet"),
                            [(f"{r.duration_s:g}", cell(r, "none"), cell(r, "lowpass"), f"{r.study_lowpass_m:.3f}",
                              cell(r, "wavelet"), f"{r.study_wavelet_m:.3f}") for r in table.itertuples()]))


@thesis_app.command("turntable")
def thesis_turntable(
    log: Annotated[Path, typer.Argument(help="Gyroview log of yaw rotations between standstills")],
    angles: Annotated[str, typer.Option(help="the rotations' true angles (deg), comma-separated, in order")] = "15,30,45,60,75,90",
    spans: Annotated[Optional[str], typer.Option(help="the rotations as START:END,... (s from the start of the log); default found between standstills")] = None,
    out: Annotated[Optional[Path], typer.Option(help="output folder for the table (CSV) and its figure (PNG)")] = None,
) -> None:
    """Measured angle per rotation (deg) beside the study's Table 6, and the yaw-rate scale factor and bias."""
    from landnav.thesis import experiments as te
    from landnav.io.gyroview import read_gyroview
    from landnav.thesis.plots import plot_turntable

    try:
        g = read_gyroview(log)
        table, fit = te.turntable(g, floats(angles, None, "--angles"), _from_start(parse_spans(spans, "--spans"), g))
    except InputError as e:
        fail(e)
    if out:
        out = out_folder(out, "turntable.csv and .png") / "turntable.csv"
        table.to_csv(out, index=False, float_format="%.4f")
        plot_turntable(table, out.with_suffix(".png"), f"Turntable {log.name}")
    stdout.print(make_table(f"turntable {log.name}: measured angle per rotation (deg)",
                            ("angle (deg)", "measured", "error", "study measured"),
                            [(f"{r.angle_deg:g}", f"{r.measured_deg:.3f}", f"{r.error_deg:+.3f}", f"{r.study_measured_deg:.3f}")
                             for r in table.itertuples()]))
    stdout.print(f"scale factor {fit['scale_factor'] * 100:.3f} +- {fit['scale_factor_se'] * 100:.3f} %, "
                 f"bias {fit['bias_deg_s']:.4f} +- {fit['bias_se_deg_s']:.4f} deg/s (1 sigma; the Earth's rate about "
                 f"the vertical is in the bias), correlation {fit['correlation']:+.2f}; from {fit['rest_s']:.0f} s of "
                 f"rests and a rate noise of {fit['arw_deg_sqrt_h']:.2f} deg/sqrt(h)")
    for w in fit["warnings"]:
        console.print(f"[yellow]warning:[/] {w}", highlight=False)


@thesis_app.command("simulate")
def thesis_simulate(
    out: Annotated[Path, typer.Option(help="output folder: gyroview.txt (and for the survey dgps.txt, truth.nav)")],
    experiment: Annotated[str, typer.Option(help="static (110 s at rest, 100 Hz), turntable (15..90 deg) or survey (straight runs, 132 Hz)")] = "survey",
    seed: Annotated[int, typer.Option(help="random seed of the sensor and DGPS errors")] = 1,
    scale: Annotated[float, typer.Option(help="turntable: yaw-rate scale-factor error added (ratio)")] = 0.02,
    bias: Annotated[float, typer.Option(help="turntable: yaw-rate bias added (deg/s)")] = 0.05,
    grade: Annotated[str, typer.Option(help="sensor grade: rga300ca-typical (fitted to the study's static test) or rga300ca (datasheet maxima)")] = "rga300ca-typical",
) -> None:
    """Simulated RGA300CA Gyroview logs for the study's experiments: gyroview.txt, and for the
    survey dgps.txt (1 Hz, 0.5 m noise), truth.nav and the unit mounted 0.5/-0.5/3 deg
    (roll/pitch/yaw) on the car."""
    from landnav.sim import GRADES
    from landnav.thesis.logs import write_experiment

    choice(grade, GRADES, "--grade")
    try:
        write_experiment(out, experiment, seed, scale, bias, grade)
    except InputError as e:
        fail(e)
    console.print(f"{experiment} (seed {seed}) -> {out}/")


@thesis_app.command("straight")
def thesis_straight(
    imu: Annotated[Path, typer.Option(help="Gyroview log of the survey (one time base with the DGPS)")],
    gnss: Annotated[Path, typer.Option(help="DGPS: NMEA (.nmea), Trimble CSV (.csv) or KF-GINS gnss.txt")],
    out: Annotated[Optional[Path], typer.Option(help="output folder for the table (CSV) and its figure (PNG)")] = None,
    speed_min: Annotated[float, typer.Option(help="DGPS speed (m/s) above which the vehicle is on a run")] = 1.5,
    runs: Annotated[Optional[str], typer.Option(help="the runs as START:END,... (s from the start of the log); default found from the DGPS speed")] = None,
    full: Annotated[bool, typer.Option(help="also run the log through full mode (the GNSS/INS filter on the reduced sensor set)")] = False,
    config: Annotated[Optional[Path], typer.Option(help="TOML configuration: full mode's, and the DGPS noise model's (drive.gnss_uere_m); default the RGA300CA datasheet noise")] = None,
    truth: Annotated[Optional[Path], typer.Option(help="reference trajectory (.nav) for the errors instead of the DGPS distances")] = None,
) -> None:
    """Per straight run: DGPS distance with its standard error, thesis-mode along-track error (DGPS minus INS, m) and
    lateral drift (m) per denoiser, beside the study's Table 8; with --full, full mode's errors
    DGPS-aided and with no DGPS from each run's start on."""
    from landnav.thesis import experiments as te
    from landnav.io import read_nav
    from landnav.io.dgps import read_dgps
    from landnav.io.gyroview import read_gyroview
    from landnav.thesis.plots import plot_straight

    try:
        from landnav.config import config_for_grade, load as load_config
        from landnav.processing.gnss_noise import completed
        from landnav.sim import GRADES
        cfg = load_config(config) if config else config_for_grade(GRADES["rga300ca"])
        fixes = completed(read_dgps(gnss), cfg, {})     # the stds as a run completes them
        log = read_gyroview(imu)
        run_spans = _from_start(parse_spans(runs, "--runs"), log)
        if full:
            table = te.full_mode_comparison(log, fixes, cfg, read_nav(truth) if truth else None, run_spans)
        else:
            table = te.straight_runs(log, fixes, speed_min, runs=run_spans, cfg=cfg)
    except InputError as e:
        fail(e)
    if out:
        out = out_folder(out, "straight_runs.csv and .png") / "straight_runs.csv"
        table.to_csv(out, index=False, float_format="%.4f")
        plot_straight(table, out.with_suffix(".png"), f"Straight runs of {imu.name}: along-track error")
    if full:
        ref = table.attrs["reference"]
        rows = [(str(r.run), f"{r.reference_m:.2f}", f"{r.thesis_lowpass_m:+.2f}", f"{r.thesis_wavelet_m:+.2f}",
                 f"{r.full_dgps_m:+.3f}", f"{r.full_free_m:+.2f}", *_study(te, r.reference_m)) for r in table.itertuples()]
        stdout.print(make_table(f"straight runs of {imu.name}: along-track error, {ref} minus measured (m)",
                                ("run", f"{ref} (m)", "thesis low-pass", "thesis wavelet", "full, DGPS", "full, no DGPS",
                                 "study low-pass", "study wavelet"), rows))
        return
    rows = [(str(r.run), f"{r.gps_distance_m:.2f} ± {r.gps_distance_se_m:.2f}", f"{r.none_dx_m:+.2f}", f"{r.lowpass_dx_m:+.2f}", f"{r.wavelet_dx_m:+.2f}",
             f"{r.lowpass_y_m:+.2f}", *_study(te, r.gps_distance_m)) for r in table.itertuples()]
    stdout.print(make_table(f"straight runs of {imu.name}: along-track error, DGPS minus INS (m); Table 8 prints unsigned means",
                            ("run", "DGPS (m) ± se", "none", "low-pass", "wavelet", "lateral, low-pass (m)", "study low-pass",
                             "study wavelet"), rows))


def _study(te, distance_m: float) -> tuple[str, str]:
    """The study's mean errors (low-pass, wavelet) for a run of this length (to 10 m)."""
    key = int(round(distance_m / 10.0) * 10)
    return tuple(f"{te.STUDY_STRAIGHT_M[k].get(key, float('nan')):.2f}" for k in ("lowpass", "wavelet"))  # type: ignore[return-value]


def _from_start(spans: list[tuple[float, float]] | None, log) -> list[tuple[float, float]] | None:
    """Spans given in seconds from the log's first sample as times of the log (the one time base
    of every span option: seconds from the start of the IMU data)."""
    if spans is None:
        return None
    t0 = float(log.time_s[0])
    return [(t0 + a, t0 + b) for a, b in spans]
