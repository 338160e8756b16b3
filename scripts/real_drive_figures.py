"""The README's "Real drives" figures: the recorded drives of ../shared/data (phone, comma2k19,
WID) processed by their presets, scored by withholding, and the simulated checks of the low-speed
start and the mounting estimate. Imported by readme_figures.py, which registers the sections; a
section whose data are absent raises SkipSection (an error when CI is set)."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "data"
PHONE = (("motorway", "20201104_091730"), ("short", "20201104_093418"), ("city", "20201121_152755_city"))
SPECS = ("10:20:60", "30:20:100", "60:20:200")


class SkipSection(Exception):
    """The section's data are not here."""


def _need() -> Path:
    if not SHARED.is_dir():
        raise SkipSection(f"no {SHARED}")
    return SHARED


def _quietly(f, *args, **kw):
    """``f(*args, **kw)`` with the readers' DataWarnings (placeholders, held fixes) not shown:
    the drives' damage is counted in their summaries and described in the README."""
    from landnav.errors import DataWarning
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        return f(*args, **kw)


def _load(fmt, path, overrides=None):
    from landnav.processing.pipeline import load
    return _quietly(load, None, fmt=fmt, drive=path, overrides=overrides)


def _run(inputs, cfg, nominal=False):
    from landnav.processing.pipeline import run
    return _quietly(run, inputs, cfg, nominal=nominal)


def _score(inputs, cfg, spec):
    from landnav.fleet.score import score
    return _quietly(score, inputs, cfg, spec)


def _mount(m) -> str:
    return ", ".join(f"{a:.1f} +- {e:.1f}" for a, e in zip(m["rpy_deg"], m["std_deg"]))


def phone(md_table) -> str:
    """Each phone drive and the comma segment by its preset: updates, solution kinds, lag,
    mounting; the withholding scores; the city drive's real 53 s gap and its figure."""
    d = _need()
    rows, score_rows = [], []
    drives = [(n, "nsr", d / "nsr-phone-drives" / f) for n, f in PHONE] + [("comma2k19", "comma2k19", d / "comma2k19-seg")]
    sols = {}
    for name, fmt, path in drives:
        cfg, inp = _load(fmt, path)
        sol = _run(inp, cfg, nominal=name == "city")          # the city's gap: the forward pass before its update
        sols[name] = (cfg, inp, sol)
        s, u, k = sol.summary(), sol.summary()["updates"], sol.solution_kinds()
        m = sol.meta["mounting"]
        halves = (f"{np.abs(np.subtract(*m['halves_deg'])).max():.1f}" if "halves_deg" in m else "(given)")
        vel = u.get("gnss_velocity", {"accepted": 0, "rejected": 0})
        est = sol.meta.get("gnss_lag_estimate")
        lag = "not estimated (fixes at their UTC epochs)" if est is None else \
            "none found" if est["lag_s"] is None else f"{est['lag_s']:.3f}"
        rows.append([name, f"{s['span_s']:.0f}", f"{u['gnss_position']['accepted']} / {u['gnss_position']['rejected']}",
                     f"{vel['accepted']} / {vel['rejected']}", int(sol.updates.forced.sum()),
                     f"{100 * k['gnss']:.0f} / {100 * k['constrained']:.0f} / {100 * k['free']:.0f}",
                     lag, _mount(m) if "std_deg" in m else ", ".join(f"{a:.1f}" for a in m["rpy_deg"]) + " (preset)", halves])
        if fmt == "nsr":
            for spec in SPECS:
                sc = _score(inp, cfg, spec).summary()
                if sc["scored_windows"]:
                    score_rows.append([name, spec, sc["scored_windows"], f"{sc['forward_mean_of_max_m']:.1f}",
                                       f"{sc['smoothed_mean_of_max_m']:.1f}", f"{sc['interpolation_mean_of_max_m']:.1f}"])
    out = md_table(["drive", "span (s)", "fixes used / rejected", "velocities used / rejected", "forced",
                    "GNSS / constrained / free (% of epochs)", "fixes' lag (s)", "mounting roll, pitch, yaw (deg)",
                    "halves apart (deg)"], rows)
    out += "\n\nWithholding the phones' own fixes (mean over the windows of the largest horizontal distance from " \
           "the withheld fixes, m):\n\n" + md_table(["drive", "windows (length:first:every s)", "scored", "forward",
                                                      "smoothed", "interpolation"], score_rows)
    # the motorway's check: smoothed at the window centre below forward at its end
    cfg, inp, _sol = sols["motorway"]
    t = _score(inp, cfg, "30:20:100").table.dropna()
    better = int((t.smoothed_centre_m < t.forward_end_m).sum())
    out += (f"\n\nMotorway, 30 s windows: smoothed at the window centre below forward at the window end in {better} "
            f"of {len(t)} windows; medians {t.smoothed_centre_m.median():.1f} m and {t.forward_end_m.median():.1f} m.")
    out += "\n\n" + _city_gap(*sols["city"])
    return out


