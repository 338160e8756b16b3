"""Wall time, CPU time and peak memory of `landnav process` over the simulated hour (the `long`
scenario, 200 Hz IMU, 1 Hz GNSS, KF-GINS text files), forward + RTS with every output written:
at the 5 Hz covariance epochs and at the IMU rate (`--rate imu`), the two alternating in fresh
processes (a noisy machine then slows both alike), the median and the minimum of the runs after
a warm-up (on a shared machine the minimum is the cost of the work itself; the median adds what
else ran).

    python scripts/process_times.py [--runs 5]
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


def run(args: list[str], cwd: Path, env_extra: dict[str, str] | None = None) -> tuple[float, float, float]:
    """(wall s, CPU s, peak RSS GiB) of one `landnav ARGS`, measured from the child itself
    (wait4's rusage: that process only), with Python's bytecode cache on as on a user's machine;
    `env_extra`: variables set for the child."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"} | (env_extra or {})
    t = time.perf_counter()
    p = subprocess.Popen([sys.executable, "-m", "landnav", *args], cwd=cwd, env=env,
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _pid, status, ru = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t
    err = p.stderr.read().decode() if p.stderr else ""
    if status != 0:
        raise SystemExit(f"landnav {' '.join(args)} failed:\n{err}")
    return wall, ru.ru_utime + ru.ru_stime, ru.ru_maxrss / 2**20


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=5)
    a = ap.parse_args()
    from landnav import sim
    from landnav.demo import demo_config_text
    with tempfile.TemporaryDirectory() as d:
        p = Path(d)
        # simulated in a child: a child's peak RSS counts the parent's memory at its start
        run(["simulate", "--out", "data", "--scenario", "long", "--grade", "mems-automotive"], p)
        week = json.loads((p / "data" / "scenario.json").read_text())["week"]
        records = sum(1 for line in (p / "data" / "imu.txt").open() if not line.startswith("#"))
        (p / "cfg.toml").write_text(demo_config_text(sim.GRADES["mems-automotive"], week))
        cases: dict[str, list] = {"5 Hz epochs": [], "IMU rate": []}
        extra = {"5 Hz epochs": ("o5", []), "IMU rate": ("oi", ["--rate", "imu"])}
        for k in range(a.runs + 1):
            for name, (out, more) in extra.items():
                shutil.rmtree(p / out, ignore_errors=True)   # a fresh folder, as a first run has
                r = run(["process", "--config", "cfg.toml", "--out", out, *more], p)
                if k:
                    cases[name].append(r)
        size = sum(f.stat().st_size for f in (p / "oi").iterdir()) / 1e6
    for stat in (statistics.median, min):
        v = {n: [stat(x[i] for x in r) for i in range(3)] for n, r in cases.items()}
        for n, (w, c, m) in v.items():
            print(f"{stat.__name__} {n}: {w:.2f} s wall, {c:.2f} s CPU, {m:.2f} GiB peak")
        (w5, c5, _), (wi, ci, _) = v["5 Hz epochs"], v["IMU rate"]
        print(f"{stat.__name__}: IMU-rate output adds {100 * (wi / w5 - 1):.0f} % wall, {100 * (ci / c5 - 1):.0f} % CPU "
              f"({records} IMU records, the results folder {size:.0f} MB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
