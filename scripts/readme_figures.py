"""Every accuracy table and figure of the README and the documentation pages (docs/*.md),
regenerated from seeds, and the benchmark table from the stored benchmark results.

    python scripts/readme_figures.py                  # every section -> docs/figures.md (figures in docs/)
    python scripts/readme_figures.py --write          # ... and replace the pages' marked blocks
    python scripts/readme_figures.py --check --fast   # regenerate the quick sections; fail where a page differs
    python scripts/readme_figures.py --only demo,outages
    python scripts/readme_figures.py --bench          # run the benchmarks first (benches/results.json)
    python scripts/readme_figures.py --apply          # copy docs/figures.md's blocks into the pages

A block is marked ``<!-- figures:NAME -->`` ... ``<!-- /figures:NAME -->`` in the README or a
page of docs/ (a NAME in several places holds the same body in each); its body is exactly what
the section NAME prints. ``--fast`` leaves out the sections marked slow (minutes of
simulation: the 6 h static logs of the characterisation, the Monte-Carlo study on Dask);
``--check`` without it checks them all.
"""

from __future__ import annotations

import argparse
import dataclasses
import difflib
import json
import os
import re
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd

from landnav import sim
from landnav.config import config_for_grade, with_overrides
from landnav.evaluate import compare
from landnav.io.formats import RunInputs

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
FIGURES = ROOT / "docs" / "figures.md"


def pages() -> list[Path]:
    """The files that may hold blocks: the README and the documentation pages."""
    return [README, *sorted(p for p in (ROOT / "docs").glob("*.md") if p != FIGURES)]
BENCH_JSON = ROOT / "benches" / "results.json"
SECTIONS: dict[str, tuple[Callable[[], str], bool]] = {}
LEVER_M = (0.0, 0.0, -1.0)


def section(name: str, slow: bool = False):
    def deco(f):
        SECTIONS[name] = (f, slow)
        return f
    return deco