def _city_gap(cfg, inp, sol) -> str:
    import pymap3d
    from landnav.fleet.score import _horizontal_m
    from landnav.plotting.analysis import plot_track_gap
    g = inp.gnss
    t = g.time_s - sol.meta["gnss_lag_s"]
    t_acc0 = inp.imu.time_s[0] - inp.notes["imu_pairing"]["accel_before_s"]
    i = int(np.searchsorted(t, t_acc0 + 1100.0))
    p = sol.smoothed.at(t[i:i + 1])
    smoothed = float(_horizontal_m(p.lat_rad, p.lon_rad, p.height_m, g.lat_rad[i:i + 1], g.lon_rad[i:i + 1],
                                   g.height_m[i:i + 1])[0])
    forward, forward_std = forward_before_update(sol, g, i, t[i])
    ref = (g.lat_rad[i - 1], g.lon_rad[i - 1], g.height_m[i - 1])

    def en(lat, lon, h):
        n, e, _d = pymap3d.geodetic2ned(lat, lon, h, *ref, deg=False)
        return np.column_stack([e, n])
    near = (t > t[i - 1] - 30) & (t < t[i] + 30)
    passes = {}
    for name, tr in (("forward", sol.forward), ("smoothed", sol.smoothed)):
        m = (tr.time_s > t[i - 1] - 30) & (tr.time_s < t[i] + 30)
        passes[name] = en(tr.lat_rad[m], tr.lon_rad[m], tr.height_m[m])
    (ROOT / "docs").mkdir(exist_ok=True)
    plot_track_gap(en(g.lat_rad[near], g.lon_rad[near], g.height_m[near]), passes,
                   en(g.lat_rad[[i - 1, i]], g.lon_rad[[i - 1, i]], g.height_m[[i - 1, i]]),
                   ROOT / "docs" / "real_city_gap.png", "City phone drive: the real 53 s GNSS gap")
    # the same with NHC's vertical row on (the phone preset leaves it out: README, NHC)
    cfg_v, inp_v = _load("nsr", SHARED / "nsr-phone-drives" / "20201121_152755_city",
                         {"nhc": {"vertical_std_m_s": cfg.get("nhc", "std_m_s")}})
    sol_v = _run(inp_v, cfg_v, nominal=True)
    with_row, _std = forward_before_update(sol_v, g, i, t[i])
    return (f"City drive, the real gap: {t[i] - t[i - 1]:.1f} s without fixes over "
            f"{_horizontal_m(g.lat_rad[i:i + 1], g.lon_rad[i:i + 1], g.height_m[i:i + 1], *(x[i - 1:i] for x in (g.lat_rad, g.lon_rad, g.height_m)))[0]:.0f} m. "
            f"At the first fix after it (its own std {np.hypot(*g.std_ned_m[i, :2]):.1f} m) the forward solution, "
            f"before that fix's update, is {forward:.0f} m away with a horizontal std of {forward_std:.0f} m; the "
            f"smoothed one is {smoothed:.1f} m away ([figure](real_city_gap.png)). With NHC's vertical row on, the "
            f"forward one is {with_row:.0f} m away.")


