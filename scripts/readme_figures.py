"""Every accuracy table and figure of the README, regenerated from seeds, and the README's timing
table from the stored benchmark results.

    python scripts/readme_figures.py                  # every section -> docs/figures.md (figures in docs/)
    python scripts/readme_figures.py --write          # ... and replace the README's marked blocks
    python scripts/readme_figures.py --check --fast   # regenerate the quick sections; fail where the README differs
    python scripts/readme_figures.py --only demo,outages
    python scripts/readme_figures.py --bench          # run the benchmarks first (benches/results.json)

A README block is marked ``<!-- figures:NAME -->`` ... ``<!-- /figures:NAME -->``; its body is
exactly what the section NAME prints. ``--fast`` leaves out the sections marked slow (minutes of
simulation: the 6 h static logs of the characterisation, the Monte-Carlo study on Dask);
``--check`` without it checks them all.
"""

from __future__ import annotations

import argparse
import dataclasses
import difflib
import json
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


def matched(grade, **sections):
    return with_overrides(config_for_grade(grade, LEVER_M), sections, "readme figures")


@section("accuracy")
def accuracy() -> str:
    """The tactical city drive (no axis misalignment), 1 Hz GNSS at 0.02 m."""
    from landnav.processing.pipeline import run
    g = dataclasses.replace(sim.GRADES["tactical"], gyro_misalign_deg=0.0, accel_misalign_deg=0.0)
    s = sim.simulate("city", g, 1, gnss_std_ned_m=(0.02, 0.02, 0.02), lever_arm_b_m=LEVER_M)
    sol = run(RunInputs(s.imu, s.gnss), matched(g))
    f, sm = compare(sol.forward, s.truth), compare(sol.smoothed, s.truth)
    err = np.hstack([f.pos_ned_m, f.vel_ned_m_s, f.att_rpy_rad])
    sig = np.hstack([sol.forward_std.pos_ned_m, sol.forward_std.vel_ned_m_s, sol.forward_std.att_rpy_rad])
    z2 = (err / sig) ** 2
    rms = np.sqrt(z2.mean(axis=0))
    h = lambda e: float(np.sqrt(np.mean(e.horizontal_m ** 2)))  # noqa: E731
    return "\n".join([
        f"- forward horizontal RMS {h(f):.3f} m, smoothed {h(sm):.4f} m",
        f"- time-averaged NEES of position, velocity, attitude (9 states): {z2.sum(axis=1).mean():.1f}; "
        f"each component's normalised RMS {rms.min():.2f}-{rms.max():.2f}"])


@section("outages")
def outages() -> str:
    """The hour-long drive, mems-automotive, 60 s outages every 5 minutes, three settings."""
    from landnav.fleet.outage import study, windows_every
    g = sim.GRADES["mems-automotive"]
    s = sim.simulate("long", g, 1, lever_arm_b_m=LEVER_M)
    w = windows_every(s.truth.time_s[0], s.truth.time_s[-1], 300.0, 60.0)
    inputs = RunInputs(s.imu, s.gnss)
    settings = [matched(g, nhc={"enabled": False}, zupt={"enabled": False}), matched(g), matched(g, nhc={"std_m_s": 0.05})]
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
    from landnav.plotting.thesis import plot_static_drift
    from landnav.thesis import experiments as te
    from landnav.thesis.logs import static_log
    static = pd.concat([te.static_drift(static_log(s)) for s in THESIS_SEEDS]).groupby("duration_s").mean().reset_index()
    out = _thesis_dir()
    static.to_csv(out / "static_drift.csv", index=False, float_format="%.4f")
    plot_static_drift(static, out / "static_drift.png", f"Static drift, thesis mode, mean of seeds {THESIS_SEEDS}")
    return md_table(["time at rest (s)", "low-pass (m)", "study low-pass", "wavelet (m)", "study wavelet", "no denoising (m)"],
                    [[f"{r.duration_s:g}", f"{r.lowpass_m:.3f}", f"{r.study_lowpass_m:.3f}", f"{r.wavelet_m:.3f}",
                      f"{r.study_wavelet_m:.3f}", f"{r.none_m:.3f}"] for r in static.itertuples()])


