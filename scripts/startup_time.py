"""How long `landnav process` takes to reach its work: the time from the interpreter's start to
the first byte of input it reads (the imports, the configuration, the command line), and how
long `landnav --help` takes in all, each the median of several runs in fresh interpreters.

    python scripts/startup_time.py [--runs 7]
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

HOOK = """
import runpy, sys, time
t0 = float(sys.argv.pop(1))
inputs = sys.argv.pop(1)
seen = []
def first_open(event, args):
    # every way of reading a file (open, Path.read_bytes, a mapping of an opened file) opens it
    # first: the first open of a file of the run's input folder is the first read
    if event == "open" and not seen and isinstance(args[0], str) and args[0].startswith(inputs):
        seen.append(1)
        print(f"FIRST_READ {time.time() - t0:.4f} {args[0]}", file=sys.stderr, flush=True)
sys.addaudithook(first_open)
sys.argv = ["landnav"] + sys.argv[1:]
runpy.run_module("landnav", run_name="__main__")
"""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=7)
    a = ap.parse_args()
    from landnav import sim
    from landnav.demo import demo_config_text
    with tempfile.TemporaryDirectory() as d:
        s = sim.simulate("straight", "mems-automotive", 1, rate_hz=100.0)
        sim.write(s, Path(d) / "data")
        cfg = Path(d) / "config.toml"
        cfg.write_text(demo_config_text(sim.GRADES["mems-automotive"], s.info["week"]).replace("imu_rate_hz = 200", "imu_rate_hz = 100"))
        reach, helps = [], []
        # Python's bytecode cache on, as on a user's machine (a sandbox may set PYTHONDONTWRITEBYTECODE)
        env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
        subprocess.run([sys.executable, "-m", "landnav", "--help"], capture_output=True, check=True, env=env)
        for _ in range(a.runs):
            r = subprocess.run([sys.executable, "-c", HOOK, repr(time.time()), d, "process", "--config", str(cfg), "--out",
                                str(Path(d) / "out")], capture_output=True, text=True, check=True, env=env)
            reach.append(float(next(x.split()[1] for x in r.stderr.splitlines() if x.startswith("FIRST_READ"))))
            t = time.perf_counter()
            subprocess.run([sys.executable, "-m", "landnav", "--help"], capture_output=True, check=True, env=env)
            helps.append(time.perf_counter() - t)
    print(f"landnav process reaches its first read after {statistics.median(reach):.2f} s "
          f"(median of {a.runs}; min {min(reach):.2f} s); landnav --help takes {statistics.median(helps):.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