def forward_before_update(sol, g, i, t_fix):
    """The forward pass's horizontal distance from fix ``i`` just before that fix's update (the
    nominal at the IMU rate: the forward pass at the fix is after it) and its horizontal std at
    its epoch before the fix (m)."""
    import pymap3d
    nom = sol.nominal
    j = int(np.searchsorted(nom[:, 0], t_fix - 1e-6))
    n, e, _d = pymap3d.geodetic2ned(g.lat_rad[i], g.lon_rad[i], g.height_m[i], *nom[j, 1:4], deg=False)
    k = int(np.searchsorted(sol.forward_std.time_s, t_fix - 1e-6)) - 1
    return float(np.hypot(n, e)), float(np.hypot(*sol.forward_std.pos_ned_m[k, :2]))


WID_FREE = {"nhc": {"enabled": False}, "zupt": {"enabled": False}, "vehicle": {"mounting_rpy_deg": [0.0, 0.0, 0.0]}}


def wid(md_table) -> str:
    """The WID trials, 20:20:50 withholding: constraint-free, NHC with a zero mounting, landnav's own."""
    d = _need()
    rows, heads = [], []
    for trial in ("trial02", "trial09", "trial10"):
        path = d / "wid-car-dev" / trial
        res = {}
        for name, ov in (("free", WID_FREE), ("nhc0", {"vehicle": {"mounting_rpy_deg": [0.0, 0.0, 0.0]}}), ("own", None)):
            cfg, inp = _load("wid", path, ov)
            res[name] = _score(inp, cfg, "20:20:50")
        s = {k: v.summary() for k, v in res.items()}
        own = res["own"].solution
        lag = own.meta["gnss_lag_estimate"]["lag_s"]
        rows.append([trial, s["own"]["scored_windows"],
                     f"{s['free']['forward_mean_of_max_m']:.2f} / {s['free']['smoothed_mean_of_max_m']:.2f}",
                     f"{s['nhc0']['forward_mean_of_max_m']:.2f} / {s['nhc0']['smoothed_mean_of_max_m']:.2f}",
                     f"{s['own']['forward_mean_of_max_m']:.2f} / {s['own']['smoothed_mean_of_max_m']:.3f}",
                     f"{s['own']['interpolation_mean_of_max_m']:.2f}", _mount(own.meta["mounting"]),
                     "none found" if lag is None else f"{lag:.3f}", f"{own.forward.time_s[0]:.2f}"])
        # the forward heading at each window's start against the smoothed one with every fix
        cfg, inp = _load("wid", path)
        best = _run(inp, cfg).smoothed
        for r in res["own"].table.dropna().itertuples():
            f, b = own.forward.at(np.array([r.start_s])), best.at(np.array([r.start_s]))
            k = int(np.argmin(np.abs(own.forward_std.time_s - r.start_s)))
            dpsi = np.degrees(np.angle(np.exp(1j * (f.rpy_rad[0, 2] - b.rpy_rad[0, 2]))))
            heads.append(f"{trial} window {r.window}: {dpsi:+.2f} deg (std {np.degrees(own.forward_std.att_rpy_rad[k, 2]):.2f})")
    return md_table(["trial", "windows", "constraint-free: forward / smoothed", "NHC, zero mounting: forward / smoothed",
                     "landnav: forward / smoothed", "interpolation", "mounting roll, pitch, yaw (deg)",
                     "fixes' lag (s)", "output from (s)"], rows) + (
        "\n\nThe forward heading at each window's start less the smoothed heading with every fix (and the forward "
        "yaw std there): " + "; ".join(heads) + ".")