@section("thesis-turntable")
def thesis_turntable() -> str:
    """Table 6: the turntable with a 2 % scale factor and 0.05 deg/s bias (docs/thesis/turntable.*)."""
    from landnav.plotting.thesis import plot_turntable
    from landnav.thesis import experiments as te
    from landnav.thesis.logs import TURNTABLE_ANGLES_DEG, turntable_log
    tt, fit = te.turntable(turntable_log(1, 0.02, 0.05), TURNTABLE_ANGLES_DEG)
    out = _thesis_dir()
    tt.to_csv(out / "turntable.csv", index=False, float_format="%.4f")
    plot_turntable(tt, out / "turntable.png", "Turntable: 2 % scale factor, 0.05 deg/s bias simulated")
    return (f"Fit: scale factor {fit['scale_factor'] * 100:.3f} %, bias {fit['bias_deg_s']:.4f} deg/s.\n\n"
            + md_table(["rotation (deg)", "measured (deg)", "study measured (deg)"],
                       [[f"{r.angle_deg:g}", f"{r.measured_deg:.3f}", f"{r.study_measured_deg:.3f}"] for r in tt.itertuples()]))


@section("thesis-straight")
def thesis_straight() -> str:
    """Table 8: straight runs, thesis and full mode, 8 seeds (docs/thesis/straight_*)."""
    from landnav.plotting.thesis import plot_straight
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
    rows = [[f"{r.length_m:g}", f"{r.thesis_lowpass_m:.2f}", f"{r.thesis_wavelet_m:.2f}", f"{r.study_lowpass_m:.2f}",
             f"{r.study_wavelet_m:.2f}", f"{r.lateral_lowpass_m:.2f}", f"{r.full_dgps_m:.3f}", f"{r.full_free_m:.2f}",
             f"{r.factor_dgps:.0f}x", f"{r.factor_free:.1f}x"] for r in summ.itertuples()]
    return (md_table(["run (m)", "thesis low-pass", "thesis wavelet", "study low-pass", "study wavelet", "thesis lateral",
                      "full, DGPS", "full, no DGPS", "factor DGPS", "factor no DGPS"], rows)
            + f"\n\nMounting yaw found: {min(yaws):.1f}-{max(yaws):.1f} deg over the seeds (simulated {MOUNTING_DEG[2]:g}).")


@section("characterize", slow=True)
def characterize() -> str:
    """The noise fit of a 6 h static log at 200 Hz, seed 1 and seeds 1-6."""
    from landnav import characterize as ch
    g = sim.Grade("char", arw_dpsh=0.15, vrw_mpsph=0.05, gyro_bias_dph=0.0, gyro_instability_dph=2.0,
                  accel_bias_mg=0.0, accel_instability_mg=0.02, gyro_rrw_dph_sqrt_h=6.0, accel_rrw_mg_sqrt_h=0.2)
    fits = []
    for seed in range(1, 7):
        s = sim.simulate("static", g, seed, duration_s=6 * 3600.0)
        fits.append(ch.in_filter_units(ch.fit(ch.allan(s.imu))))
    names = [("random_walk", "gyro", "ARW (deg/sqrt(h))", 0.15), ("random_walk", "accel", "VRW (m/s/sqrt(h))", 0.05),
             ("bias_instability", "gyro", "gyro bias instability (deg/h)", 2.0),
             ("bias_instability", "accel", "accel bias instability (mGal)", 19.6),
             ("rate_random_walk", "gyro", "gyro rate random walk (deg/h/sqrt(h))", 6.0),
             ("rate_random_walk", "accel", "accel rate random walk (mGal/sqrt(h))", 196.0)]
    rows = []
    for term, sensor, label, truth in names:
        v = [float(f.loc[sensor, term]) for f in fits]
        rows.append([label, f"{truth:g}", f"{v[0]:.3g}", f"{min(v):.3g}-{max(v):.3g}"])
    return md_table(["term", "simulated", "fitted (triad), seed 1", "over seeds 1-6"], rows)


