"""Reproduce the README's "Reproducing the 2004 study" tables and figures from seeds:
python scripts/reproduce_thesis.py [OUT_DIR]. Prints Markdown; writes CSV and PNG."""

import sys
from pathlib import Path

import numpy as np
import pandas as pd

from landnav import sim
from landnav.config import config_for_grade
from landnav.thesis import experiments as te
from landnav.thesis.logs import MOUNTING_DEG as THESIS_MOUNTING_DEG, SURVEY_KW as THESIS_SURVEY_KW
from landnav.config import with_overrides
from landnav.io.gyroview import GyroviewLog
from landnav.plotting.thesis import plot_static_drift, plot_straight, plot_turntable
from landnav.sim.gyroview import gyroview_log
from landnav.sim.motion import stand, turn

out = Path(sys.argv[1] if len(sys.argv) > 1 else "docs/thesis")
out.mkdir(parents=True, exist_ok=True)
SEEDS = (1, 2, 3, 4, 5, 6, 7, 8)
GRADE = "rga300ca-typical"

static = pd.concat([te.static_drift(gyroview_log(sim.simulate("static", GRADE, s, rate_hz=100.0, duration_s=110.0),
                                                 seed=s)) for s in SEEDS])
static = static.groupby("duration_s").mean().reset_index()
static.to_csv(out / "static_drift.csv", index=False, float_format="%.4f")
plot_static_drift(static, out / "static_drift.png", f"Static drift, thesis mode, mean of seeds {SEEDS}")
print("| time at rest (s) | low-pass (m) | study low-pass | wavelet (m) | study wavelet | no denoising (m) |")
print("|---|---|---|---|---|---|")
for r in static.itertuples():
    print(f"| {r.duration_s:g} | {r.lowpass_m:.3f} | {r.study_lowpass_m:.3f} | {r.wavelet_m:.3f} | {r.study_wavelet_m:.3f} | {r.none_m:.3f} |")

segs = [stand(10)]
for a in (15, 30, 45, 60, 75, 90):
    segs += [turn(a / 15, a), stand(10)]
g = gyroview_log(sim.simulate(segs, "perfect", 1, rate_hz=132.0), seed=1)
tt, fit = te.turntable(GyroviewLog(g.time_s, g.roll_rad, g.pitch_rad, g.yaw_rate_rad_s * 1.02 + np.radians(0.05), g.f_b),
                       [15, 30, 45, 60, 75, 90])
tt.to_csv(out / "turntable.csv", index=False, float_format="%.4f")
plot_turntable(tt, out / "turntable.png", "Turntable: 2 % scale factor, 0.05 deg/s bias simulated")
print(f"\nturntable fit: scale factor {fit['scale_factor'] * 100:.3f} %, bias {fit['bias_deg_s']:.4f} deg/s\n")
print("| rotation (deg) | measured (deg) | study measured (deg) |")
print("|---|---|---|")
for r in tt.itertuples():
    print(f"| {r.angle_deg:g} | {r.measured_deg:.3f} | {r.study_measured_deg:.3f} |")

tables = []
for s in SEEDS:
    d = sim.simulate("survey", GRADE, s, **THESIS_SURVEY_KW)
    log = gyroview_log(d, zero_time=False, mounting_rpy_deg=THESIS_MOUNTING_DEG, seed=s)
    cfg = with_overrides(config_for_grade(sim.GRADES["rga300ca"]),
                         {"gnss": {"lever_arm_frd_m": list(THESIS_SURVEY_KW["lever_arm_b_m"])}}, "reproduction")
    t = te.full_mode_comparison(log, d.gnss, cfg, d.truth)
    t["seed"] = s
    tables.append(t)
    print(f"\nseed {s}: mounting yaw found {t.attrs['mounting_rpy_deg'][2]:.2f} deg (simulated {THESIS_MOUNTING_DEG[2]})")
allruns = pd.concat(tables)
allruns.to_csv(out / "straight_runs.csv", index=False, float_format="%.4f")
plot_straight(allruns, out / "straight_runs.png", f"Straight runs, seeds {SEEDS}: |truth - measured|")
summ = te.straight_summary(allruns)
summ.to_csv(out / "straight_summary.csv", index=False, float_format="%.4f")
print("\n| run (m) | thesis low-pass | thesis wavelet | study low-pass | study wavelet | thesis lateral | full, DGPS | full, no DGPS | factor DGPS | factor no DGPS |")
print("|---|---|---|---|---|---|---|---|---|---|")
for r in summ.itertuples():
    print(f"| {r.length_m:g} | {r.thesis_lowpass_m:.2f} | {r.thesis_wavelet_m:.2f} | {r.study_lowpass_m:.2f} | "
          f"{r.study_wavelet_m:.2f} | {r.lateral_lowpass_m:.2f} | {r.full_dgps_m:.3f} | {r.full_free_m:.2f} | {r.factor_dgps:.0f}x | {r.factor_free:.1f}x |")