def comma(md_table) -> str:
    """The comma2k19 segment against its camera pose, with the preset's zero mounting and with "auto"."""
    from landnav.evaluate import compare, summary
    from landnav.io.comma import read_pose
    seg = _need() / "comma2k19-seg"
    ref = read_pose(seg)
    rows = []
    for label, ov in (("preset (mounting zero)", None), ('mounting "auto"', {"vehicle": {"mounting_rpy_deg": "auto"}})):
        cfg, inp = _load("comma2k19", seg, ov)
        sol = _run(inp, cfg)
        for name, tr in (("forward", sol.forward), ("smoothed", sol.smoothed)):
            s = summary(compare(tr, ref))
            rows.append([label, name, f"{s['horizontal_m']['rms']:.2f}", f"{s['speed_error_m_s']['rms']:.2f}",
                         f"{s['roll_deg']['rms']:.1f} / {s['pitch_deg']['rms']:.1f} / {s['yaw_deg']['rms']:.1f}"])
    out = md_table(["configuration", "pass", "horizontal RMS (m)", "speed RMS (m/s)", "roll / pitch / yaw RMS (deg)"],
                   rows)
    # withholding scored against the pose too (no lever arm known: camera, IMU and antenna taken as one point)
    cfg, inp = _load("comma2k19", seg)
    # the pose's mean offset from the solution with every fix: the camera-to-antenna lever arm and
    # the fixes' bias together (the car drives north throughout: they cannot be told apart)
    offset = compare(_run(inp, cfg).smoothed, ref).pos_ned_m.mean(axis=0)
    sc = _score(inp, cfg, "10:10:20")
    wins = []
    for r in sc.table.dropna().itertuples():
        cells = []
        for tr in (sc.solution.forward, sc.solution.smoothed):
            e = compare(tr, ref)
            k = (e.time_s >= r.start_s) & (e.time_s < r.end_s)
            cells.append(f"{np.hypot(*(e.pos_ned_m[k, :2] - offset[:2]).T).max():.2f}")
        wins.append([r.window, *cells, f"{r.forward_max_m:.2f} / {r.smoothed_max_m:.2f}"])
    out += (f"\n\nWithheld 10 s windows (10:10:20): the largest horizontal distance from the camera pose in each "
            f"(m), the pose's mean offset from the all-fixes solution taken out ({offset[0]:.2f} m north, "
            f"{offset[1]:.2f} m east: lever arm and fix bias together), beside the score against the withheld "
            "u-blox fixes:\n\n"
            + md_table(["window", "forward vs pose", "smoothed vs pose", "forward / smoothed vs fixes"], wins))
    return out


def lowspeed(md_table) -> str:
    """The start at the first fix on simulated slow drives (stand 10 s, accelerate, 30 s straight, a
    60 deg turn): heading error at the start against its stated std, seeds 1-3."""
    from landnav import sim
    from landnav.config import config_for_grade, with_overrides
    from landnav.io.formats import RunInputs
    from landnav.processing.pipeline import run
    from landnav.sim.motion import accelerate, cruise, stand, turn
    from landnav.sim.sensors import grade
    cfg = with_overrides(config_for_grade(grade("mems-automotive"), (0.0, 0.0, 0.0)), {"input": {"imu_rate_hz": 100.0}}, "x")
    rows = []
    for sigma, rate in ((0.02, 5.0), (0.5, 1.0)):
        for v in (0.5, 1.0, 2.0, 5.0):
            errs, stds, chords, ends = [], [], [], []
            for seed in (1, 2, 3):
                segs = [stand(10.0), accelerate(4.0, v * 3.6), cruise(30.0), turn(15.0, 60.0), cruise(30.0)]
                s = sim.simulate(segs, "mems-automotive", seed, rate_hz=100.0, gnss_rate_hz=rate,
                                 gnss_std_ned_m=(sigma, sigma, 2 * sigma), lever_arm_b_m=(0.0, 0.0, 0.0))
                sol = run(RunInputs(s.imu, s.gnss), cfg)
                truth = s.truth.at(np.array([sol.initial.time_s]))
                errs.append(abs(np.degrees(np.angle(np.exp(1j * (sol.initial.rpy_rad[2] - truth.rpy_rad[0, 2]))))))
                a = sol.alignment
                stds.append(a["heading_std_deg"])
                chords.append(a["chord_m"])
                ends.append(a["chord_end_s"] - s.truth.time_s[0])
            rows.append([f"{v:g}", f"{sigma:g} m at {rate:g} Hz", f"{np.mean(chords):.1f} m after {np.mean(ends) - 10:.1f} s",
                         f"{np.mean(stds):.1f}", f"{np.mean(errs):.1f} / {np.max(errs):.1f}"])
    return md_table(["speed (m/s)", "fixes", "chord (after leaving the stand)", "stated heading std (deg)",
                     "|heading error| mean / max (deg)"], rows)


