"""``landnav demo``: the main job on an embedded drive. A simulated 20-minute city drive with a
MEMS IMU (mems-automotive) and 1 Hz GNSS with two 30 s outages is processed forward and
smoothed, evaluated against the truth, and written out with the outage table, the plots, the
map formats (GeoJSON, KML, GPX, Parquet, CSV) and the self-contained report.html."""

from __future__ import annotations

import json
from pathlib import Path

from rich.table import Table

from landnav import config as cfgmod
from landnav import sim
from landnav.evaluate import compare, summary
from landnav.processing.integrate import process
from landnav.fleet.outage import outage_errors
from landnav.plotting.analysis import plot_outage_growth, plot_solution_errors
from landnav.output.results import write_solution

DEMO_GRADE = "mems-automotive"
DEMO_OUTAGES_S = ((400.0, 430.0), (800.0, 830.0))   # from the start of the drive
DEMO_LEVER_M = (0.0, 0.0, -1.0)


def demo_config_text(grade: sim.Grade) -> str:
    """A landnav TOML configuration matched to a simulated grade (what a user would write
    after characterising the unit)."""
    return f"""# landnav configuration written by `landnav demo` for the simulated {grade.name} IMU
[input]
imu = "data/imu.txt"
gnss = "data/gnss.txt"
imu_rate_hz = 200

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

[nhc]
enabled = true
std_m_s = 0.1

[zupt]
enabled = true
"""


def run_demo(out: Path, scenario: str, seed: int, progress) -> Table:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    grade = sim.GRADES[DEMO_GRADE]
    with progress() as p:
        task = p.add_task(f"simulating the {scenario} drive ({DEMO_GRADE})", total=5)
        s = sim.simulate(scenario, grade, seed, gnss_std_ned_m=(0.5, 0.5, 1.0), lever_arm_b_m=DEMO_LEVER_M,
                         outages_s=[w for w in DEMO_OUTAGES_S if w[1] < sim.Profile(
                             sim.SCENARIOS[scenario](), 0.005).total_s])
        sim.write(s, out / "data")
        (out / "config.toml").write_text(demo_config_text(grade))
        p.update(task, advance=1, description="filtering and smoothing")
        cfg = cfgmod.load(out / "config.toml")
        sol = process(s.imu, s.gnss, cfg, week=s.info["week"])
        p.update(task, advance=1, description="writing results")
        t0 = s.truth.time_s[0]
        windows = [(t0 + a, t0 + b) for a, b in s.info["outages_s"]]
        errs = {"forward": compare(sol.forward, s.truth), "smoothed": compare(sol.smoothed, s.truth)}
        acc = {k: summary(e) for k, e in errs.items()}
        write_solution(sol, out, {"accuracy_vs_truth": acc, "scenario": s.info["scenario"], "grade": DEMO_GRADE,
                                  "configuration": str(out / "config.toml"), "imu": s.imu.source, "gnss": s.gnss.source,
                                  "gps_week": s.info["week"], "imu_records": len(s.imu), "gnss_fixes": len(s.gnss),
                                  "imu_rate_hz": s.info["imu_rate_hz"], "configuration_values": cfg.values})
        p.update(task, advance=1, description="plots")
        plot_solution_errors(errs, {"forward": sol.forward_std, "smoothed": sol.smoothed_std}, windows,
                             out / "errors.png", f"GNSS/INS, simulated '{scenario}' drive, {DEMO_GRADE} IMU", t_ref=t0)
        lines = ["| pass | horizontal RMS (m) | horizontal max (m) | vertical RMS (m) | yaw RMS (deg) |", "|---|---|---|---|---|"]
        table = Table(title=f"Error against the truth: '{scenario}' drive, {DEMO_GRADE}, 1 Hz GNSS (0.5 m), "
                            f"{len(windows)} outages of 30 s")
        for h in ("pass", "horizontal RMS (m)", "horizontal max (m)", "vertical RMS (m)", "yaw RMS (deg)"):
            table.add_column(h, justify="right")
        for k, a in acc.items():
            cells = [k, f"{a['horizontal_m']['rms']:.3f}", f"{a['horizontal_m']['max']:.3f}",
                     f"{a['vertical_m']['rms']:.3f}", f"{a['yaw_deg']['rms']:.4f}"]
            table.add_row(*cells)
            lines.append("| " + " | ".join(cells) + " |")
        if windows:
            otab, curve = outage_errors(sol, s.truth, windows)
            otab.to_csv(out / "outages.csv", index=False, float_format="%.4f")
            plot_outage_growth(curve, out / "outage_growth.png")
            lines += ["", "| outage | start (s) | length (s) | forward max (m) | smoothed max (m) |", "|---|---|---|---|---|"]
            for r in otab.itertuples():
                lines.append(f"| {r.outage} | {r.start_s - t0:.0f} | {r.length_s:.0f} | {r.forward_max_m:.2f} | "
                             f"{r.smoothed_max_m:.2f} |")
        (out / "summary.md").write_text("\n".join(lines) + "\n")
        (out / "accuracy.json").write_text(json.dumps(acc, indent=1) + "\n")
        p.update(task, advance=1, description="map formats and report")
        from landnav.output.export import FORMATS, export
        from landnav.output.report import write_report
        from landnav.output.results import read_results
        res = read_results(out)
        export(res, out, FORMATS)
        write_report(res, out / "report.html", truth_path=out / "data" / "truth.nav")
        p.update(task, advance=1)
    return table
