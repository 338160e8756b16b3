"""landnav's single-point solution on the phone's city drive (Stuttgart, the .nex raw log with
its own GPS and BeiDou ephemerides) against the phone's own fixes, GPS alone and GPS + BeiDou,
epoch by epoch and kinematic (one filter and smoother over the epochs).
No reference trajectory exists: the phone's fix is itself a few metres off (its Hor Acc is a
68 % radius; z here divides by both stds). Reads ../shared/data/nsr-phone-drives (MIT).

    python scripts/spp_phone.py
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pymap3d

from landnav.gnss import fixes as fx
from landnav.gnss import kinematic, spp
from landnav.io.nex import read_nex

DRIVE = Path(__file__).parents[2] / "shared" / "data" / "nsr-phone-drives" / "20201121_152755_city"


def _against_phone(fixes, phone, sow):
    g, _ = fx.positions(fixes, "spp")
    j = np.array([np.argmin(np.abs(sow - t)) for t in g.time_s])
    ok = np.abs(g.time_s - sow[j]) < 0.05
    n, e, _d = pymap3d.geodetic2ned(np.degrees(g.lat_rad), np.degrees(g.lon_rad), g.height_m, phone[j, 2], phone[j, 3],
                                    phone[j, 4])
    sigma_phone = phone[j, 7] / 1.515              # a 68 % radius of a circular normal: 1.515 sigma
    z = np.column_stack([n, e]) / np.sqrt(g.std_ned_m[:, :2] ** 2 + sigma_phone[:, None] ** 2)
    return {round(float(t)): (float(h), zz) for t, h, zz, o in zip(g.time_s, np.hypot(n, e), z, ok) if o}


def main() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        log = read_nex(DRIVE / "20201121_152755_GNSS_raw.nex")
    phone = np.genfromtxt(DRIVE / "20201121_152755_GNSS.csv", delimiter=";", skip_header=1)[:, :11]
    sow = (phone[:, 1] / 1e3 + 18 - 315964800) % 604800
    eph = log.navigation.ephemerides
    for smooth in (spp.smoothing.WINDOW_S, 0.0):
        print(f"\ncode Doppler-smoothed over {smooth:.0f} s" if smooth else "\ncode not smoothed")
        _table(log, eph, phone, sow, smooth)


def _table(log, eph, phone, sow, smooth: float) -> None:
    runs = {}
    for name, keep in (("GPS", np.char.startswith(eph.sat.astype(str), "G")), ("GPS + BeiDou", np.ones(len(eph), bool))):
        f, c = spp.solve(log.observations, eph.select(keep), log.navigation.klobuchar["GPS"], smooth_s=smooth)
        runs[name] = (_against_phone(f, phone, sow), c, f)
    if smooth:          # the kinematic solution smooths the code itself: once
        f, c = kinematic.solve(log.observations, eph, log.navigation.klobuchar["GPS"])
        runs["GPS + BeiDou, --kinematic"] = (_against_phone(f, phone, sow), c, f)
    common = sorted(set(runs["GPS"][0]) & set(runs["GPS + BeiDou"][0]))
    print(f"{len(log.observations.epochs())} raw epochs; the phone's own fixes: {len(phone)}")
    print("| solution | epochs solved | satellites a fix (median) | on the common epochs: median / RMS / 95 % (m) "
          "| all its epochs: RMS(z), within 2 |")
    print("|---|---|---|---|---|")
    for name, (d, c, f) in runs.items():
        h = np.array([d[t][0] for t in common])
        z = np.concatenate([d[t][1] for t in d])
        print(f"| {name} | {c['solved']} | {np.median([len(x.used) for x in f]):.0f} | {np.median(h):.1f} / "
              f"{np.sqrt(np.mean(h ** 2)):.1f} / {np.percentile(h, 95):.1f} | {np.sqrt(np.mean(z ** 2)):.2f}, "
              f"{100 * np.mean(np.abs(z) < 2):.0f} % |")
    extra = [runs["GPS + BeiDou"][0][t][0] for t in runs["GPS + BeiDou"][0] if t not in runs["GPS"][0]]
    print(f"epochs only GPS + BeiDou solves: {len(extra)}, median {np.median(extra):.1f} m, RMS "
          f"{np.sqrt(np.mean(np.square(extra))):.1f} m from the phone's fix")


if __name__ == "__main__":
    main()