def mounting(md_table) -> str:
    """Mounting estimates on the simulated city drive (mems-automotive, 100 Hz, 0.5 m fixes),
    the increments turned by the true mounting."""
    from landnav import _core, sim
    from landnav.config import config_for_grade, with_overrides
    from landnav.io.formats import RunInputs
    from landnav.processing.pipeline import run
    from landnav.sim.sensors import grade
    from landnav.types import ImuIncrements
    s = sim.simulate("city", "mems-automotive", 1, rate_hz=100.0, gnss_std_ned_m=(0.5, 0.5, 1.0),
                     lever_arm_b_m=(0.0, 0.0, 0.0))
    cfg = with_overrides(config_for_grade(grade("mems-automotive"), (0.0, 0.0, 0.0)),
                         {"input": {"imu_rate_hz": 100.0}, "vehicle": {"mounting_rpy_deg": "auto"}}, "x")
    rows = []
    for true in ((80.0, 5.0, 30.0), (2.0, 4.0, -6.0), (-3.0, 1.0, 3.0)):
        c_bv = _core.dcm_from_euler(np.radians([true])).reshape(3, 3)
        imu = ImuIncrements(s.imu.time_s, s.imu.dtheta_b @ c_bv.T, s.imu.dv_b @ c_bv.T, "mounted", first_dt_s=s.imu.first_dt_s)
        m = run(RunInputs(imu, s.gnss), cfg).meta["mounting"]
        err = np.degrees(np.angle(np.exp(1j * np.radians(np.subtract(m["rpy_deg"], true)))))
        rows.append([", ".join(f"{a:g}" for a in true), ", ".join(f"{a:.2f}" for a in m["rpy_deg"]),
                     ", ".join(f"{a:.2f}" for a in err), ", ".join(f"{a:.2f}" for a in m["std_deg"])])
    return md_table(["true roll, pitch, yaw (deg)", "estimated", "error", "stated std"], rows)


HONESTY_DRIVES = (("wid", "wid-car-dev/trial02", "20:20:50"), ("wid", "wid-car-dev/trial09", "20:20:50"),
                  ("wid", "wid-car-dev/trial10", "20:20:50"), ("nsr", "nsr-phone-drives/20201104_091730", "10:20:60"),
                  ("nsr", "nsr-phone-drives/20201104_093418", "10:20:60"),
                  ("nsr", "nsr-phone-drives/20201121_152755_city", "10:20:60"))


def honesty(md_table) -> str:
    """Accuracy and consistency of the presets' withholding scores on every drive."""
    shared = _need()
    rows = []
    for fmt, path, spec in HONESTY_DRIVES:
        cfg, inp = _load(fmt, shared / path)
        s = _score(inp, cfg, spec).summary()
        c = s["consistency"]
        rows.append((f"{fmt} {Path(path).name}", spec, str(s["scored_windows"]),
                     f"{s['forward_mean_of_max_m']:.2f} / {s['smoothed_mean_of_max_m']:.3f}",
                     f"{s['interpolation_mean_of_max_m']:.2f}", f"{c['forward']['rms_z']:.2f} / {c['smoothed']['rms_z']:.2f}",
                     "{:.2f}-{:.2f}".format(*c["forward"]["rms_z_band_95"]),
                     f"{100 * c['forward']['z_within_2']:.0f} / {100 * c['smoothed']['z_within_2']:.0f} %"))
    return md_table(("drive", "windows", "scored", "forward / smoothed (m)", "interpolation (m)", "RMS(z)",
                     "honest RMS(z), 95 %", "z within +-2"), rows)
