"""`landnav process` against KF-GINS on the same files in the same run: CPU time (user +
system, wait4 of each fresh process) over the simulated hour (the `long` scenario, 200 Hz IMU,
1 Hz GNSS, KF-GINS text files), the two programs alternating, each given the same KF-GINS YAML
(initial state from the truth, the grade's noise in KF-GINS's units). landnav runs forward +
RTS and writes its folder at the 5 Hz epochs; KF-GINS runs forward only and writes its three
files at every IMU record (its design).

KF-GINS is GPL and not part of landnav: build it from its public source,

    git clone https://github.com/i2Nav-WHU/KF-GINS && cd KF-GINS
    mkdir build && cd build && cmake .. -DCMAKE_BUILD_TYPE=Release && make -j2   # -> ../bin/KF-GINS

then

    python scripts/kfgins_compare.py --kf-gins /path/to/KF-GINS/bin/KF-GINS [--runs 3] [--data DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from process_times import run  # noqa: E402

YAML = """# KF-GINS's layout; values for the simulated mems-automotive hour
imupath: "{imu}"
gnsspath: "{gnss}"
outputpath: "{out}"
imudatalen: 7
imudatarate: 200
starttime: {start}
endtime: -1
initpos: [ {lat:.12f}, {lon:.12f}, {h:.4f} ]
initvel: [ {vn:.6f}, {ve:.6f}, {vd:.6f} ]
initatt: [ {roll:.6f}, {pitch:.6f}, {yaw:.6f} ]
initgyrbias: [ 0, 0, 0 ]
initaccbias: [ 0, 0, 0 ]
initgyrscale: [ 0, 0, 0 ]
initaccscale: [ 0, 0, 0 ]
initposstd: [ 0.5, 0.5, 1.0 ]
initvelstd: [ 0.05, 0.05, 0.05 ]
initattstd: [ 0.5, 0.5, 1.0 ]
imunoise:
  arw: {arw}
  vrw: {vrw}
  gbstd: {gb}
  abstd: {ab}
  gsstd: {gs}
  asstd: {as_}
  corrtime: {corr}
antlever: [ 0.0, 0.0, -1.0 ]
"""


def external(cmd: list[str], cwd: Path) -> tuple[float, float]:
    """(wall s, CPU s) of a program that is not landnav."""
    t = time.perf_counter()
    p = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _pid, status, ru = os.wait4(p.pid, 0)
    if status != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{p.stderr.read().decode() if p.stderr else ''}")
    return time.perf_counter() - t, ru.ru_utime + ru.ru_stime


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--kf-gins", type=Path, required=True, help="the KF-GINS executable you built")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--data", type=Path, default=None, help="keep the simulated hour here (default: temporary)")
    a = ap.parse_args()
    if not a.kf_gins.is_file():
        raise SystemExit(f"{a.kf_gins}: not found (see this script's docstring for how to build KF-GINS)")
    import numpy as np

    from landnav import sim
    from landnav.config import config_for_grade
    from landnav.io import read_nav
    tmp = tempfile.TemporaryDirectory() if a.data is None else None
    d = Path(tmp.name) if tmp else a.data
    if not (d / "data" / "scenario.json").exists():
        run(["simulate", "--out", "data", "--scenario", "long", "--grade", "mems-automotive"], d)
    t0 = read_nav(d / "data" / "truth.nav", until_s=0.0).state(0)
    n = config_for_grade(sim.GRADES["mems-automotive"], (0.0, 0.0, -1.0)).values["imu_noise"]
    for who in ("landnav", "kfgins"):
        (d / f"out_{who}").mkdir(exist_ok=True)
        (d / f"{who}.yaml").write_text(YAML.format(
            imu=d / "data" / "imu.txt", gnss=d / "data" / "gnss.txt", out=d / f"out_{who}", start=t0.time_s,
            lat=np.degrees(t0.lat_rad), lon=np.degrees(t0.lon_rad), h=t0.height_m, vn=t0.v_n[0], ve=t0.v_n[1],
            vd=t0.v_n[2], roll=np.degrees(t0.rpy_rad[0]), pitch=np.degrees(t0.rpy_rad[1]), yaw=np.degrees(t0.rpy_rad[2]),
            arw=n["arw_deg_sqrt_h"], vrw=n["vrw_m_s_sqrt_h"], gb=n["gyro_bias_std_deg_h"], ab=n["accel_bias_std_mgal"],
            gs=n["gyro_scale_std_ppm"], as_=n["accel_scale_std_ppm"], corr=n["corr_time_h"]))
    # landnav as it starts by default (text parsed and written on every core) and held to one
    # thread as KF-GINS runs: on a machine whose second core is slow or shared, the threads buy
    # little wall time for their CPU time
    times: dict[str, list[tuple[float, float]]] = {"landnav": [], "landnav_1_thread": [], "kfgins": []}
    for k in range(a.runs + 1):                  # the first round warms the caches
        for who, env in (("landnav", {}), ("landnav_1_thread", {"LANDNAV_THREADS": "1"})):
            shutil.rmtree(d / "out_landnav", ignore_errors=True)
            w, c, _rss = run(["process", "--config", "landnav.yaml", "--out", "out_landnav"], d, env)
            if k:
                times[who].append((w, c))
        kw, kc = external([str(a.kf_gins.resolve()), "kfgins.yaml"], d)
        if k:
            times["kfgins"].append((kw, kc))
    summary = {}
    for who, r in times.items():
        summary[who] = {"wall_s": statistics.median(x[0] for x in r), "cpu_s": statistics.median(x[1] for x in r)}
        print(f"{who}: {summary[who]['wall_s']:.2f} s wall, {summary[who]['cpu_s']:.2f} s CPU (median of {a.runs})")
    for who in ("landnav", "landnav_1_thread"):
        ratio = summary["kfgins"]["cpu_s"] / summary[who]["cpu_s"]
        summary[who]["kfgins_cpu_ratio"] = ratio
        print(f"KF-GINS used {ratio:.1f}x the CPU time of {who} (the issue asks at least 12x)")
    # the same files, two filters: their errors against the simulator's truth
    from landnav.evaluate import compare, summary as error_summary
    truth = read_nav(d / "data" / "truth.nav")
    for who, nav in (("KF-GINS forward (every IMU record)", d / "out_kfgins" / "KF_GINS_Navresult.nav"),
                     ("landnav forward (5 Hz)", d / "out_landnav" / "forward.nav"),
                     ("landnav smoothed (5 Hz)", d / "out_landnav" / "smoothed.nav")):
        e = error_summary(compare(read_nav(nav), truth))
        summary[who] = e
        print(f"{who}: horizontal RMS {e['horizontal_m']['rms']:.3f} m (max {e['horizontal_m']['max']:.3f} m), "
              f"vertical RMS {e['vertical_m']['rms']:.3f} m, yaw RMS {e['yaw_deg']['rms']:.4f} deg")
    print(json.dumps(summary))
    if tmp:
        tmp.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