@section("study", slow=True)
def study() -> str:
    """The Monte-Carlo outage study: 20 seeds per grade on 2 local Dask workers."""
    from landnav.fleet.batch import dask_client
    from landnav.fleet.study import run_study
    with tempfile.TemporaryDirectory() as d, dask_client(None, 2) as client:
        summ = run_study(["tactical", "mems-automotive", "rga300ca"], [10, 30, 60, 120], 20, "city", d, client)
    rows = []
    for (grade, p), g in summ.groupby(["grade", "pass"], sort=False):
        rows.append([grade, p] + [f"{v:.3g}" for v in g.sort_values("length_s").p95_m])
    return md_table(["grade", "pass", "10 s", "30 s", "60 s", "120 s"], rows)


@section("timings")
def timings() -> str:
    """The benchmark table, from benches/results.json (written by --bench: machine and date)."""
    if not BENCH_JSON.exists():
        raise SystemExit(f"{BENCH_JSON} is missing: run python scripts/readme_figures.py --bench")
    r = json.loads(BENCH_JSON.read_text())
    rows = [[b["what"], b["figure"]] for b in r["benchmarks"]]
    return f"{r['machine']}, {r['date']} (`python scripts/readme_figures.py --bench`):\n\n" + md_table(["what", "time"], rows)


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
    items = []
    for b in data["benchmarks"]:
        st = b["stats"]
        doc = (b.get("extra_info") or {}).get("what") or b["name"]
        items.append({"what": doc, "figure": f"{st['mean']:.3g} s mean (min {st['min']:.3g} s, {st['rounds']} rounds)"})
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


MARK = re.compile(r"<!-- figures:(?P<name>[\w-]+) -->\n(?P<body>.*?)\n<!-- /figures:(?P=name) -->", re.S)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--check", action="store_true", help="fail when a README block differs from its section")
    ap.add_argument("--write", action="store_true", help="replace the README's blocks")
    ap.add_argument("--fast", action="store_true", help="leave out the slow sections")
    ap.add_argument("--only", help="comma-separated section names")
    ap.add_argument("--bench", action="store_true", help="run the benchmarks first (benches/results.json)")
    a = ap.parse_args()
    if a.bench:
        run_benchmarks()
    names = [n for n in (a.only.split(",") if a.only else SECTIONS) if not (a.fast and SECTIONS[n][1])]
    unknown = [n for n in names if n not in SECTIONS]
    if unknown:
        ap.error(f"unknown sections {unknown}; choose from {', '.join(SECTIONS)}")
    text = README.read_text()
    blocks = {m["name"]: m["body"] for m in MARK.finditer(text)}
    missing = [n for n in SECTIONS if n not in blocks]
    if missing:
        print(f"README has no block for {missing}", file=sys.stderr)
        return 1
    got, bad = {}, []
    for n in names:
        print(f"== {n}", file=sys.stderr, flush=True)
        got[n] = SECTIONS[n][0]().rstrip()
        if got[n] != blocks[n].rstrip():
            bad.append(n)
            if a.check:
                sys.stderr.writelines(difflib.unified_diff(blocks[n].splitlines(True), (got[n] + "\n").splitlines(True),
                                                           f"README.md ({n})", f"regenerated ({n})"))
    figures = ROOT / "docs" / "figures.md"
    old = {m["name"]: m["body"] for m in MARK.finditer(figures.read_text())} if figures.exists() else {}
    merged = blocks | old | got
    figures.write_text("# Every README figure, regenerated by scripts/readme_figures.py\n\n" + "\n\n".join(
        f"<!-- figures:{n} -->\n{merged[n].rstrip()}\n<!-- /figures:{n} -->" for n in SECTIONS) + "\n")
    if a.write:
        README.write_text(MARK.sub(lambda m: f"<!-- figures:{m['name']} -->\n{got.get(m['name'], m['body']).rstrip()}"
                                             f"\n<!-- /figures:{m['name']} -->", text))
    if a.check and bad:
        print(f"README differs from the regenerated figures in: {', '.join(bad)} "
              "(python scripts/readme_figures.py --write)", file=sys.stderr)
        return 1
    print(f"{len(names)} sections" + (" checked" if a.check else " regenerated"), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
