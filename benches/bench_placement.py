"""Batch by batch on three local clusters alive at once: one worker (both text threads), two
workers placed by the kernel (as `landnav batch` starts them) and two pinned to a core each
(`--pin`). Each round runs the 16-drive batch once on each, in an order rotated every round, so
that the pairs compared ran seconds apart: on a shared machine whose speed changes within the
minute, per-pair ratios spread less than the medians of benches/bench_batch.py's rounds,
whose cases run a minute apart. Caveat, found with it (2026-12-18): the cluster started last
ran faster in three of four runs (by 6-14 %, placement either way), so compare placements
with the clusters started in both orders.

Run: python3 benches/bench_placement.py [WORKDIR] [--rounds 15]. WORKDIR holds the fleet of
bench_batch.py (made there if missing). Reported: each case's median batch time, and per round
one worker's time over two workers' (both placements) and the kernel's over the pinned, each
as its median with quartiles. The idle clusters' periodic work (about 1 % of the two cores
each) shares the cores with the running one; it costs the two-worker batches more than the
one-worker batch, which leaves a core free, so the speed-ups read low rather than high.
"""

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from landnav.startup import prepare_process

prepare_process()

from landnav.fleet.batch import dask_client, run_batch  # noqa: E402
from landnav.fleet.manifest import read_manifest  # noqa: E402

from bench_batch import make_fleet  # noqa: E402


def quartiles(xs: list[float]) -> str:
    q = statistics.quantiles(xs, n=4)
    return f"median {q[1]:.3f} (quartiles {q[0]:.3f}-{q[2]:.3f})"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("workdir", nargs="?", type=Path, default=None)
    ap.add_argument("--rounds", type=int, default=15)
    a = ap.parse_args()
    rounds = a.rounds
    work = a.workdir or Path(tempfile.mkdtemp())
    work.mkdir(parents=True, exist_ok=True)
    if not (work / "fleet.toml").exists():
        make_fleet(work)
    drives = read_manifest(work / "fleet.toml")
    with dask_client(None, 1) as one, dask_client(None, 2) as kernel, dask_client(None, 2, pin=True) as pinned:
        clusters = {"one": one, "kernel": kernel, "pinned": pinned}
        for key, client in clusters.items():
            run_batch(drives[:4], work / f"placement_warm_{key}", client, force=True)   # imports on the workers
        times: dict = {k: [] for k in clusters}
        order = list(clusters)
        for _ in range(rounds):
            for key in order:
                t = time.perf_counter()
                table = run_batch(drives, work / f"placement_{key}", clusters[key], force=True)
                times[key].append(time.perf_counter() - t)
                assert (table.status == "ok").all()
            order = order[1:] + order[:1]
    med = {k: statistics.median(v) for k, v in times.items()}
    print(f"{len(drives)} drives, {rounds} rounds; batch medians: one worker {med['one']:.2f} s, two workers "
          f"placed by the kernel {med['kernel']:.2f} s, two pinned {med['pinned']:.2f} s")
    for key in ("kernel", "pinned"):
        r = [a / b for a, b in zip(times["one"], times[key])]
        print(f"one worker / two {key}, per round: {quartiles(r)}; at least 1.85x in {sum(x >= 1.85 for x in r)} of {rounds}")
    r = [a / b for a, b in zip(times["kernel"], times["pinned"])]
    print(f"kernel / pinned, per round: {quartiles(r)}; the kernel's placement faster in {sum(x < 1 for x in r)} of {rounds}")


if __name__ == "__main__":
    main()
