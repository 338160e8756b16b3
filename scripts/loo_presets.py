"""Leave-one-drive-out choice of the presets' tuned values, and the scores of the drives each
choice was not made on.

For every value of a small grid (the noise and constraint values a preset tunes), every drive
of the preset's family in ``../shared/data`` is scored by withholding its own fixes
(``landnav score``). For each drive the grid value is chosen on the *other* drives and the
left-out drive's scores with that value are reported: out of sample. A short drive holds one or
two windows of the family's spec, too few to choose by (one window's RMS(z) is anywhere in
0.16-1.92 for an honest std): every drive is therefore scored at several offsets of the first
window (``firsts``, the spec's own among them) and the windows of all of them pooled, for the
choice and for the left-out drive's report beside the spec's own windows.

The cost of a drive is scale-free, so that drives of different size weigh alike:

    log(forward mean of window max) + log(smoothed mean of window max)
        + sum over both passes of log(RMS(z))^2

(accuracy, and a std that is neither too small nor too large: RMS(z) 2 or 0.5 cost as much as
an error 1.6 times larger). A value is chosen by the worst cost over the drives it is chosen
on (a value that helps one drive and hurts another is not chosen); the value the preset ships
is the one chosen on all the drives. Only values whose RMS(z) lies within 0.5-1.5 on every
drive chosen on (``HONEST``) are candidates. Where a family is one unit in one car (``one_unit``: the
WID trials), a value is chosen only if the drives' estimated mountings agree within their stds:
the mounting is estimated by a first pass that the noise values steer too.

    python scripts/loo_presets.py wid            # the WID car trials
    python scripts/loo_presets.py nsr            # the three phone drives
    python scripts/loo_presets.py wid --out scores.json   # and every grid point's scores
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import sys
import warnings
from pathlib import Path

import numpy as np

# a std 2x too small or too large misleads: a value whose RMS(z) leaves this band on a drive it
# is chosen on is not chosen
HONEST = (0.5, 1.5)
DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"
FAMILIES = {
    "wid": {"drives": {f"trial{n}": "wid-car-dev/trial" + n for n in ("02", "09", "10")}, "withhold": "20:20:50",
            "one_unit": True,
            "firsts": [5.0, 20.0, 35.0],
            "grid": {"nhc.std_m_s": [0.02, 0.05, 0.1], "drive.gnss_std_ned_m": [0.02, 0.05, 0.1],
                     "gnss.error_correlation_s": [0.0, 1.0, 5.0], "imu_noise.arw_deg_sqrt_h": [0.3, 1.0, 3.0],
                     "imu_noise.vrw_m_s_sqrt_h": [0.1, 0.3, 1.0]}},
    "nsr": {"drives": {"motorway": "nsr-phone-drives/20201104_091730", "short": "nsr-phone-drives/20201104_093418",
                       "city": "nsr-phone-drives/20201121_152755_city"}, "withhold": "10:20:60",
            "firsts": [5.0, 20.0, 35.0],
            "grid": {"imu_noise.arw_deg_sqrt_h": [3.0, 10.0, 30.0], "imu_noise.vrw_m_s_sqrt_h": [0.5, 2.0, 5.0],
                     "gnss.error_correlation_s": [0.0, 2.0, 10.0]}},
}


def overrides(keys, values) -> dict:
    out: dict = {}
    for k, v in zip(keys, values):
        sec, key = k.split(".")
        if key == "gnss_std_ned_m":
            v = [v, v, 2 * v]
        out.setdefault(sec, {})[key] = v
    return out


def cost(s: dict) -> float:
    c = s["consistency"]
    return (math.log(s["forward_mean_of_max_m"]) + math.log(s["smoothed_mean_of_max_m"])
            + sum(math.log(c[p]["rms_z"]) ** 2 for p in ("forward", "smoothed")))


def _score(task):
    """One grid point on one drive at one offset: the Score's table and points."""
    family, g, name, first = task
    from landnav.fleet.score import score
    from landnav.processing.pipeline import load
    fam = FAMILIES[family]
    length, _first, every = fam["withhold"].split(":")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        # read again each time: the reader applies the [drive] keys (the fixes' std)
        cfg, inputs = load(None, fmt=family, drive=DATA / fam["drives"][name], overrides=overrides(list(fam["grid"]), g))
        s = score(inputs, cfg, f"{length}:{first:g}:{every}")
    m = s.solution.meta.get("mounting") or {}
    return (g, name, first), (s.table, s.points, m.get("rpy_deg"), m.get("std_deg"))


