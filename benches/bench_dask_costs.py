"""What a batch pays Dask, drives aside: 16 tasks that do nothing but return a drive's summary
row, on the two-worker LocalCluster that `landnav batch` starts on two cores.

Run: python3 benches/bench_dask_costs.py [--rounds 30]. Per batch (medians of alternating
rounds): its wall time from the map to the rows in hand, the one gather's share of it, and
the CPU time of the main process (scheduler, client, nannies) and of the two workers; each
with the rows returned as dicts (as before 2026-12-18) and packed (fleet/collect.py's
`packed`). Then how long the first task waits after the map on an idle client, and what the
idle cluster costs a second. In a batch of real drives these costs come on top of the drives'
own time: the wait for the first task and the gather's at the end in wall time, the CPU on
the cores the drives run on.
"""

import argparse
import pickle
import statistics
import time

from landnav.startup import prepare_process

prepare_process()

import distributed  # noqa: E402
import psutil  # noqa: E402  (Dask's own dependency)

from landnav.fleet.batch import dask_client  # noqa: E402
from landnav.fleet.collect import collect, packed  # noqa: E402

N = 16
# a summary row as run_drive returns it for the benchmark's drives (fleet/batch.py)
ROW = {"drive": "d00", "status": "ok", "error": "", "start_s": 345601.0, "span_s": 619.0,
       "distance_m": 5535.598867134007, "updates_used": 4289, "updates_rejected": 0, "gnss_aided_fraction": 1.0,
       "forward_hstd_median_m": 0.29081165912034834, "forward_hstd_max_m": 1.4142265945988126,
       "smoothed_hstd_median_m": 0.11855852858724847, "smoothed_hstd_max_m": 0.13220096576721596,
       "wall_s": 0.15558648000114772}


def row(drive: dict, out: str) -> dict:
    return dict(ROW, drive=drive["name"])


def started(_i: int) -> float:
    return time.time()


def cpu(procs) -> list[float]:
    return [sum(p.cpu_times()[:2]) for p in procs]


def batch(client, procs, how: str, r: int) -> tuple[float, float, float, float]:
    """(wall, gather, main CPU, workers' CPU) of one batch of N tasks returning rows ``how``."""
    drives = [{"name": f"d{i:02d}"} for i in range(N)]
    keys = [(f"costs-{how}-{r}", d["name"]) for d in drives]
    c0, t0 = cpu(procs), time.perf_counter()
    if how == "packed":
        futs = client.map(packed, [row] * N, drives, ["/out"] * N, key=keys, pure=False)
    else:
        futs = client.map(row, drives, ["/out"] * N, key=keys, pure=False)
    for _ in distributed.as_completed(futs):
        pass
    t1 = time.perf_counter()
    got = collect(client, futs)[0] if how == "packed" else client.gather(futs)
    t2, c1 = time.perf_counter(), cpu(procs)
    assert got == [dict(ROW, drive=d["name"]) for d in drives]
    return t2 - t0, t2 - t1, c1[0] - c0[0], sum(c1[1:]) - sum(c0[1:])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rounds", type=int, default=30)
    rounds = ap.parse_args().rounds
    with dask_client(None, 2) as client:
        procs = [psutil.Process()] + psutil.Process().children(recursive=True)   # nannies, workers
        for how in ("dict", "packed"):
            batch(client, procs, how, -1)   # the workers import and connect
        res: dict = {"dict": [], "packed": []}
        waits = []
        for r in range(rounds):
            for how in res:
                time.sleep(0.05)   # a batch starts on an idle client, as `landnav batch` does
                res[how].append(batch(client, procs, how, r))
            time.sleep(0.05)
            t = time.time()
            waits.append(min(client.gather(client.map(started, range(2), pure=False))) - t)
        time.sleep(1.0)
        c0, t0 = cpu(procs), time.perf_counter()
        time.sleep(10.0)
        c1, idle_s = cpu(procs), time.perf_counter() - t0
    print(f"{N} tasks returning a summary row, on the two-worker LocalCluster; medians of {rounds} alternating rounds "
          "(CPU: means, the clock ticks being 10 ms)")
    for how, v in res.items():
        wall, gather = (statistics.median(x[i] for x in v) for i in (0, 1))
        main_cpu, workers_cpu = (sum(x[i] for x in v) / len(v) for i in (2, 3))
        print(f"  rows as {how:6s}: batch {1e3 * wall:.1f} ms, of which the gather {1e3 * gather:.1f} ms; "
              f"CPU {1e3 * main_cpu:.1f} ms main process, {1e3 * workers_cpu:.1f} ms workers "
              f"({1e3 * (main_cpu + workers_cpu) / N:.2f} ms a task)")
    print(f"  frames a row: dict {len(distributed.protocol.dumps({'d': distributed.protocol.to_serialize(ROW)})) - 2}, "
          f"packed {len(distributed.protocol.dumps({'d': distributed.protocol.to_serialize(pickle.dumps(ROW))})) - 2}")
    print(f"first task started {1e3 * statistics.median(waits):.1f} ms after the map (median; "
          f"{1e3 * min(waits):.1f}-{1e3 * max(waits):.1f} ms)")
    print(f"idle cluster: {1e3 * (sum(c1) - sum(c0)) / idle_s:.1f} ms of CPU a second "
          f"({1e3 * (c1[0] - c0[0]) / idle_s:.1f} ms the main process)")


if __name__ == "__main__":
    main()
