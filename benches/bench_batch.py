"""Scaling of `landnav batch`: 16 simulated 10-minute drives (mems-automotive, 200 Hz, 1 Hz
GNSS) in a plain loop, and on a local Dask cluster of 1 and 2 worker processes (placed by the
kernel, as `landnav batch` starts them, and pinned to a core each, as `--pin` starts them).

Run: python3 benches/bench_batch.py [WORKDIR] [--rounds 3] [--json OUT]. The cases alternate
round after round and the medians are reported; cluster start-up is outside the timings; with
--json the figures are written to OUT too (scripts/readme_figures.py --bench).

Two cases without Dask measure what the machine itself gives two processes: the drives in one
plain process on one text thread, and the same drives split between two such processes started
together (imports and a first drive done before the clock starts). Their ratio is the ceiling
of any two-worker speed-up on this machine (a virtual machine's two cores need not be two
whole cores). A pure computation (integer additions, no memory) split the same way shows what
the cores themselves give work that only computes: well below 2x here (1.5-1.75x), so the two
cores are not two whole cores whatever runs on them (landnav's processes, which also wait on
memory, scaled better).

One worker alone on two cores parses and writes text on both (LANDNAV_THREADS = cores /
workers), which two workers cannot add to; a fifth case holds one worker to one text thread,
each of the two workers' share, for the speed-up on equal resources a worker. Then one batch
on two workers under Dask's task stream says where the two workers' time goes. Last, a fleet of
unequal drives (twelve of the ten-minute ones and one of 44 minutes listed last) on two workers,
started longest first as `landnav batch` starts them and in the listed order.
"""

import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# the loop and the plain processes run as the landnav command does (landnav/startup.py): one
# OpenBLAS thread and freed memory kept for the next drive, as the Dask workers have them too
# (their nanny's environment). Without them the loop and the plain processes faulted every
# drive's arrays in afresh, and OpenBLAS's idle threads took the other core: an unfair
# baseline for the workers.
from landnav.startup import prepare_process

prepare_process()

from landnav import sim  # noqa: E402,I001
from landnav.fleet.batch import dask_client, run_batch  # noqa: E402
from landnav.fleet.manifest import read_manifest  # noqa: E402
from landnav.demo import demo_config_text  # noqa: E402
from landnav.sim.scenarios import _CITY_TURNS, _city_block  # noqa: E402
from landnav.sim.motion import stand  # noqa: E402


def write_manifest(path: Path, names: list[str]) -> Path:
    """A manifest of the drives ``names``, each in the folder of its name beside it (imu.txt,
    gnss.txt), with the folder's config.toml."""
    lines = ['config = "config.toml"']
    for name in names:
        lines += ["[[drive]]", f'name = "{name}"', f'imu = "{name}/imu.txt"', f'gnss = "{name}/gnss.txt"']
    path.write_text("\n".join(lines) + "\n")
    return path


def make_fleet(d: Path, n: int = 16) -> Path:
    segs = [stand(60.0)]
    for i, a in enumerate(_CITY_TURNS[:4]):
        segs += _city_block(a, i)
    (d / "config.toml").write_text(demo_config_text(sim.GRADES["mems-automotive"]))
    for i in range(n):
        s = sim.simulate(segs, "mems-automotive", 200 + i, lever_arm_b_m=(0.0, 0.0, -1.0))
        sim.write(s, d / f"d{i:02d}")
    return write_manifest(d / "fleet.toml", [f"d{i:02d}" for i in range(n)])


_PART = """
import sys, time
from landnav.startup import prepare_process
prepare_process()
from landnav.fleet.batch import run_batch
from landnav.fleet.manifest import read_manifest
manifest, out, part, n = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
drives = read_manifest(manifest)[part::n]
run_batch(drives[:1], out + "/warm", None, force=True)
print("ready", flush=True)
sys.stdin.readline()
t = time.perf_counter()
run_batch(drives, out, None, force=True)
print(time.perf_counter() - t, flush=True)
"""


# a fixed count of integer additions in the interpreter: no memory beyond the first cache, no
# landnav; the same total split among the processes
_COMPUTE = """
import sys
n = int(sys.argv[1])
print("ready", flush=True)
sys.stdin.readline()
s = 0
for i in range(n):
    s += i
print(s, flush=True)
"""
COMPUTE_STEPS = 12_000_000

# the Dask cases: workers, threads a worker, text threads a worker (None: the cores shared out),
# workers pinned to cores of their own (landnav batch --pin; a lone worker is never pinned)
CLUSTERS = {1: (1, 1, None, False), 2: (2, 1, None, False), "pinned": (2, 1, None, True),
            "threads": (1, 2, None, False), "one_core": (1, 1, 1, False)}


