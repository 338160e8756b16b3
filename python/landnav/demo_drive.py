"""``landnav demo`` on the bundled real drive: 100 s of an Android phone in a car holder
(Nav Sensor Recorder, 50 Hz accelerometer and gyro, 1 Hz phone fixes; MIT licence, notice in
``landnav/data/nsr-short/LICENSE``) read by the ``nsr`` preset, its mounting and the fixes'
lag found from the data, processed forward and smoothed, scored by withholding the phone's
own fixes (there is no truth), and written out with the map formats and report.html."""

from __future__ import annotations

from collections.abc import Callable
from importlib import resources
from pathlib import Path

from landnav.demo import DemoResult
from landnav.fleet.score import score, write_score
from landnav.output.export import FORMATS, export
from landnav.output.report import write_report
from landnav.output.results import read_results, write_run
from landnav.processing.pipeline import load, run

DRIVE = "nsr-short"
WITHHOLD = "10:10:25"     # 10 s windows, the first 10 s after the car first moves, one every 25 s


def drive_path() -> Path:
    """The bundled drive's folder."""
    return Path(str(resources.files("landnav") / "data" / DRIVE))


def run_drive_demo(out: Path, step: Callable[[str], None] | None = None) -> DemoResult:
    """Process the bundled phone drive as ``landnav process --format nsr --drive ...`` would,
    score it by withholding (``scores/``), and write the results, map files and report.html
    into ``out``."""
    step = step or (lambda _d: None)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    step("reading the phone drive")
    cfg, inputs = load(None, fmt="nsr", drive=drive_path())
    step("filtering and smoothing")
    sol = run(inputs, cfg)
    write_run(sol, out, {"demo": "bundled phone drive " + DRIVE})
    step(f"withholding fixes ({WITHHOLD})")
    sc = score(inputs, cfg, WITHHOLD)
    write_score(sc, out / "scores")
    step("map formats and report")
    res = read_results(out)
    export(res, out, FORMATS)
    write_report(res, out / "report.html")
    s, m, k = sol.summary(), sol.meta["mounting"], sol.solution_kinds()
    u = s["updates"]
    header = ["what", "value"]
    rows = [["processed", f"{s['span_s']:.1f} s, {s['epochs']} epochs"],
            ["GNSS fixes used / rejected", f"{u['gnss_position']['accepted']} / {u['gnss_position']['rejected']}"],
            ["GNSS-aided epochs", f"{100 * k['gnss']:.1f} %"],
            ["mounting roll, pitch, yaw (deg)", ", ".join(f"{a:.1f} +- {e:.1f}" for a, e in zip(m["rpy_deg"], m["std_deg"]))],
            ["fixes' stamps against the IMU (s)", _lag_text(sol.meta)]]
    sm = sc.summary()
    rows += [[f"withheld {WITHHOLD}: mean of window max, {p} (m)", f"{sm[f'{p}_mean_of_max_m']:.2f}"]
             for p in ("forward", "smoothed", "interpolation")]
    c = sm["consistency"]
    rows.append([f"withheld {WITHHOLD}: RMS(z) forward / smoothed (honest: "
                 + "{:.2f}-{:.2f})".format(*c["forward"]["rms_z_band_95"]),
                 f"{c['forward']['rms_z']:.2f} / {c['smoothed']['rms_z']:.2f}"])
    md = "\n".join(["| " + " | ".join(header) + " |", "|---|---|"] + ["| " + " | ".join(r) + " |" for r in rows]) + "\n"
    (out / "summary.md").write_text(md)
    return DemoResult("The bundled phone drive (100 s, Heilbronn, no truth: scored by withholding its own fixes)",
                      header, rows, md)


def _lag_text(meta: dict) -> str:
    """The positions' lag as found (late or early), and the velocity channel's beside it."""
    lag = meta.get("gnss_lag_s") or 0.0
    out = f"{abs(lag):.3f} {'late' if lag >= 0 else 'early'}"
    v = ((meta.get("gnss_lag_estimate") or {}).get("velocity") or {}).get("lag_s")
    return out + ("" if v is None else f" (velocity {abs(v):.3f} {'late' if v >= 0 else 'early'})")
