"""The single-point solution epoch by epoch and kinematic (``landnav spp --kinematic``) on the
simulator's city canyon (docs/real-drives.md, "Single-point fixes from raw GNSS"): the simulated
city drive, a street 20 m wide between 30 m buildings from its first minute to its last, half
the blocked satellites received reflected, at two seeds of the raw GNSS; against the
simulator's antenna.

    python scripts/spp_canyon.py
    python scripts/spp_canyon.py --carrier    # with the carrier phase and its loss-of-lock flags
"""

from __future__ import annotations

import numpy as np
import pymap3d

from landnav import sim
from landnav.gnss import fixes as fx
from landnav.gnss import kinematic, spp
from landnav.gnss.geometry import C_M_S
from landnav.sim import raw_gnss as rg


def _row(fixes, raw) -> str:
    tags = raw.epoch_gps_s + raw.clock_m / C_M_S           # the receiver's tags, as the fixes carry them
    k = np.array([int(np.argmin(np.abs(tags - f.time_s))) for f in fixes])
    true = raw.antenna_ecef_m[k]
    lat, lon, _h = pymap3d.ecef2geodetic(*true.T, deg=False)
    R = fx.c_en(lat, lon)
    ned = np.einsum("nij,nj->ni", R, np.array([f.ecef_m for f in fixes]) - true)
    cov = np.einsum("nij,njk,nlk->nil", R, np.array([f.cov_m2 for f in fixes]), R)
    h = np.hypot(ned[:, 0], ned[:, 1])
    z = ned[:, :2] / np.sqrt(np.einsum("nii->ni", cov)[:, :2])
    return (f"{len(fixes)} / {len(raw.epoch_gps_s)} | {np.sqrt(np.mean(h ** 2)):.2f} | {np.percentile(h, 95):.2f} | "
            f"{100 * np.mean(h <= 10):.0f} % | {np.sqrt(np.mean(z ** 2)):.2f}")


def main(carrier: bool = False) -> None:
    print("| seed | solution | epochs solved | horizontal RMS (m) | 95 % (m) | within 10 m | RMS(z), N and E |")
    print("|---|---|---|---|---|---|---|")
    for seed in (1, 2):
        s = sim.simulate("city", "mems-automotive", 1, lever_arm_b_m=(0.0, 0.0, -1.0))
        span = s.truth.time_s[-1] - s.truth.time_s[0]
        s, raw, eph = sim.with_raw_gnss(s, "GEC", [rg.city_canyon(60.0, span - 60.0)], seed=seed, carrier=carrier)
        for name, solve in (("per epoch", spp.solve), ("kinematic", kinematic.solve)):
            f, _c = solve(raw.observations, eph, rg.KLOBUCHAR)
            print(f"| {seed} | {name} | {_row(f, raw)} |")


if __name__ == "__main__":
    import sys
    main("--carrier" in sys.argv[1:])
