"""Days of driving: `landnav process` over simulated drives of 1, 3 and 6 hours (the `long`
scenario, 200 Hz IMU, 1 Hz GNSS, KF-GINS text files, forward + RTS, every output written at the
5 Hz epochs), streamed (`processing.stream = "on"`) and whole (`"off"`, up to --whole-up-to
hours): wall time, CPU time and peak RSS of each fresh process (wait4), and the time per hour of
driving, whose constancy is the linear scaling.

    python scripts/long_drive_times.py [--hours 1,3,6] [--whole-up-to 3] [--runs 1] [--data DIR]

The drives are simulated once into --data (default: a temporary folder; 6 h is 1.4 GB of text)
by a child process, so the measured processes start alike.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from process_times import run  # noqa: E402


def drive(data: Path, hours: float) -> Path:
    """The folder of a simulated drive of ``hours`` with its configurations (simulated once)."""
    from landnav import sim
    from landnav.demo import demo_config_text
    d = data / f"h{hours:g}"
    if not (d / "data" / "scenario.json").exists():
        run(["simulate", "--out", "data", "--scenario", "long", "--duration", str(hours * 3600),
             "--grade", "mems-automotive"], _mkdir(d))
    week = json.loads((d / "data" / "scenario.json").read_text())["week"]
    base = demo_config_text(sim.GRADES["mems-automotive"], week)
    for mode in ("on", "off"):
        (d / f"{mode}.toml").write_text(base + f'\n[processing]\nstream = "{mode}"\n')
    return d


def _mkdir(p: Path) -> Path:
    p.mkdir(parents=True, exist_ok=True)
    return p


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--hours", default="1,3,6")
    ap.add_argument("--whole-up-to", type=float, default=3.0, help="run the whole (unstreamed) path up to these hours")
    ap.add_argument("--runs", type=int, default=1)
    ap.add_argument("--data", type=Path, default=None)
    a = ap.parse_args()
    hours = [float(h) for h in a.hours.split(",")]
    tmp = None
    if a.data is None:
        tmp = tempfile.TemporaryDirectory()
        a.data = Path(tmp.name)
    rows = []
    for h in hours:
        d = drive(a.data, h)
        span = json.loads((d / "data" / "scenario.json").read_text())["duration_s"]
        for mode in ("on", "off"):
            if mode == "off" and h > a.whole_up_to:
                continue
            r = [run(["process", "--config", f"{mode}.toml", "--out", f"out_{mode}"], d) for _ in range(a.runs)]
            wall, cpu, rss = (statistics.median(x[i] for x in r) for i in range(3))
            rows.append((h, mode, wall, cpu, rss))
            print(f"{h:g} h ({span:.0f} s, {span * 200:.3g} IMU records), stream {mode}: {wall:.2f} s wall, {cpu:.2f} s CPU, "
                  f"{rss:.2f} GiB peak; {wall / h:.2f} s wall per hour of driving", flush=True)
    on = [r for r in rows if r[1] == "on"]
    if len(on) > 1:
        first, last = on[0], on[-1]
        print(f"streamed: {last[0]:g} h took {last[2] / first[2]:.2f}x the wall time of {first[0]:g} h "
              f"(linear: {last[0] / first[0]:.2f}x), peak RSS {first[4]:.2f} -> {last[4]:.2f} GiB")
    if tmp is not None:
        tmp.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
