"""landnav's single-point solution on the UrbanNav Hong Kong drive (u-blox, GPS + BeiDou, a deep
urban canyon) against its reference, beside RTKLIB's figures on the same 485 s that the data's
SOURCE.md records. Reads ../shared/data/urbannav-tst-dev (not shipped: its licence is unconfirmed).

    python scripts/spp_city.py

Nothing here was tuned on this drive: the weights, mask and test are those of
landnav.gnss.spp's docstring, and the kinematic solution's models those of
landnav.gnss.kinematic's, all chosen before it was run.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pymap3d

from landnav.gnss import kinematic, spp
from landnav.gnss.fixes import c_en
from landnav.io.rinex_nav import read_rinex_nav
from landnav.io.rinex_obs import read_rinex_obs

DATA = Path(__file__).parents[2] / "shared" / "data" / "urbannav-tst-dev"
RTKLIB = [("GPS + BeiDou, chi-square (default)", "140 / 485", 8.1, 16.0, 13.8),
          ("GPS + BeiDou, + RAIM fault exclusion", "198 / 485", 10.3, 23.7, 17.1),
          ("GPS + BeiDou, every least-squares fix kept", "485 / 485", 24.0, 44.2, 59.8)]


def _evaluate(fixes, gt, gt_t, v_gt):
    """Per fix inside the reference's span: horizontal error, down error, the N and E errors over
    their std, the velocity's horizontal error and its z, the horizontal std."""
    h, v, z, dv, zv, sd = [], [], [], [], [], []
    for f in fixes:
        k = np.flatnonzero(np.abs(gt_t - f.time_s) < 0.01)
        if not len(k):
            continue
        lat, lon, hgt = pymap3d.ecef2geodetic(*f.ecef_m, deg=False)
        n, e, d = pymap3d.geodetic2ned(np.degrees(lat), np.degrees(lon), hgt, gt[k[0], 2], gt[k[0], 3], gt[k[0], 4])
        R = c_en(np.asarray(lat), np.asarray(lon))
        C = R @ f.cov_m2 @ R.T
        h.append(np.hypot(n, e))
        sd.append(np.sqrt(C[0, 0] + C[1, 1]))
        v.append(d)
        if np.isfinite(f.velocity_m_s).all():
            ev = R @ f.velocity_m_s - v_gt[k[0]]
            dv.append(np.hypot(*ev[:2]))
            zv += list(ev[:2] / np.sqrt(np.diag(R @ f.velocity_cov @ R.T)[:2]))
        z += [n / np.sqrt(C[0, 0]), e / np.sqrt(C[1, 1])]
    return tuple(map(np.asarray, (h, v, z, dv, zv, sd)))


def main() -> None:
    obs = read_rinex_obs(DATA / "COM3_190428_124409.obs")
    nav = read_rinex_nav(DATA / "hksc1180.19n", DATA / "hksc1180.19b")
    args = (obs, nav.ephemerides, nav.klobuchar.get("GPS"), obs.approx_position_ecef_m)
    fixes, counts = spp.solve(*args)
    plain, _c = spp.solve(*args, smooth_s=0.0)
    kin, kc = kinematic.solve(*args)
    gt = np.loadtxt(DATA / "groundTruth_TST.csv", delimiter=",")
    gt_t = gt[:, 0] * 604800 + gt[:, 1]
    ned = np.column_stack(pymap3d.geodetic2ned(gt[:, 2], gt[:, 3], gt[:, 4], gt[0, 2], gt[0, 3], gt[0, 4]))
    v_gt = np.gradient(ned, gt_t, axis=0)            # the reference's velocity, central differences at 1 Hz
    h, v, z, dv, zv, sd = _evaluate(fixes, gt, gt_t, v_gt)
    hk, vk, zk, dvk, zvk, _sdk = _evaluate(kin, gt, gt_t, v_gt)
    print(f"whole drive: {counts['solved']} of {counts['epochs']} epochs solved; {counts['satellites_used']} satellites "
          f"used, {counts['satellites_excluded']} excluded; kinematic: {kc['solved']} solved in {kc['tracks']} "
          f"track(s), {kc['clock_steps']} receiver clock steps")
    print("| solution | epochs solved | horizontal RMS (m) | 95 % (m) | within 10 m | vertical RMS (m) |")
    print("|---|---|---|---|---|---|")
    for name, hh, vv in (("landnav per epoch (GPS + BeiDou, C/N0 weights, chi-square exclusion)", h, v),
                         ("landnav --kinematic (one filter and smoother over the epochs)", hk, vk)):
        print(f"| {name} | {len(hh)} / 485 | {np.sqrt(np.mean(hh ** 2)):.1f} | {np.percentile(hh, 95):.1f} "
              f"| {100 * np.mean(hh <= 10):.0f} % | {np.sqrt(np.mean(vv ** 2)):.1f} |")
    for row in RTKLIB:
        print(f"| RTKLIB 2.4.3 b34, {row[0]} | {row[1]} | {row[2]} | {row[3]} | | {row[4]} |")
    # at RTKLIB's availability: landnav's fixes with the smallest horizontal std it states (no truth used)
    order = np.argsort(sd)
    print("\nAt equal availability, landnav's per-epoch fixes ranked by their own horizontal std:")
    print("| epochs kept | landnav horizontal RMS (m) | 95 % (m) | RTKLIB at that availability |")
    print("|---|---|---|---|")
    for m, rtk in ((140, "8.1 / 16.0 (chi-square)"), (198, "10.3 / 23.7 (RAIM)")):
        sel = h[order[:m]]
        print(f"| {m} | {np.sqrt(np.mean(sel ** 2)):.1f} | {np.percentile(sel, 95):.1f} | {rtk} |")
    for name, d_v, z_v, zz in (("per epoch", dv, zv, z), ("kinematic", dvk, zvk, zk)):
        print(f"{name}: Doppler velocity at {len(d_v)} fixes: horizontal error median {np.median(d_v):.2f} m/s, RMS "
              f"{np.sqrt(np.mean(d_v ** 2)):.2f} m/s (against the reference differenced); RMS(z) "
              f"{np.sqrt(np.mean(np.square(z_v))):.2f}, |z| < 2 in {100 * np.mean(np.abs(z_v) < 2):.0f} %; position "
              f"consistency: RMS(z) {np.sqrt(np.mean(zz ** 2)):.2f} (honest: near 1), |z| < 2 in "
              f"{100 * np.mean(np.abs(zz) < 2):.0f} %")
    hp = _evaluate(plain, gt, gt_t, v_gt)[0]
    print(f"per epoch without the Doppler smoothing: {len(hp)} fixes, horizontal RMS {np.sqrt(np.mean(np.square(hp))):.1f} m")


if __name__ == "__main__":
    main()
