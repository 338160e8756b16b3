"""The figures of a results folder and one self-contained HTML report (figures embedded as
data URIs, inline CSS, no script, no network)."""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pymap3d

from landnav.errors import InputError
from landnav.gpstime import utc_iso
from landnav.io.table import atomic_write_text
from landnav.output.results import Results
from landnav.output import summary as rs


def _local_en(tr) -> tuple[np.ndarray, np.ndarray]:
    n, e, _d = pymap3d.geodetic2ned(tr.lat_rad, tr.lon_rad, tr.height_m, tr.lat_rad[0], tr.lon_rad[0], tr.height_m[0],
                                    deg=False)
    return e, n


def make_figures(res: Results, out: str | Path, truth_path: str | Path | None = None, *, truth=None,
                 errors: dict | None = None, outage_tab: pd.DataFrame | None = None) -> dict[str, Path]:
    """track.png, imu_errors.png, innovations.png, satellites.png (tightly coupled); with a truth
    (a nav file, or the trajectory with its errors and outage table already computed)
    errors.png and outage_growth.png."""
    from landnav.plotting.analysis import plot_outage_growth
    from landnav.plotting.run import plot_error_grid, plot_imu_errors, plot_innovations, plot_track
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    outages = rs.gnss_outages(res)
    tr, sd = res.solution("smoothed")
    e, n = _local_en(tr)
    in_outage = np.zeros(len(tr.time_s), dtype=bool)
    for a, b in outages:
        in_outage |= (tr.time_s > a) & (tr.time_s < b)
    figs = {"track": plot_track(e, n, np.hypot(sd.pos_ned_m[:, 0], sd.pos_ned_m[:, 1]), in_outage, out / "track.png",
                                "Smoothed track, coloured by horizontal std")}
    # an engine without IMU error states or updates (thesis mode) has neither figure
    if not np.isnan(res.forward_imu_errors.gyro_bias_rad_s).all():
        figs["imu_errors"] = plot_imu_errors(res.forward_imu_errors.time_s, res.forward_imu_errors, res.forward_std,
                                             out / "imu_errors.png")
    if len(res.updates):
        figs["innovations"] = plot_innovations(res.updates, rs.gates(res), float(tr.time_s[0]), out / "innovations.png")
    if truth is None and truth_path is not None:
        from landnav.io import read_nav
        truth = read_nav(truth_path)
    per = rs.satellites_per_epoch(res)
    if per is not None:
        from landnav.plotting.run import plot_satellites
        err = None
        if truth is not None:
            errors = errors if errors is not None else rs.errors_against(res, truth)
            err = (errors["smoothed"].time_s, errors["smoothed"].horizontal_m)
        figs["satellites"] = plot_satellites(per[0], per[1], per[2], sd.time_s, np.hypot(sd.pos_ned_m[:, 0],
                                             sd.pos_ned_m[:, 1]), out / "satellites.png", float(tr.time_s[0]), err)
    if truth is not None:
        errs = errors if errors is not None else rs.errors_against(res, truth)
        figs["errors"] = plot_error_grid(errs, {"forward": res.forward_std, "smoothed": res.smoothed_std}, outages,
                                         out / "errors.png")
        if outages:
            table = outage_tab if outage_tab is not None else rs.outage_table(res, outages, truth)
            figs["outage_growth"] = plot_outage_growth(table.attrs["curve"], out / "outage_growth.png")
    return figs


def _table(df: pd.DataFrame, digits: int = 3) -> str:
    return df.to_html(index=False, float_format=lambda x: f"{x:.{digits}f}", border=0, classes="t", na_rep="-")


def _img(path: Path, alt: str) -> str:
    data = base64.b64encode(path.read_bytes()).decode()
    return f'<figure><img alt="{html.escape(alt)}" src="data:image/png;base64,{data}"><figcaption>{html.escape(alt)}</figcaption></figure>'


CSS = """body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}
h1{font-size:1.6em}h2{margin-top:1.6em;border-bottom:1px solid #ccc}table.t{border-collapse:collapse;margin:.5em 0}
table.t td,table.t th{padding:.25em .7em;border-bottom:1px solid #eee;text-align:right}table.t th{background:#f4f4f4}
figure{margin:1em 0}img{max-width:100%;border:1px solid #ddd}figcaption{font-size:.85em;color:#555}
dl{display:grid;grid-template-columns:max-content auto;gap:.2em 1em}dt{font-weight:600}pre{background:#f7f7f7;padding:.6em;overflow:auto;font-size:.8em}"""


