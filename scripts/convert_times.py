"""Wall-clock time of `landnav convert` and `landnav inspect` on an hour of 200 Hz IMU data in
each format (KF-GINS text, an F9R-style UBX log, a mapped CSV), and of `landnav mechanize` on
it file to file (initial state from the truth), each the median and the minimum of fresh
processes after a warm-up, as a user would run them (on a shared machine the minimum is the
cost of the work itself; the median adds what else ran). Writing the UBX hour takes about two minutes (pyubx2).

    python scripts/convert_times.py [--runs 3]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

NOISE = "\n".join(f"{k} = 1" for k in ("arw_deg_sqrt_h", "vrw_m_s_sqrt_h", "gyro_bias_std_deg_h", "accel_bias_std_mgal",
                                        "gyro_scale_std_ppm", "accel_scale_std_ppm"))


def wall(args: list[str], runs: int) -> tuple[float, float]:
    """Median wall time of ``landnav ARGS`` after one warm-up run, with Python's bytecode cache on
    as on a user's machine (some sandboxes set PYTHONDONTWRITEBYTECODE: every import compiles).
    An ``--out`` file is removed before each run: a conversion writes a new file (replacing an
    old one of 100 MB adds its unlink, 0.05-0.15 s here, to the rename)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    out = Path(args[args.index("--out") + 1]) if "--out" in args else None
    times = []
    for k in range(runs + 1):
        if out is not None:
            out.unlink(missing_ok=True)
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "landnav", *args], capture_output=True, check=True, env=env)
        if k:
            times.append(time.perf_counter() - t)
    return statistics.median(times), min(times)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=3)
    a = ap.parse_args()
    import pandas as pd

    from landnav import sim
    from landnav.io import write_imu, write_nav
    from landnav.io.ubx import write_ubx
    s = sim.simulate("static", "mems-automotive", 1, duration_s=3600.0)
    with tempfile.TemporaryDirectory() as d:
        p = Path(d)
        write_imu(p / "imu.txt", s.imu)
        write_nav(p / "truth.nav", s.truth)
        write_ubx(p / "hour.ubx", s.gnss, s.info["week"], s.imu, accel_lag_s=0.005)
        rate = s.imu.dt_s[:, None]
        w, f = s.imu.dtheta_b / rate, s.imu.dv_b / rate
        pd.DataFrame({"t": s.imu.time_s, **{f"g{a}": w[:, i] for i, a in enumerate("xyz")},
                      **{f"a{a}": f[:, i] for i, a in enumerate("xyz")}}).to_csv(p / "hour.csv", index=False,
                                                                                  float_format="%.9g")
        (p / "csv.toml").write_text('[input]\nimu_format = "csv"\n[imu_columns]\ntime = "t"\n'
                                    'time_epoch = "gps_week_seconds"\ngyro = ["gx", "gy", "gz"]\n'
                                    f'accel = ["ax", "ay", "az"]\n[imu_noise]\n{NOISE}\n')
        out = str(p / "out")
        rows = [("KF-GINS text", wall(["convert", str(p / "imu.txt"), "--kind", "imu", "--out", out], a.runs),
                 wall(["inspect", str(p / "imu.txt")], a.runs)),
                ("F9R-style UBX", wall(["convert", str(p / "hour.ubx"), "--kind", "imu", "--out", out], a.runs),
                 wall(["inspect", str(p / "hour.ubx")], a.runs)),
                ("mapped CSV", wall(["convert", str(p / "hour.csv"), "--kind", "imu", "--out", out, "--config",
                                     str(p / "csv.toml")], a.runs), None)]
        mech = wall(["mechanize", "--imu", str(p / "imu.txt"), "--init-from", str(p / "truth.nav"), "--out",
                     str(p / "ins")], a.runs)
    def both(x: tuple[float, float]) -> str:
        return f"{x[0]:.2f} s (min {x[1]:.2f} s)"
    for name, c, i in rows:
        print(f"{name}: convert {both(c)}" + ("" if i is None else f", inspect {both(i)}"))
    print(f"mechanize, {len(s.imu)} epochs file to file: {both(mech)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