def md_table(header, rows) -> str:
    return "\n".join(["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
                     + ["| " + " | ".join(str(c) for c in r) + " |" for r in rows])


@section("demo")
def demo() -> str:
    """The Quickstart demo's two tables (seed 1), exactly as its summary.md."""
    from landnav.demo import run_demo
    with tempfile.TemporaryDirectory() as d:
        return run_demo(Path(d) / "demo", "city", 1).markdown.rstrip()


def datasheet_config(grade, **sections):
    """The filter configured from the grade's datasheet (config_for_grade's pessimistic model)
    with ``sections`` on top."""
    return with_overrides(config_for_grade(grade, LEVER_M), sections, "readme figures")


import real_drive_figures as real  # noqa: E402  (scripts/ is on the path of a script)

for _name, _f in (("real-phone", real.phone), ("real-wid", real.wid), ("real-comma", real.comma),
                  ("lowspeed", real.lowspeed), ("mounting", real.mounting), ("honesty", real.honesty)):
    section(_name)(lambda f=_f: f(md_table))


@section("mechanization")
def mechanization() -> str:
    """Free-inertial accuracy with perfect sensors, the coning test (printed by the Rust test)
    and the pyins cross-check."""
    import subprocess

    import landnav
    rows = []
    s = sim.simulate("static", "perfect", duration_s=3600.0, start=(45.0, 7.0, 300.0), heading_deg=123.0)
    e = compare(landnav.mechanize(s.imu, s.truth.state(0)), s.truth)
    rows.append(["1 h at rest at 45 deg N, perfect sensors, 200 Hz", "< 1 cm horizontal, < 10 cm vertical",
                 f"{e.horizontal_m.max():.2g} m, {np.abs(e.vertical_m).max():.2g} m"])
    s = sim.simulate("city", "perfect", 1)
    e = compare(landnav.mechanize(s.imu, s.truth.state(0)), s.truth)
    rows.append(["simulator `city`, 20 min, perfect sensors, 200 Hz", "< 1 m horizontal",
                 f"{e.horizontal_m.max() * 1e3:.2g} mm (attitude {np.degrees(np.abs(e.att_rpy_rad).max()):.1g} deg)"])
    s = sim.simulate("straight", "perfect", 1)
    e = compare(landnav.mechanize(s.imu, s.truth.state(0)), s.truth)
    rows.append(["simulator `straight`, perfect sensors", "< 2 cm", f"{e.horizontal_m.max() * 1e6:.2g} um"])
    out = subprocess.run(["cargo", "test", "--locked", "--release", "-q", "-p", "landnav-core", "--test", "coning", "--",
                          "--nocapture"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    m = re.search(r"single (\S+) \(analytic (\S+)\), two-sample (\S+) \(analytic (\S+)\)", out)
    assert m, out
    d1, a1, d2, a2 = (float(x) for x in m.groups())
    rows.append(["classic coning, beta 0.5 deg, 5 Hz, 100 Hz updates", "drift = the algorithm's analytic error",
                 f"single-sample {d1:.4e} rad/s (analytic {a1:.4e}); two-sample {d2:.4e} (analytic {a2:.4e}), "
                 f"{d1 / d2:.0f}x smaller"])
    rows.append(["pyins (python-ins 1.0.1), same increments, `city` at sea level", "agree to the algorithms' level",
                 _pyins_row()])
    return md_table(["test", "requirement", "measured"], rows)


def _test_module(name: str):
    """A module of tests/, so that a figure runs the test's own computation."""
    import importlib.util
    spec = importlib.util.spec_from_file_location(name, ROOT / "tests" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _pyins_row() -> str:
    s, ours, theirs = _test_module("test_pyins_crosscheck").pyins_and_landnav()
    e = compare(ours, theirs)
    worst = max(compare(nav, s.truth).horizontal_m.max() for nav in (ours, theirs))
    return (f"{e.horizontal_m.max() * 1e3:.1f} mm horizontal, {np.abs(e.vertical_m).max() * 1e3:.1f} mm vertical, "
            f"{np.degrees(np.abs(e.att_rpy_rad).max()):.0e} deg attitude over 20 min; each within "
            f"{worst * 1e3:.1f} mm of the truth")


@section("drift")
def drift() -> str:
    """Free-inertial drift by grade on the simulated city drive, seed 1."""
    import landnav
    from landnav.evaluate import summary
    rows = []
    for g in ("navigation", "tactical", "mems-automotive", "rga300ca"):
        s = sim.simulate("city", g, 1)
        r = summary(compare(landnav.mechanize(s.imu, s.truth.state(0)), s.truth), at_s=(10, 60, 300))
        rows.append([g, *(f"{r['at'][a]['horizontal_m']:.3g}" for a in ("10", "60", "300")),
                     f"{r['horizontal_m']['max']:.3g}", f"{r['yaw_deg']['max']:.3g}"])
    return md_table(["grade", "horizontal at 10 s (m)", "at 60 s (m)", "at 300 s (m)", "max over 20 min (m)",
                     "yaw max (deg)"], rows)


@section("accuracy")
def accuracy() -> str:
    """The tactical city drive (no axis misalignment), 1 Hz GNSS at 0.02 m."""
    from landnav.processing.pipeline import run
    g = dataclasses.replace(sim.GRADES["tactical"], gyro_misalign_deg=0.0, accel_misalign_deg=0.0)
    s = sim.simulate("city", g, 1, gnss_std_ned_m=(0.02, 0.02, 0.02), lever_arm_b_m=LEVER_M)
    sol = run(RunInputs(s.imu, s.gnss), datasheet_config(g))
    f, sm = compare(sol.forward, s.truth), compare(sol.smoothed, s.truth)
    err = np.hstack([f.pos_ned_m, f.vel_ned_m_s, f.att_rpy_rad])
    sig = np.hstack([sol.forward_std.pos_ned_m, sol.forward_std.vel_ned_m_s, sol.forward_std.att_rpy_rad])
    z2 = (err / sig) ** 2
    rms = np.sqrt(z2.mean(axis=0))
    h = lambda e: float(np.sqrt(np.mean(e.horizontal_m ** 2)))  # noqa: E731
    return "\n".join([
        f"- forward horizontal RMS {h(f):.3f} m, smoothed {h(sm):.4f} m",
        f"- conservative preset, seed 1: time-averaged NEES of position, velocity, attitude (9 states) "
        f"{z2.sum(axis=1).mean():.1f} (consistent: 9); each component's normalised RMS {rms.min():.2f}-{rms.max():.2f}"])


@section("consistency", slow=True)
def consistency() -> str:
    """Monte-Carlo NEES per block (tests/test_consistency.py), 20 seeds, mean +- the 99 % band of
    the mean; 3 is consistent."""
    from landnav.config import config_for_grade, with_overrides
    tc = _test_module("test_consistency")
    simulator_cfg = config_for_grade(tc.TACTICAL, tc.LEVER, model="simulator")
    rows = []
    for what, cfg in (("matched model, GNSS/INS alone", with_overrides(simulator_cfg, {"nhc": {"enabled": False},
                                                                                        "zupt": {"enabled": False}}, "t")),
                      ("matched model, NHC + ZUPT", simulator_cfg),
                      ("conservative preset, NHC + ZUPT", config_for_grade(tc.TACTICAL, tc.LEVER))):
        m, b = tc._band(tc._nees(cfg))
        rows.append([what, *(f"{x:.2f} +- {y:.2f}" for x, y in zip(m, b))])
    return md_table(["configuration", *tc.BLOCKS], rows)


@section("outages")
def outages() -> str:
    """The hour-long drive, mems-automotive, 60 s outages every 5 minutes, three settings."""
    from landnav.fleet.outage import study, windows_every
    g = sim.GRADES["mems-automotive"]
    s = sim.simulate("long", g, 1, lever_arm_b_m=LEVER_M)
    w = windows_every(s.truth.time_s[0], s.truth.time_s[-1], 300.0, 60.0)
    inputs = RunInputs(s.imu, s.gnss)
    settings = [datasheet_config(g, nhc={"enabled": False}, zupt={"enabled": False}), datasheet_config(g), datasheet_config(g, nhc={"std_m_s": 0.05})]
    tables = [study(inputs, cfg, w, s.truth).table for cfg in settings]
    t0 = s.truth.time_s[0]
    rows = []
    for i in range(len(w)):
        cells = [str(i + 1), f"{tables[0].start_s[i] - t0:.0f}"]
        for t in tables:
            cells += [f"{t.forward_max_m[i]:.2f}", f"{t.smoothed_max_m[i]:.2f}"]
        rows.append(cells)
    for what, f in (("max", np.max), ("mean", np.mean)):
        rows.append([what, ""] + [f"{f(t[c]):.2f}" for t in tables for c in ("forward_max_m", "smoothed_max_m")])
    header = ["outage", "start (s)", "no constraints: forward max", "smoothed max", "NHC + ZUPT (0.1 m/s): forward max",
              "smoothed max", "NHC + ZUPT (0.05 m/s): forward max", "smoothed max"]
    f = [t.forward_max_m for t in tables]
    ratio = f[0].mean() / f[1].mean(), f[0].max() / f[1].max(), f[0].mean() / f[2].mean(), f[0].max() / f[2].max()
    return md_table(header, rows) + (
        f"\n\nNHC + ZUPT against no constraints, forward: {ratio[0]:.1f}x on average ({ratio[1]:.1f}x in the worst "
        f"outage) at 0.1 m/s, {ratio[2]:.1f}x ({ratio[3]:.1f}x) at 0.05 m/s; smoothed against forward in the worst "
        f"outage (0.1 m/s): {tables[1].forward_max_m.max() / tables[1].smoothed_max_m.max():.1f}x.")


def _thesis_dir() -> Path:
    d = ROOT / "docs" / "thesis"
    d.mkdir(parents=True, exist_ok=True)
    return d


THESIS_SEEDS = (1, 2, 3, 4, 5, 6, 7, 8)


@section("thesis-static")
def thesis_static() -> str:
    """Table 3: static drift, mean of 8 seeds (docs/thesis/static_drift.csv/png)."""
    from landnav.thesis.plots import plot_static_drift
    from landnav.thesis import experiments as te
    from landnav.thesis.logs import static_log
    runs = pd.concat([te.static_drift(static_log(s)) for s in THESIS_SEEDS])
    static = runs.groupby("duration_s").mean().reset_index()
    spread = runs.groupby("duration_s").std(ddof=1).reset_index()
    out = _thesis_dir()
    static.to_csv(out / "static_drift.csv", index=False, float_format="%.4f")
    plot_static_drift(static, out / "static_drift.png", f"Static drift, thesis mode, mean of seeds {THESIS_SEEDS}")
    return md_table(["time at rest (s)", "low-pass (m)", "study low-pass", "wavelet (m)", "study wavelet", "no denoising (m)"],
                    [[f"{r.duration_s:g}", f"{r.lowpass_m:.3f} +- {sd.lowpass_m:.3f}", f"{r.study_lowpass_m:.3f}",
                      f"{r.wavelet_m:.3f} +- {sd.wavelet_m:.3f}", f"{r.study_wavelet_m:.3f}", f"{r.none_m:.3f} +- {sd.none_m:.3f}"]
                     for r, sd in zip(static.itertuples(), spread.itertuples())])


@section("thesis-turntable")
def thesis_turntable() -> str:
    """Table 6: the turntable with a 2 % scale factor and 0.05 deg/s bias (docs/thesis/turntable.*)."""
    from landnav.thesis.plots import plot_turntable
    from landnav.thesis import experiments as te
    from landnav.thesis.logs import TURNTABLE_ANGLES_DEG, turntable_log
    tt, fit = te.turntable(turntable_log(1, 0.02, 0.05), TURNTABLE_ANGLES_DEG)
    out = _thesis_dir()
    tt.to_csv(out / "turntable.csv", index=False, float_format="%.4f")
    plot_turntable(tt, out / "turntable.png", "Turntable: 2 % scale factor, 0.05 deg/s bias simulated")
    fits = [te.turntable(turntable_log(seed, 0.02, 0.05, 2.25, rest_s=20.0), TURNTABLE_ANGLES_DEG)[1] for seed in range(1, 21)]
    sf = np.array([f["scale_factor"] for f in fits])
    bs = np.array([f["bias_deg_s"] for f in fits])
    return (f"Fit, noise-free: scale factor {fit['scale_factor'] * 100:.3f} %, bias {fit['bias_deg_s']:.4f} deg/s (the 0.05 "
            f"deg/s and the Earth's rate about the vertical, -0.0030 deg/s at 45 deg N); at the datasheet's ARW of 2.25 "
            f"deg/sqrt(h) with 20 s rests, over 20 seeds: scale factor {sf.mean() * 100:.3f} +- {sf.std(ddof=1) * 100:.3f} % "
            f"(reported standard error {np.mean([f['scale_factor_se'] for f in fits]) * 100:.3f} %), bias "
            f"{bs.mean():.4f} +- {bs.std(ddof=1):.4f} deg/s (reported {np.mean([f['bias_se_deg_s'] for f in fits]):.4f}), "
            f"correlation {np.mean([f['correlation'] for f in fits]):+.2f}.\n\n"
            + md_table(["rotation (deg)", "measured (deg)", "study measured (deg)"],
                       [[f"{r.angle_deg:g}", f"{r.measured_deg:.3f}", f"{r.study_measured_deg:.3f}"] for r in tt.itertuples()]))


@section("thesis-straight")
def thesis_straight() -> str:
    """Table 8: straight runs, thesis and full mode, 8 seeds (docs/thesis/straight_*); +- the
    seeds' std of the absolute error."""
    from landnav.thesis.plots import plot_straight
    from landnav.thesis import experiments as te
    from landnav.thesis.logs import MOUNTING_DEG, SURVEY_KW, survey
    tables, yaws = [], []
    for s in THESIS_SEEDS:
        log, d = survey(s)
        cfg = with_overrides(config_for_grade(sim.GRADES["rga300ca"]),
                             {"gnss": {"lever_arm_frd_m": list(SURVEY_KW["lever_arm_b_m"])}}, "reproduction")
        t = te.full_mode_comparison(log, d.gnss, cfg, d.truth)
        t["seed"] = s
        tables.append(t)
        yaws.append(t.attrs["mounting_rpy_deg"][2])
    allruns = pd.concat(tables)
    out = _thesis_dir()
    allruns.to_csv(out / "straight_runs.csv", index=False, float_format="%.4f")
    plot_straight(allruns, out / "straight_runs.png", f"Straight runs, seeds {THESIS_SEEDS}: |truth - measured|")
    summ = te.straight_summary(allruns)
    summ.to_csv(out / "straight_summary.csv", index=False, float_format="%.4f")
    a = allruns.assign(length_m=(allruns.reference_m / 10).round() * 10)
    sd = a.groupby("length_m")[["thesis_lowpass_m", "full_dgps_m", "full_free_m"]].agg(lambda x: float(np.std(np.abs(x), ddof=1)))
    rows = [[f"{r.length_m:g}", f"{r.thesis_lowpass_m:.2f} +- {sd.thesis_lowpass_m[r.length_m]:.2f}",
             f"{r.thesis_wavelet_m:.2f}", f"{r.study_lowpass_m:.2f}", f"{r.study_wavelet_m:.2f}", f"{r.lateral_lowpass_m:.2f}",
             f"{r.full_dgps_m:.3f} +- {sd.full_dgps_m[r.length_m]:.3f}", f"{r.full_free_m:.2f} +- {sd.full_free_m[r.length_m]:.2f}",
             f"{r.factor_dgps:.0f}x", f"{r.factor_free:.1f}x"] for r in summ.itertuples()]
    return (md_table(["run (m)", "thesis low-pass", "thesis wavelet", "study low-pass", "study wavelet", "thesis lateral",
                      "full, DGPS", "full, no DGPS", "factor DGPS", "factor no DGPS"], rows)
            + f"\n\nMounting yaw found: {min(yaws):.1f}-{max(yaws):.1f} deg over the seeds (simulated {MOUNTING_DEG[2]:g}).")


NOISY = sim.Grade("noisy", "test", arw_dpsh=0.15, gyro_flicker_dph=2.0, gyro_rrw_dphsh=6.0, vrw_mpsph=0.05,
                  accel_flicker_mg=0.02, accel_rrw_mgsh=0.2, flicker_band_s=(5.0, 30000.0))


@section("characterize", slow=True)
def characterize() -> str:
    """The noise fit of a 6 h static log at 200 Hz (the grade of tests/test_characterize.py),
    seed 1 and seeds 1-6; and a filter tuned from a 2 h log's noise block."""
    from landnav import characterize as ch
    from landnav.units import MG, MGAL
    fits = [ch.in_filter_units(ch.fit(ch.allan(sim.static_imu(NOISY, 6 * 3600.0, seed)[0]))) for seed in range(1, 7)]
    names = [("random_walk", "gyro", "ARW (deg/sqrt(h))", 0.15), ("random_walk", "accel", "VRW (m/s/sqrt(h))", 0.05),
             ("bias_instability", "gyro", "gyro bias instability (deg/h)", 2.0),
             ("bias_instability", "accel", "accel bias instability (mGal)", 0.02 * MG / MGAL),
             ("rate_random_walk", "gyro", "gyro rate random walk (deg/h/sqrt(h))", 6.0),
             ("rate_random_walk", "accel", "accel rate random walk (mGal/sqrt(h))", 0.2 * MG / MGAL)]
    def pct(x: float) -> str:
        return f"{x:+.1f}" if abs(x) < 1 else f"{x:+.0f}"

    rows = []
    for term, sensor, label, truth in names:
        v = [float(f.loc[sensor, term]) for f in fits]
        fmt = (lambda x: f"{x:.3f}") if term == "random_walk" else (lambda x: f"{x:.3g}")
        rows.append([label, fmt(truth), fmt(v[0]), f"{fmt(min(v))}-{fmt(max(v))} "
                     f"({pct(100 * (min(v) / truth - 1))} to {pct(100 * (max(v) / truth - 1))} %)"])
    return md_table(["term", "simulated", "fitted (triad), seed 1", "over seeds 1-6"], rows) + "\n\n" + _tuned()


def _tuned() -> str:
    rms = _test_module("test_characterize").tuned_filter_rms()
    return (f"A filter tuned from `--write-config` (2 h static log of the same unit) gives a forward RMS of "
            f"{rms['characterised']:.3f} m on a drive with three 60 s outages, the filter given the simulated parameters "
            f"{rms['true']:.3f} m, one tuned from the datasheet maxima {rms['datasheet']:.3f} m.")


@section("study", slow=True)
def study() -> str:
    """The Monte-Carlo outage study: 20 seeds per grade on 2 local Dask workers."""
    from landnav.fleet.batch import dask_client
    from landnav.fleet.study import run_study
    with tempfile.TemporaryDirectory() as d, dask_client(None, 2) as client:
        summ = run_study(["tactical", "mems-automotive", "rga300ca"], [10, 30, 60, 120], 20, "city", d, client)
    def fmt(v: float, length: float) -> str:
        t = f"{v:.2f}" if v < 10 else f"{v:.3g}"
        return f"**{t}**" if length == 60 else t    # the question's column

    rows = []
    for grade in ("tactical", "mems-automotive", "rga300ca"):
        for p in ("forward", "smoothed"):
            g = summ[(summ.grade == grade) & (summ["pass"] == p)].sort_values("length_s")
            rows.append([grade, p] + [fmt(v, L) for v, L in zip(g.p95_m, g.length_s)])
    fwd = summ[summ["pass"] == "forward"]
    failed = [f"{r.grade} at {r.length_s:g} s: {r.failed_runs}" for r in fwd.itertuples() if r.failed_runs]
    return (md_table(["grade", "pass", "10 s", "30 s", "60 s", "120 s"], rows)
            + "\n\nDiverged runs (of 20 per cell): " + (", ".join(failed) if failed else "none") + ".")


@section("timings")
def timings() -> str:
    """The benchmark table, from benches/results.json (written by --bench: machine and date)."""
    if not BENCH_JSON.exists():
        raise SystemExit(f"{BENCH_JSON} is missing: run python scripts/readme_figures.py --bench")
    r = json.loads(BENCH_JSON.read_text())
    rows = [[b["what"], b["figure"]] for b in r["benchmarks"]]
    text = f"{r['machine']}, {r['date']} (`python scripts/readme_figures.py --bench`):\n\n" + md_table(["what", "time"], rows)
    engine = [b["extra"] for b in r["benchmarks"] if "propagation_s" in b.get("extra", {})]
    if engine:
        e = engine[0]
        text += (f"\n\nThe engine's own split of the forward EKF + RTS hour (`summary.json`, `engine_timing_s`, last "
                 f"round): {e['total_s']:.2f} s in the Rust core, of which mechanization at 200 Hz and bookkeeping "
                 f"{e['mechanization_and_rest_s']:.2f} s, covariance propagation {e['propagation_s']:.2f} s, updates "
                 f"{e['updates_s']:.2f} s, smoothing {e['smoothing_s']:.2f} s (per epoch a 21x21 Cholesky factor, a solve "
                 f"with it and two 21x21 products); the rest of the benchmark's time is Python: the standstill detector, checks, and "
                 f"building the result types.")
    return text


def run_benchmarks() -> None:
    """pytest-benchmark over benches/, the Rust throughput example and the batch-scaling script,
    into benches/results.json with the machine and the date."""
    import datetime
    import platform
    import subprocess
    raw = ROOT / "benches" / ".pytest-benchmark.json"
    subprocess.run([sys.executable, "-m", "pytest", "benches", "--benchmark-only", "-q", "-p", "no:cacheprovider",
                    f"--benchmark-json={raw}"], cwd=ROOT, check=True)
    data = json.loads(raw.read_text())
    raw.unlink()
    import ast
    docs = {f.name: " ".join((ast.get_docstring(f) or f.name).split()) for f in ast.walk(ast.parse(
        (ROOT / "benches" / "test_bench.py").read_text())) if isinstance(f, ast.FunctionDef)}
    items = []
    for b in data["benchmarks"]:
        st = b["stats"]
        doc = docs.get(b["name"].split("[")[0], b["name"])
        items.append({"what": doc, "figure": f"{st['mean']:.3g} s mean (min {st['min']:.3g} s, {st['rounds']} rounds)",
                      "extra": b.get("extra_info") or {}})
    # the Rust core alone (its example prints five runs) and the Dask scaling of batch runs
    rust = subprocess.run(["cargo", "run", "--locked", "--release", "-q", "-p", "landnav-core", "--example", "throughput"],
                          cwd=ROOT, capture_output=True, text=True, check=True).stdout
    secs = [float(m) for m in re.findall(r"epochs in ([0-9.]+) s", rust)]
    n = int(re.search(r"(\d+) epochs in", rust).group(1))
    items.append({"what": f"Mechanization of {n} epochs in the Rust core alone (examples/throughput.rs).",
                  "figure": f"{np.mean(secs):.3g} s mean (min {min(secs):.3g} s, {len(secs)} rounds: "
                            f"{n / min(secs) / 1e6:.1f} M epochs/s)"})
    with tempfile.TemporaryDirectory() as d:
        # five alternating rounds: on a shared machine three gave medians 2x apart from run to run
        subprocess.run([sys.executable, str(ROOT / "benches" / "bench_batch.py"), d, "--rounds", "5", "--json", f"{d}/batch.json"],
                       cwd=ROOT, check=True, capture_output=True)
        bb = json.loads(Path(f"{d}/batch.json").read_text())
    k = bb["drives"]
    items += [
        {"what": f"`landnav batch`, {k} simulated 10-minute drives (200 Hz, read + process + write), plain loop "
                 f"(benches/bench_batch.py, medians of {bb.get('rounds', 1)} alternating rounds).",
         "figure": f"{bb['loop_s']:.3g} s ({bb['loop_s'] / k:.3f} s a drive)"},
        {"what": "The same on a LocalCluster, 1 worker / 2 workers.",
         "figure": f"{bb['dask_1_s']:.3g} s / {bb['dask_2_s']:.3g} s: speed-up {bb['dask_1_s'] / bb['dask_2_s']:.2f}x; "
                   f"Dask's overhead on 1 worker {100 * (bb['dask_1_s'] - bb['loop_s']) / bb['loop_s']:.0f} %"},
        {"what": "The same, 2 workers pinned to a core each (`--pin`; the rows above leave them to the kernel).",
         "figure": f"{bb['dask_2_pinned_s']:.3g} s: speed-up {bb['dask_1_s'] / bb['dask_2_pinned_s']:.2f}x"},
        {"what": "The same on 1 worker with 2 threads.",
         "figure": f"{bb['threads_2_s']:.3g} s: {bb['dask_1_s'] / bb['threads_2_s']:.2f}x over 1 thread"},
        {"what": "The same on 1 worker held to one text thread (each of 2 workers' share of the cores).",
         "figure": f"{bb['dask_1_one_core_s']:.3g} s: 2 workers {bb['dask_1_one_core_s'] / bb['dask_2_s']:.2f}x this"},
        {"what": "Without Dask, the machine's own ceiling: the drives in 1 plain process / split between 2 started "
                 "together (one text thread each).",
         "figure": f"{bb['plain_1_s']:.3g} s / {bb['plain_2_s']:.3g} s: {bb['plain_1_s'] / bb['plain_2_s']:.2f}x"}]
    if "mixed" in bb:
        m = bb["mixed"]
        items.append({"what": f"Unequal drives on 2 workers: {m['drives'] - 1} of {m['short_span_s'] / 60:.0f} minutes and one of "
                              f"{m['long_span_s'] / 60:.0f} listed last, started longest first (as `landnav batch` does) / "
                              "in the listed order (`--listed-order`).",
                      "figure": f"{m['longest_first_s']:.3g} s / {m['listed_s']:.3g} s; no order can beat "
                                f"{m['bound_s']:.3g} s (the drives' own times)"})
    items.append({"what": "The cores alone: a pure computation (integer additions, no memory, no landnav) in 1 process / "
                          "split between 2.",
                  "figure": f"{bb['compute_1_s']:.3g} s / {bb['compute_2_s']:.3g} s: "
                            f"{bb['compute_1_s'] / bb['compute_2_s']:.2f}x"})
    cpu = "unknown CPU"
    try:
        cpu = next(line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    import os
    out = {"machine": f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.machine()}, "
                      f"Python {platform.python_version()}",
           "date": datetime.date.today().isoformat(), "benchmarks": items}
    BENCH_JSON.write_text(json.dumps(out, indent=1) + "\n")


MARK = re.compile(r"<!-- figures:(?P<name>[\w-]+) -->\n(?P<body>(?:.*?\n)?)<!-- /figures:(?P=name) -->", re.S)


def _replace(values: dict[str, str]) -> None:
    """Each page's blocks replaced by ``values`` where it has one."""
    for page in pages():
        text = page.read_text()
        new = MARK.sub(lambda m: f"<!-- figures:{m['name']} -->\n{values.get(m['name'], m['body']).rstrip()}"
                                 f"\n<!-- /figures:{m['name']} -->", text)
        if new != text:
            page.write_text(new)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--check", action="store_true", help="fail when a page's block differs from its section")
    ap.add_argument("--write", action="store_true", help="replace the pages' blocks")
    ap.add_argument("--fast", action="store_true", help="leave out the slow sections")
    ap.add_argument("--only", help="comma-separated section names")
    ap.add_argument("--bench", action="store_true", help="run the benchmarks first (benches/results.json)")
    ap.add_argument("--apply", action="store_true", help="copy the blocks of docs/figures.md into the pages (no runs)")
    a = ap.parse_args()
    if a.apply:
        _replace({m["name"]: m["body"] for m in MARK.finditer(FIGURES.read_text())})
        return 0
    if a.bench:
        run_benchmarks()
    names = [n for n in (a.only.split(",") if a.only else SECTIONS) if not (a.fast and SECTIONS[n][1])]
    unknown = [n for n in names if n not in SECTIONS]
    if unknown:
        ap.error(f"unknown sections {unknown}; choose from {', '.join(SECTIONS)}")
    blocks: dict[str, str] = {}
    where: dict[str, str] = {}
    for page in pages():
        for m in MARK.finditer(page.read_text()):
            if m["name"] in blocks and blocks[m["name"]] != m["body"]:
                print(f"block {m['name']} differs between {where[m['name']]} and {page.name}", file=sys.stderr)
                return 1
            blocks[m["name"]] = m["body"]
            where[m["name"]] = f"{where[m['name']]}, {page.name}" if m["name"] in where else page.name
    missing = [n for n in SECTIONS if n not in blocks]
    if missing:
        print(f"no page has a block for {missing}", file=sys.stderr)
        return 1
    got, bad = {}, []
    for n in names:
        print(f"== {n}", file=sys.stderr, flush=True)
        try:
            got[n] = SECTIONS[n][0]().rstrip()
        except real.SkipSection as e:
            if os.environ.get("CI"):
                raise SystemExit(f"section {n}: its data are missing ({e}) and CI is set") from None
            print(f"   skipped: {e}", file=sys.stderr)
            continue
        if got[n] != blocks[n].rstrip():
            bad.append(n)
            if a.check:
                sys.stderr.writelines(difflib.unified_diff(blocks[n].splitlines(True), (got[n] + "\n").splitlines(True),
                                                           f"{where[n]} ({n})", f"regenerated ({n})"))
    old = {m["name"]: m["body"] for m in MARK.finditer(FIGURES.read_text())} if FIGURES.exists() else {}
    merged = blocks | old | got
    FIGURES.write_text("# Every figure, regenerated by scripts/readme_figures.py\n\n" + "\n\n".join(
        f"<!-- figures:{n} -->\n{merged[n].rstrip()}\n<!-- /figures:{n} -->" for n in SECTIONS) + "\n")
    if a.write:
        _replace(got)
    if a.check and bad:
        print(f"the pages differ from the regenerated figures in: {', '.join(f'{n} ({where[n]})' for n in bad)} "
              "(python scripts/readme_figures.py --write)", file=sys.stderr)
        return 1
    print(f"{len(names)} sections" + (" checked" if a.check else " regenerated"), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