def write_report(res: Results, path: str | Path, truth_path: str | Path | None = None) -> Path:
    """report.html beside its figures (which it also embeds, so the file stands alone)."""
    path = Path(path)
    outages = rs.gnss_outages(res)
    truth = errors = None
    if truth_path is not None:
        from landnav.io import read_nav
        truth = read_nav(truth_path)
        errors = rs.errors_against(res, truth)
    outage_tab = rs.outage_table(res, outages, truth) if outages else None
    figs = make_figures(res, path.parent, truth=truth, errors=errors, outage_tab=outage_tab)
    s = res.summary
    week = res.week
    span = f"{s['start_s']:.3f} - {s['end_s']:.3f} s of week ({s['span_s']:.1f} s)"
    if week is not None:
        a, b = utc_iso(week, [s["start_s"], s["end_s"]])
        span += f", GPS week {week}: {a} to {b}"
    kinds = s.get("solution_kinds", {})
    run = {
        "configuration": s.get("configuration", "-"), "IMU input": s.get("imu", "-"), "GNSS input": s.get("gnss", "-"),
        "span": span, "IMU records": s.get("imu_records", "-"),
        "IMU rate": f"{s['imu_rate_hz']:.2f} Hz" if "imu_rate_hz" in s else "-",
        "GNSS fixes": s.get("gnss_fixes", "-"), "output epochs": f"{s['epochs']} at {s['output_rate_hz']:.2f} Hz",
        "solution kinds": ", ".join(f"{k} {100 * v:.1f} %" for k, v in kinds.items()),
        "standstill": f"{100 * s.get('stationary_fraction', 0):.1f} % of the IMU records",
    }
    parts = [f"<h1>landnav report: {html.escape(res.folder.name)}</h1>", "<h2>Run</h2><dl>"]
    parts += [f"<dt>{html.escape(k)}</dt><dd>{html.escape(str(v))}</dd>" for k, v in run.items()]
    parts.append("</dl><h2>Accuracy</h2><h3>Standard deviations (the filter's own figure)</h3>")
    parts.append(_table(rs.std_stats(res)))
    if truth is not None:
        parts.append(f"<h3>Errors against the truth ({html.escape(str(truth_path))})</h3>")
        parts.append(_table(rs.error_stats(errors)))
    parts.append("<h2>Updates</h2>" + _table(rs.update_stats(res)))
    sats = s.get("satellites")
    if sats:
        by = ", ".join(f"{k}: {v}" for k, v in sats["epochs_by_satellites_used"].items())
        parts.append(f"<p>Tightly coupled: {sats['epochs_with_pseudoranges']} epochs with pseudoranges, "
                     f"{sats['used_per_epoch']['median']:g} satellites used an epoch (median); epochs by satellites "
                     f"used: {html.escape(by)}; receiver clock resets: {sats['clock_resets']}.</p>")
    parts.append("<h2>GNSS gaps</h2>")
    if outage_tab is not None:
        # one row a gap: what bridged it (summary.json's gnss_gaps) and each pass's std (and
        # errors) there (outage_table, over the same spans in the same order)
        g = pd.DataFrame(res.gaps()).rename(columns={"start_s": "start (s)", "end_s": "end (s)", "length_s": "length (s)",
                                                     "path_m": "forward path (m)", "constrained_share": "constrained share"})
        g = pd.concat([g, outage_tab.drop(columns=["outage", "start_s", "length_s"]).reset_index(drop=True)], axis=1)
        parts.append("<p>Spans with no accepted fix within 1.5 fix intervals: a gap, whatever bridged it.</p>"
                     + _table(g, 2))
    else:
        parts.append("<p>None: every epoch has an accepted fix within 1.5 fix intervals.</p>")
    fb = s.get("smoothed_fallback") or {}
    if fb.get("epochs"):
        parts.append(f"<p><b>{fb['epochs']} smoothed epochs</b> had no finite smoothed state and are the forward "
                     "solution (kind forward_fallback): " + html.escape(", ".join(f"{a:.1f}-{b:.1f} s" for a, b in
                                                                                 fb.get("spans_s", [])[:10])) + "</p>")
    sc = s.get("score")
    if sc:
        parts.append("<h2>Withholding score</h2><p>Fixes withheld in windows; the largest horizontal distance of each "
                     "pass from them per window, and consistency: z = error / sqrt(std_solution^2 + std_fix^2) per "
                     "axis (honest: RMS near 1, 68 / 95 / 99.7 % within 1 / 2 / 3).</p>")
        rows = [{"pass": k, "mean of window max (m)": sc.get(f"{k}_mean_of_max_m"), "worst (m)": sc.get(f"{k}_worst_m"),
                 **({"RMS(z)": c["rms_z"], "honest RMS(z), 95 %": "{:.2f}-{:.2f}".format(*c.get("rms_z_band_95", [np.nan] * 2)),
                     "within 1": c["z_within_1"], "within 2": c["z_within_2"],
                     "within 3": c["z_within_3"]} if (c := (sc.get("consistency") or {}).get(k)) else {})}
                for k in ("forward", "smoothed", "interpolation")]
        parts.append(_table(pd.DataFrame(rows), 2))
    parts.append("<h2>Figures</h2>")
    captions = {"track": "Track in local east/north, coloured by horizontal std; GNSS outages ringed in red",
                "errors": "Position, velocity and attitude errors against the truth with +-3 sigma; outages shaded",
                "imu_errors": "Estimated gyro and accelerometer biases with +-1 sigma",
                "innovations": "Normalised innovations per update kind; dashed: the gate",
                "satellites": "Satellites used and rejected per epoch (tightly coupled), and the smoothed horizontal "
                              "std (and error) beside them",
                "outage_growth": "Horizontal error against time into an outage"}
    parts += [_img(p, captions.get(k, k)) for k, p in figs.items()]
    cfg = s.get("configuration_values")
    if cfg:
        parts.append("<h2>Configuration used</h2><pre>" + html.escape(json.dumps(cfg, indent=1)) + "</pre>")
    doc = ("<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>landnav report</title>"
           f"<style>{CSS}</style></head><body>" + "\n".join(parts) + "</body></html>\n")
    if not figs:
        raise InputError("no figures could be made", source=res.folder)
    atomic_write_text(path, doc)
    return path
