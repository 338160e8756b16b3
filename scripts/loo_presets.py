"""Leave-one-drive-out choice of the presets' tuned values, and the scores of the drives each
choice was not made on.

For every value of a small grid (the noise and constraint values a preset tunes), every drive
of the preset's family in ``../shared/data`` is scored by withholding its own fixes
(``landnav score``). For each drive the grid value is chosen on the *other* drives and the
left-out drive's scores with that value are reported: out of sample. The cost of a drive is scale-free, so that drives of different size weigh alike:

    log(forward mean of window max) + log(smoothed mean of window max)
        + sum over both passes of log(RMS(z))^2

(accuracy, and a std that is neither too small nor too large: RMS(z) 2 or 0.5 cost as much as
an error 1.6 times larger). A value is chosen by the worst cost over the drives it is chosen
on (a value that helps one drive and hurts another is not chosen); the value the preset ships
is the one chosen on all the drives.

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

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"
FAMILIES = {
    "wid": {"drives": {f"trial{n}": "wid-car-dev/trial" + n for n in ("02", "09", "10")}, "withhold": "20:20:50",
            "grid": {"nhc.std_m_s": [0.02, 0.05, 0.1], "drive.gnss_std_ned_m": [0.02, 0.05, 0.1],
                     "gnss.error_correlation_s": [0.0, 1.0, 5.0], "imu_noise.arw_deg_sqrt_h": [0.3, 1.0, 3.0],
                     "imu_noise.vrw_m_s_sqrt_h": [0.1, 0.3, 1.0]}},
    "nsr": {"drives": {"motorway": "nsr-phone-drives/20201104_091730", "short": "nsr-phone-drives/20201104_093418",
                       "city": "nsr-phone-drives/20201121_152755_city"}, "withhold": "10:20:60",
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


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("family", choices=sorted(FAMILIES))
    ap.add_argument("--out", type=Path, default=None, help="JSON of every grid point's scores")
    a = ap.parse_args()
    from landnav.fleet.score import score
    from landnav.processing.pipeline import load
    fam = FAMILIES[a.family]
    keys = list(fam["grid"])
    grid = list(itertools.product(*fam["grid"].values()))
    table: dict = {}
    for g in grid:
        for n, p in fam["drives"].items():
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                # read again each time: the reader applies the [drive] keys (the fixes' std)
                cfg, inputs = load(None, fmt=a.family, drive=DATA / p, overrides=overrides(keys, g))
                s = score(inputs, cfg, fam["withhold"]).summary()
            table[(g, n)] = s | {"cost": cost(s)}
    names = list(fam["drives"])

    def best(on: list[str]):
        # the worst of the drives chosen on, not their mean: a value that helps one drive and
        # hurts another is not chosen
        return min(grid, key=lambda g: max(table[(g, n)]["cost"] for n in on))
    print(f"| left out | chosen on the others ({', '.join(keys)}) | forward (m) | smoothed (m) | interpolation (m) "
          "| RMS(z) forward / smoothed | within 2 forward / smoothed |")
    print("|---|---|---|---|---|---|---|")
    for n in names:
        g = best([m for m in names if m != n])
        s = table[(g, n)]
        c = s["consistency"]
        print(f"| {n} | {', '.join(f'{v:g}' for v in g)} | {s['forward_mean_of_max_m']:.2f} | "
              f"{s['smoothed_mean_of_max_m']:.3f} | {s['interpolation_mean_of_max_m']:.2f} | "
              f"{c['forward']['rms_z']:.2f} / {c['smoothed']['rms_z']:.2f} | "
              f"{100 * c['forward']['z_within_2']:.0f} / {100 * c['smoothed']['z_within_2']:.0f} % |")
    g = best(names)
    print("\nchosen on all drives (the preset's values): " + ", ".join(f"{k} = {v:g}" for k, v in zip(keys, g)))
    if a.out:
        a.out.write_text(json.dumps([{"grid": dict(zip(keys, g)), "drive": n, **s} for (g, n), s in table.items()],
                                    default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
