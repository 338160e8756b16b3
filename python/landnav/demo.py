"""``landnav demo``: the main job on an embedded drive. A simulated 20-minute city drive with a
MEMS IMU (mems-automotive) and 1 Hz GNSS with two 30 s outages is processed forward and
smoothed, evaluated against the truth, and written out with the outage table, the plots, the
map formats (GeoJSON, KML, GPX, Parquet, CSV) and the self-contained report.html."""

from __future__ import annotations

import json
from pathlib import Path

from collections.abc import Callable
from dataclasses import dataclass

from landnav import sim
from landnav.evaluate import compare, outage_errors, summary
from landnav.output.export import FORMATS, export
from landnav.output.report import write_report
from landnav.output.results import read_results, write_run
from landnav.plotting.analysis import plot_outage_growth, plot_solution_errors
from landnav.processing.pipeline import load, run

DEMO_GRADE = "mems-automotive"
DEMO_OUTAGES_S = ((400.0, 430.0), (800.0, 830.0))   # from the start of the drive
DEMO_LEVER_M = (0.0, 0.0, -1.0)


def demo_config_text(grade: sim.Grade, week: int | None = None) -> str:
    """A landnav TOML configuration for a simulated grade from its datasheet figures (what a
    user would write after characterising the unit)."""
    return f"""# landnav configuration written by `landnav demo` for the simulated {grade.name} IMU
[input]
imu = "data/imu.txt"
gnss = "data/gnss.txt"
imu_rate_hz = 200
{"" if week is None else f"gps_week = {week}"}

[init]
mode = "auto"            # roll/pitch from the first standstill, heading from the GNSS course

[imu_noise]
arw_deg_sqrt_h = {grade.arw_dpsh}
vrw_m_s_sqrt_h = {grade.vrw_mpsph}
gyro_bias_std_deg_h = {grade.gyro_bias_dph}
accel_bias_std_mgal = {grade.accel_bias_mg * 980.665:.3f}
gyro_scale_std_ppm = {grade.gyro_scale_ppm}
accel_scale_std_ppm = {grade.accel_scale_ppm}
corr_time_h = 1.0

[gnss]
lever_arm_frd_m = [{DEMO_LEVER_M[0]}, {DEMO_LEVER_M[1]}, {DEMO_LEVER_M[2]}]

[vehicle]
mounting_rpy_deg = [0.0, 0.0, 0.0]   # the simulated unit sits square in the vehicle (not given: estimated)

[nhc]
enabled = true
std_m_s = 0.1

[zupt]
enabled = true
"""


@dataclass
class DemoResult:
    title: str
    header: list[str]
    rows: list[list[str]]      # the accuracy table's cells, per pass
    markdown: str              # summary.md: the accuracy and outage tables


def run_demo(out: Path, scenario: str = "city", seed: int = 1, step: Callable[[str], None] | None = None) -> DemoResult:
    """Simulate, write the input files and the configuration, process them as ``landnav
    process`` would, evaluate against the truth, and write results, plots, map files and
    report.html into ``out``. ``step(description)`` is called as each stage starts."""
    step = step or (lambda _d: None)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    grade = sim.GRADES[DEMO_GRADE]
    step(f"simulating the {scenario} drive ({DEMO_GRADE})")
    s = sim.simulate(scenario, grade, seed, gnss_std_ned_m=(0.5, 0.5, 1.0), lever_arm_b_m=DEMO_LEVER_M,
                     outages_s=[w for w in DEMO_OUTAGES_S if w[1] < sim.scenario_span_s(scenario)])
    sim.write(s, out / "data")
    (out / "config.toml").write_text(demo_config_text(grade, s.info["week"]))
    step("filtering and smoothing")
    # from the files, as `landnav process --config config.toml` would: the same trajectory
    cfg, inputs = load(out / "config.toml")
    sol = run(inputs, cfg)
    step("writing results")
    t0 = s.truth.time_s[0]
    windows = [(t0 + a, t0 + b) for a, b in s.info["outages_s"]]
    errs = {"forward": compare(sol.forward, s.truth), "smoothed": compare(sol.smoothed, s.truth)}
    acc = {k: summary(e) for k, e in errs.items()}
    write_run(sol, out, {"accuracy_vs_truth": acc, "scenario": s.info["scenario"], "grade": DEMO_GRADE})
    step("plots")
    plot_solution_errors(errs, {"forward": sol.forward_std, "smoothed": sol.smoothed_std}, windows,
                         out / "errors.png", f"GNSS/INS, simulated '{scenario}' drive, {DEMO_GRADE} IMU", t_ref=t0)
    header = ["pass", "horizontal RMS (m)", "horizontal max (m)", "vertical RMS (m)", "yaw RMS (deg)"]
    rows = [[k, f"{a['horizontal_m']['rms']:.3f}", f"{a['horizontal_m']['max']:.3f}", f"{a['vertical_m']['rms']:.3f}",
             f"{a['yaw_deg']['rms']:.4f}"] for k, a in acc.items()]
    lines = ["| " + " | ".join(header) + " |", "|---|---|---|---|---|"] + ["| " + " | ".join(r) + " |" for r in rows]
    if windows:
        otab, curve = outage_errors(sol, s.truth, windows)
        otab.to_csv(out / "outages.csv", index=False, float_format="%.4f")
        plot_outage_growth(curve, out / "outage_growth.png")
        lines += ["", "| outage | start (s) | length (s) | forward max (m) | smoothed max (m) |", "|---|---|---|---|---|"]
        for r in otab.itertuples():
            lines.append(f"| {r.outage} | {r.start_s - t0:.0f} | {r.length_s:.0f} | {r.forward_max_m:.2f} | "
                         f"{r.smoothed_max_m:.2f} |")
    markdown = "\n".join(lines) + "\n"
    (out / "summary.md").write_text(markdown)
    (out / "accuracy.json").write_text(json.dumps(acc, indent=1) + "\n")
    step("map formats and report")
    res = read_results(out)
    export(res, out, FORMATS)
    write_report(res, out / "report.html", truth_path=out / "data" / "truth.nav")
    title = (f"Error against the truth: '{scenario}' drive, {DEMO_GRADE}, 1 Hz GNSS (0.5 m), "
             f"{len(windows)} outages of 30 s")
    return DemoResult(title, header, rows, markdown)