def pooled(parts) -> dict:
    """The summary of several scores of one drive as one score: their windows numbered apart."""
    import pandas as pd
    from landnav.fleet.score import Score
    tables, points = [], []
    for k, (t, p, *_mounting) in enumerate(parts):
        tables.append(t.assign(window=t.window + 1000 * k))
        if p is not None:
            points.append(p.assign(window=p.window + 1000 * k))
    return Score(pd.concat(tables, ignore_index=True), None, pd.concat(points, ignore_index=True)).summary()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("family", choices=sorted(FAMILIES))
    ap.add_argument("--out", type=Path, default=None, help="JSON of every grid point's scores")
    ap.add_argument("--jobs", type=int, default=2, help="processes (default 2)")
    a = ap.parse_args()
    from multiprocessing import Pool
    fam = FAMILIES[a.family]
    keys = list(fam["grid"])
    grid = list(itertools.product(*fam["grid"].values()))
    names = list(fam["drives"])
    spec_first = float(fam["withhold"].split(":")[1])
    tasks = [(a.family, g, n, f) for g in grid for n in names for f in fam["firsts"]]
    with Pool(a.jobs) as pool:
        runs = dict(pool.imap_unordered(_score, tasks, chunksize=4))
    own: dict = {}      # the spec's own windows
    table: dict = {}    # the windows of every offset, pooled
    for g in grid:
        for n in names:
            s = pooled([runs[(g, n, spec_first)]])
            own[(g, n)] = s | {"cost": cost(s)}
            s = pooled([runs[(g, n, f)] for f in fam["firsts"]])
            table[(g, n)] = s | {"cost": cost(s)}

    def one_unit(g, on: list[str]) -> bool:
        """The drives' estimated mounting pitch and yaw agree within their stds (chi-square at
        99.9 %): where the family is one unit in one car, a value whose first pass turns one
        drive's mounting away from the others' is wrong however it scores."""
        from scipy.stats import chi2
        if not fam.get("one_unit"):
            return True
        m = [runs[(g, n, spec_first)][2:] for n in on]
        if any(r is None for r, _s in m):
            return False
        x2 = 0.0
        for k in (1, 2):
            y = np.array([r[k] for r, _s in m])
            w = 1.0 / np.array([s[k] for _r, s in m]) ** 2
            x2 += float(np.sum(w * (y - np.sum(w * y) / np.sum(w)) ** 2))
        return x2 < chi2.ppf(0.999, 2 * (len(on) - 1))

    def honest(g, on: list[str]) -> bool:
        """Every pass's RMS(z) on every drive chosen on (their windows pooled) within HONEST."""
        return all(HONEST[0] <= table[(g, n)]["consistency"][p]["rms_z"] <= HONEST[1]
                   for n in on for p in ("forward", "smoothed"))

    def best(on: list[str]):
        # the worst of the drives chosen on, not their mean: a value that helps one drive and
        # hurts another is not chosen; nor one whose std is dishonest on one of them, or that
        # turns one unit's mounting apart (if no value is left, the worst cost alone decides)
        ok = [g for g in grid if honest(g, on) and one_unit(g, on)] or grid
        return min(ok, key=lambda g: max(table[(g, n)]["cost"] for n in on))

    def row(s: dict) -> str:
        c = s["consistency"]
        return (f"{s['scored_windows']} | {s['forward_mean_of_max_m']:.2f} / {s['smoothed_mean_of_max_m']:.3f} | "
                f"{s['interpolation_mean_of_max_m']:.2f} | {c['forward']['rms_z']:.2f} / {c['smoothed']['rms_z']:.2f} | "
                f"{100 * c['forward']['z_within_2']:.0f} / {100 * c['smoothed']['z_within_2']:.0f} %")
    print(f"| left out | chosen on the others ({', '.join(keys)}) | windows | forward / smoothed (m) | interpolation (m) "
          "| RMS(z) forward / smoothed | within 2 forward / smoothed |")
    print("|---|---|---|---|---|---|---|")
    for n in names:
        g = best([m for m in names if m != n])
        v = ", ".join(f"{x:g}" for x in g)
        print(f"| {n}, {fam['withhold']} | {v} | {row(own[(g, n)])} |")
        print(f"| {n}, all offsets | {v} | {row(table[(g, n)])} |")
    g = best(names)
    print("\nchosen on all drives (the preset's values): " + ", ".join(f"{k} = {v:g}" for k, v in zip(keys, g)))
    if a.out:
        a.out.write_text(json.dumps([{"grid": dict(zip(keys, g)), "drive": n, "pooled": table[(g, n)], "spec": own[(g, n)]}
                                    for (g, n) in table], default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