def migrations() -> int:
    """The moves between cores of all of this process's threads so far (Linux's
    se.nr_migrations; 0 where /proc does not say)."""
    n = 0
    for sched in Path("/proc/self/task").glob("*/sched"):
        try:
            n += next(int(line.split(":")[1]) for line in sched.read_text().splitlines()
                      if line.startswith("se.nr_migrations"))
        except (OSError, StopIteration):   # a thread that ended meanwhile
            pass
    return n


def thread_cpu() -> dict:
    """CPU seconds of this process's threads so far, by Python thread name (Linux /proc)."""
    import threading
    tick = os.sysconf("SC_CLK_TCK")
    out = {}
    for t in threading.enumerate():
        try:
            fields = Path(f"/proc/self/task/{t.native_id}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:   # a thread that ended meanwhile
            continue
        out[t.name] = (int(fields[11]) + int(fields[12])) / tick   # utime + stime
    return out


def other_cpu(before: dict, after: dict) -> float:
    """CPU seconds of the threads other than a worker's task threads (its event loop: messages,
    heartbeats, sizing and serialising results) between two thread_cpu() of each worker."""
    return sum(c - before[w].get(name, 0.0) for w in after for name, c in after[w].items()
               if "Dask-Default-Threads" not in name)


def task_stream(drives, work: Path) -> dict:
    """One batch on two workers under Dask's task stream: when the first drive started
    after the batch began, each worker's share of the batch's wall time spent in drives, the
    time from the last drive's end to the batch's (gathering the rows, writing the summary), a
    drive's median time, and the CPU time of this process (Dask's scheduler, client, nannies)."""
    from distributed import get_task_stream
    with dask_client(None, 2) as client:
        run_batch(drives[:2], work / "warm_stream", client, force=True)
        with get_task_stream(client) as ts:
            w0, r0, t0 = client.run(thread_cpu), resource.getrusage(resource.RUSAGE_SELF), time.time()
            run_batch(drives, work / "stream", client, force=True)
            t1, r1, w1 = time.time(), resource.getrusage(resource.RUSAGE_SELF), client.run(thread_cpu)
    spans = [(r["worker"], x["start"], x["stop"]) for r in ts.data for x in r["startstops"] if x["action"] == "compute"]
    busy: dict = {}
    last: dict = {}
    for w, a, b in spans:
        busy[w] = busy.get(w, 0.0) + b - a
        last[w] = max(last.get(w, b), b)
    return {"first_start_s": min(a for _, a, _ in spans) - t0, "after_last_s": t1 - max(b for _, _, b in spans),
            "busy_fraction": sorted(v / (t1 - t0) for v in busy.values()), "wall_s": t1 - t0,
            "drives_a_worker": sorted(sum(1 for w2, _, _ in spans if w2 == w) for w in busy),
            "drive_s": statistics.median(b - a for _, a, b in spans),
            # one worker idle while the other runs its last drive
            "end_spread_s": max(last.values()) - min(last.values()),
            "workers_other_cpu_s": other_cpu(w0, w1),
            # the scheduler, the client and the nannies all run in this process
            "main_cpu_s": r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime}


MIXED_SHORT = 12           # ten-minute drives of the fleet
MIXED_LONG_S = 2400.0      # and one drive of about 44 minutes (two rounds of sim's long drive), listed last


def make_mixed_fleet(work: Path, manifest: Path) -> Path:
    """A fleet of unequal drives: MIXED_SHORT of the fleet's drives, and one of about four times
    their length listed last."""
    d = work / "dlong"
    if not (d / "imu.txt").exists():
        s = sim.simulate(sim.SCENARIOS["long"](MIXED_LONG_S), "mems-automotive", 300, lever_arm_b_m=(0.0, 0.0, -1.0))
        sim.write(s, d)
    return write_manifest(work / "mixed.toml", [d.name for d in read_manifest(manifest)[:MIXED_SHORT]] + ["dlong"])


def mixed_lengths(work: Path, manifest: Path, rounds: int) -> dict:
    """The unequal fleet on two workers, started longest first (as landnav batch does)
    and in the listed order, alternating; and the bound no order beats: the longer of the
    longest drive and half the drives' total time (the drives' own times on the workers, the
    median over the rounds)."""
    drives = read_manifest(make_mixed_fleet(work, manifest))
    times: dict = {"longest_first": [], "listed": []}
    bounds = []
    with dask_client(None, 2) as client:
        run_batch(drives[:2], work / "mixed_warm", client, force=True)
        for _round in range(rounds):
            for key in times:
                t = time.perf_counter()
                table = run_batch(drives, work / f"mixed_{key}", client, force=True, listed_order=key == "listed")
                times[key].append(time.perf_counter() - t)
                bounds.append(max(float(table.wall_s.max()), float(table.wall_s.sum()) / 2))
    return {"drives": len(drives), "long_span_s": float(table.span_s.max()), "short_span_s": float(table.span_s.min()),
            "bound_s": statistics.median(bounds),
            **{f"{k}_s": statistics.median(v) for k, v in times.items()}, "rounds": {k: v for k, v in times.items()}}


def plain_processes(manifest: Path, work: Path, n: int) -> float:
    """Wall time of the drives split among ``n`` plain processes (one text thread each) that
    start together once all have imported and run a first drive."""
    return _together([[sys.executable, "-c", _PART, str(manifest), str(work / f"plain{n}-{i}"), str(i), str(n)]
                      for i in range(n)])


def compute_processes(n: int) -> float:
    """Wall time of COMPUTE_STEPS additions split among ``n`` processes started together: what
    the machine's cores give work that touches no memory (a virtual machine's second core may
    be shared with other machines)."""
    return _together([[sys.executable, "-c", _COMPUTE, str(COMPUTE_STEPS // n)] for _ in range(n)])


def _together(commands: list[list[str]]) -> float:
    """Wall time from a common start of processes that each print "ready", wait for a line and
    print one line when done."""
    env = os.environ | {"LANDNAV_THREADS": "1"}
    procs = [subprocess.Popen(c, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env) for c in commands]
    for p in procs:
        assert p.stdout.readline().strip() == "ready"
    t = time.perf_counter()
    for p in procs:
        p.stdin.write("go\n")
        p.stdin.flush()
    for p in procs:
        p.stdout.readline()
    wall = time.perf_counter() - t
    for p in procs:
        p.wait()
        assert p.returncode == 0
    return wall


def main() -> None:
    args = sys.argv[1:]
    json_out = None
    rounds = 3
    if "--rounds" in args:
        k = args.index("--rounds")
        rounds = int(args[k + 1])
        del args[k:k + 2]
    if "--json" in args:
        k = args.index("--json")
        json_out = Path(args[k + 1])
        del args[k:k + 2]
    work = Path(args[0]) if args else Path(tempfile.mkdtemp())
    work.mkdir(parents=True, exist_ok=True)
    manifest = work / "fleet.toml"
    if not manifest.exists():
        make_fleet(work)
    drives = read_manifest(manifest)
    span = sim.scenario_span_s("city")
    cases: dict = {k: [] for k in ("loop", *CLUSTERS, "solo", "pair", "compute_1", "compute_2")}
    loop_drive: list = []   # a drive's median time in the loop, one process alone on the machine
    moves: dict = {k: [] for k in CLUSTERS}   # the workers' moves between cores a drive
    # the cases alternate, round after round: a shared machine's slow minutes then slow all alike
    for _round in range(rounds):
        t = time.perf_counter()
        loop_table = run_batch(drives, work / "loop", None, force=True)
        cases["loop"].append(time.perf_counter() - t)
        loop_drive.append(float(loop_table.wall_s.median()))
        for key, (workers, th, text, pin) in CLUSTERS.items():
            with dask_client(None, workers, threads=th, text_threads=text, pin=pin) as client:
                run_batch(drives[:2], work / f"warm{key}", client, force=True)   # imports on the workers
                before = client.run(migrations)
                # the timed batch starts on an idle client, as the one batch of `landnav batch`
                # does: a client sends its messages at most every 10 ms, so a batch mapped right
                # after the warm-up's last message waited out the rest (bench_dask_costs.py)
                time.sleep(0.05)
                t = time.perf_counter()
                table = run_batch(drives, work / f"dask{key}", client, force=True)
                cases[key].append(time.perf_counter() - t)
                after = client.run(migrations)
                moves[key].append(sum(after[a] - before[a] for a in after) / len(drives))
                assert (table.status == "ok").all()
        cases["solo"].append(plain_processes(manifest, work, 1))
        cases["pair"].append(plain_processes(manifest, work, 2))
        cases["compute_1"].append(compute_processes(1))
        cases["compute_2"].append(compute_processes(2))
    med = {k: statistics.median(v) for k, v in cases.items()}
    loop, times, threads = med["loop"], {1: med[1], 2: med[2]}, med["threads"]
    print(f"{len(drives)} drives of {table.span_s.iloc[0]:.0f} s (the city drive is {span:.0f} s); medians of {rounds} rounds")
    print(f"plain loop: {loop:.2f} s ({loop / len(drives):.3f} s a drive); rounds: "
          + ", ".join(f"{x:.2f}" for x in cases["loop"]))
    for w, x in times.items():
        print(f"dask, {w} worker(s): {x:.2f} s; rounds: " + ", ".join(f"{y:.2f}" for y in cases[w]))
    print("workers' moves between cores a drive (medians): " + ", ".join(f"{k}: {statistics.median(v):.0f}" for k, v in moves.items()))
    pinned = med["pinned"]
    print(f"dask, 2 workers pinned to a core each (--pin): {pinned:.2f} s: {times[1] / pinned:.2f}x one worker; "
          "rounds: " + ", ".join(f"{a / b:.2f}" for a, b in zip(cases[1], cases["pinned"])))
    print(f"dask, 1 worker with 2 threads: {threads:.2f} s (the engine releases the GIL; reading and writing text do not)")
    solo, pair = med["solo"], med["pair"]
    print(f"plain processes, one text thread each: 1 process {solo:.2f} s, 2 processes {pair:.2f} s: the machine's "
          f"ceiling for two workers {solo / pair:.2f}x; rounds: " + ", ".join(f"{a / b:.2f}" for a, b in zip(cases["solo"], cases["pair"])))
    c1, c2 = med["compute_1"], med["compute_2"]
    print(f"pure computation (no memory, no landnav) in 1 / 2 processes: {c1:.2f} s / {c2:.2f} s: the cores' own "
          f"ceiling {c1 / c2:.2f}x; rounds: " + ", ".join(f"{a / b:.2f}" for a, b in zip(cases["compute_1"], cases["compute_2"])))
    one_core = med["one_core"]
    print(f"dask, 1 worker on one text thread (one core's share, as each of two workers has): {one_core:.2f} s; "
          "rounds: " + ", ".join(f"{y:.2f}" for y in cases["one_core"]))
    print(f"speed-up 1 -> 2 workers: {times[1] / times[2]:.2f}x; against the worker of one core's share: "
          f"{one_core / times[2]:.2f}x; rounds: " + ", ".join(f"{a / b:.2f}" for a, b in zip(cases["one_core"], cases[2])))
    print(f"Dask overhead over the loop on 1 worker: "
          f"{100 * (times[1] - loop) / loop:.1f} % ({(times[1] - loop) / len(drives) * 1000:.0f} ms a drive)")
    ts = task_stream(drives, work)
    print(f"task stream of one batch on 2 workers ({ts['wall_s']:.2f} s): the first drive started after "
          f"{1000 * ts['first_start_s']:.0f} ms; drives a worker {ts['drives_a_worker']}; each worker in drives "
          + " and ".join(f"{100 * f:.1f} %" for f in ts["busy_fraction"]) + " of the time; "
          f"{1000 * ts['after_last_s']:.0f} ms from the last drive's end to the batch's; a drive {ts['drive_s']:.3f} s "
          f"(in the loop alone {statistics.median(loop_drive):.3f} s); one worker idle for the last "
          f"{1000 * ts['end_spread_s']:.0f} ms while the other ran its last drive; the main process (scheduler, client, "
          f"nannies) used {ts['main_cpu_s']:.2f} s of CPU, the workers' event loops {ts['workers_other_cpu_s']:.2f} s")
    mix = mixed_lengths(work, manifest, rounds)
    print(f"unequal drives ({mix['drives'] - 1} of {mix['short_span_s']:.0f} s and one of {mix['long_span_s']:.0f} s listed "
          f"last) on 2 workers: longest first {mix['longest_first_s']:.2f} s, in the listed order "
          f"{mix['listed_s']:.2f} s; no order can beat {mix['bound_s']:.2f} s (the drives' own times); rounds: "
          + ", ".join(f"{a:.2f}/{b:.2f}" for a, b in zip(mix["rounds"]["longest_first"], mix["rounds"]["listed"])))
    if json_out:
        import json
        json_out.write_text(json.dumps({"drives": len(drives), "loop_s": loop, "dask_1_s": times[1], "dask_2_s": times[2],
                                        "dask_2_pinned_s": pinned,
                                        "moves_a_drive": {str(k): statistics.median(v) for k, v in moves.items()},
                                        "threads_2_s": threads, "dask_1_one_core_s": one_core, "plain_1_s": solo,
                                        "plain_2_s": pair, "compute_1_s": c1,
                                        "compute_2_s": c2, "rounds": rounds, "task_stream": ts, "mixed": mix,
                                        "loop_drive_s": statistics.median(loop_drive)}) + "\n")


if __name__ == "__main__":
    main()
