"""Fleets of drives on Dask: one task per drive, results as ``landnav process`` writes them,
one summary row per drive; a failing drive is recorded and does not stop the others; a re-run
skips the drives already done on the same inputs (``done.json`` records what a drive ran on:
its manifest entry and every input file's size and modification time, the preset's too; a
drive whose files or configuration changed since runs again).

Tasks carry file paths and small dicts only (never arrays or solutions): a worker reads its
drive's files itself, so the same batch runs on a laptop's LocalCluster and on a multi-node
cluster sharing a file system. The Rust engine releases the GIL, so threads of one worker
process run drives in parallel too.
"""

from __future__ import annotations

import json
import os
import time
import traceback
from collections.abc import Callable
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pandas as pd

from landnav.errors import InputError, recorded_data_warnings
from landnav.fleet.manifest import Drive
from landnav.io.table import atomic_write_text
from landnav.memory import HEAP_BELOW_BYTES, KEEP_FREED_BYTES

DONE = "done.json"


def ran_on(d: Drive) -> str:
    """A fingerprint of what drive ``d`` runs on: its manifest entry and the size and
    modification time of every file it reads (a recorded drive's folder, file by file; the
    preset's configuration where it names none; the navigation files its configuration names)."""
    import hashlib
    files = [p for p in (d.imu, d.gnss, d.config, d.odometer, d.truth) if p]
    if d.drive:
        root = Path(d.drive)
        files += [str(p) for p in sorted(root.rglob("*")) if p.is_file()] if root.is_dir() else [d.drive]
    if d.fmt and not d.config:
        from landnav.presets import config_path
        files.append(str(config_path(d.fmt)))
    if d.config and str(d.config).endswith(".toml"):
        # the navigation files a tightly coupled drive's configuration names are inputs too
        from landnav.config import load as load_config
        from landnav.errors import InputError
        from landnav.processing.raw_inputs import nav_paths
        try:
            c = load_config(d.config)
            files += [str(p) for p in nav_paths(c)]
        except InputError:
            pass            # the run itself reports a configuration it cannot read
    stats = []
    for f in files:
        try:
            st = os.stat(f)
            stats.append([f, st.st_size, st.st_mtime_ns])
        except OSError:
            stats.append([f, None, None])
    text = json.dumps([d.__dict__, stats], sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def run_drive(drive: dict, out_dir: str) -> dict:
    """One drive, start to finish; always returns its summary row (status ok or failed, and the
    DataWarnings of its run: their count and messages)."""
    d = Drive(**drive)
    out = Path(out_dir) / d.name
    t0 = time.perf_counter()
    row: dict = {"drive": d.name, "status": "ok", "error": ""}
    with recorded_data_warnings() as seen:
        _run_drive(d, out, row)
    # the input's recoverable damage, counted by the readers and the run (a batch of many drives
    # says which had some; landnav process prints them)
    row |= {"warnings": len(seen), "warning_text": " | ".join(seen)}
    row["wall_s"] = time.perf_counter() - t0
    if row["status"] == "ok":
        out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(out / DONE, json.dumps(row | {"ran_on": ran_on(d)}, indent=1) + "\n")
    return row


def _run_drive(d: Drive, out: Path, row: dict) -> None:
    """run_drive's work: the drive's results written and its figures (or its error) in ``row``."""
    from landnav.io import read_nav
    from landnav.output.results import write_run
    from landnav.processing.pipeline import load, run

    try:
        cfg, inputs = load(d.config or None, d.imu or None, d.gnss or None, d.odometer or None,
                           overrides=d.overrides, drive=d.drive or None, fmt=d.fmt or None)
        sol = run(inputs, cfg)
        write_run(sol, out, {"drive": d.name})
        row |= _summary_row(sol, read_nav(d.truth) if d.truth else None)
    except Exception as e:  # a failing drive is a row, not the end of the batch
        row |= {"status": "failed", "error": f"{type(e).__name__}: {e}"}
        if not isinstance(e, (InputError, ValueError, OSError)):
            row["error"] += " | " + traceback.format_exc(limit=3).replace("\n", " ")


def _summary_row(sol, truth) -> dict:
    """A filter solution's summary row: span, distance, updates, std and truth errors."""
    from landnav.evaluate import compare
    s = sol.summary()
    v = sol.forward.v_n
    dist = float(np.sum(np.linalg.norm(0.5 * (v[1:] + v[:-1]), axis=1) * np.diff(sol.forward.time_s)))
    row = {"start_s": s["start_s"], "span_s": s["span_s"], "distance_m": dist,
           "updates_used": int(sum(u["accepted"] for u in s["updates"].values())),
           "updates_rejected": int(sum(u["rejected"] for u in s["updates"].values())),
           "gnss_aided_fraction": s["solution_kinds"]["gnss"]}
    for name, sd in (("forward", sol.forward_std), ("smoothed", sol.smoothed_std)):
        h = np.hypot(sd.pos_ned_m[:, 0], sd.pos_ned_m[:, 1])
        known = not np.isnan(h).all()      # thesis mode has no std: None in the table, not NaN
        row |= {f"{name}_hstd_median_m": float(np.median(h)) if known else None,
                f"{name}_hstd_max_m": float(h.max()) if known else None}
    if truth is not None:
        for name, traj in (("forward", sol.forward), ("smoothed", sol.smoothed)):
            e = compare(traj, truth).horizontal_m
            row |= {f"{name}_herr_rms_m": float(np.sqrt(np.mean(e * e))), f"{name}_herr_max_m": float(e.max())}
    return row


# The periodic work of an embedded cluster shares the two cores with the drives: the loop
# tick of each server every 20 ms, the nannies' memory checks every 100 ms, the system
# monitors every 500 ms (all in this process), each worker's sampling profiler every 10 ms.
# A drive takes seconds: ticks of 1 s, memory checks and monitors every 1-2 s, no profiler.
QUIET_CLUSTER = {"distributed.admin.tick.interval": "1s", "distributed.worker.memory.monitor-interval": "1s",
                 "distributed.admin.system-monitor.interval": "2s", "distributed.worker.profile.enabled": False}


# The memory a local worker is given at least: a drive run whole needs up to about 0.65 GiB (a
# 3 h drive at 200 Hz peaked at 0.64 GiB, scripts/long_drive_times.py; from about 2.5 h on,
# [processing] stream_above_mb, drives stream in 0.4 GiB), and Dask's nanny pauses a worker at
# 80 % of its share of the memory and restarts it at 95 %.
WORKER_MEMORY_BYTES = 2 << 30


def local_workers(cores: int, memory_bytes: int, threads: int = 1) -> int:
    """Local workers of ``threads`` task threads for ``cores`` usable cores and ``memory_bytes``
    of memory: one a core's share, as far as the memory gives each WORKER_MEMORY_BYTES, and
    at least one."""
    return max(1, min(cores // max(threads, 1), memory_bytes // WORKER_MEMORY_BYTES))


def default_workers(threads: int = 1) -> int:
    """local_workers of the cores this process may use and the memory Dask gives a local
    cluster (the machine's, or the cgroup's limit)."""
    from distributed.system import MEMORY_LIMIT

    from landnav._core import usable_cores
    return local_workers(usable_cores(), MEMORY_LIMIT, threads)


def shared_text_threads(workers: int, threads: int = 1) -> int:
    """The core's text threads for each of ``workers`` local workers of ``threads`` task
    threads: the cores this process may use (its affinity and cgroup quota, as the core itself
    counts them; under ``taskset`` or in a container, not the machine's) shared among them, at
    most the LANDNAV_THREADS of this process's environment (the cap the core itself obeys)."""
    from landnav._core import text_thread_cap, usable_cores
    share = max(1, usable_cores() // max(workers * threads, 1))
    cap = text_thread_cap()
    return share if cap is None else min(share, cap)


@contextmanager
def local_cluster(workers: int, threads: int, env: dict[str, str]):
    """A LocalCluster on loopback whose workers get ``env``, this process's environment left as
    it was. Dask's nanny gives a worker what its ``pre-spawn-environ`` configuration says
    unless the spawning process's environment names the variable (that value wins), and it
    copies its variables into that environment for good when it starts a worker. So a
    process's first local cluster had set the text threads of every later one: the
    benchmark's two-worker clusters ran two text threads each on two cores after its
    one-worker cluster, and its worker "on one text thread" two. ``env`` is in this process's
    environment only while the workers start (and again for a nanny restarting a worker)."""
    import dask
    from distributed import LocalCluster

    # the nanny adds PYTHONHASHSEED to its variables when the configuration leaves it unset
    keys = set(env) | set(dask.config.get("distributed.nanny.pre-spawn-environ")) | {"PYTHONHASHSEED"}
    before = {k: os.environ.get(k) for k in keys}

    def restore() -> None:
        for k, v in before.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v

    os.environ.update(env)
    try:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=threads, processes=True, host="127.0.0.1",
                               dashboard_address=":0")
    finally:
        restore()
    try:
        with cluster:
            yield cluster
    finally:
        restore()   # a worker restarted meanwhile: its nanny copied its variables in again


@contextmanager
def dask_client(scheduler: str | None, workers: int | None = None, threads: int = 1, timeout_s: float = 10.0,
                text_threads: int | None = None, pin: bool = False):
    """A Dask client: to ``scheduler`` (``tcp://host:8786``) when given, else an embedded
    LocalCluster of ``workers`` processes on loopback (default: default_workers, one a core).
    An unreachable scheduler is an error within ``timeout_s``; fewer than one worker or thread
    is an error (a cluster without workers never runs a task). ``text_threads``: the core's
    text threads in each worker (default: shared_text_threads).
    ``pin``: each local worker held to its own cores (landnav.fleet.pinning; Linux; off by
    default: measured no faster than the kernel's placement)."""
    import dask
    from distributed import Client

    from landnav.fleet.pinning import pin_workers

    dask.config.set({"distributed.worker.daemon": False})
    if scheduler:
        try:
            client = Client(scheduler, timeout=f"{timeout_s}s")
        except (OSError, TimeoutError) as e:
            raise InputError(f"cannot reach the Dask scheduler at {scheduler} within {timeout_s:g} s ({e})") from None
        try:
            yield client
        finally:
            client.close()
        return
    if workers is None:
        workers = default_workers(threads)
    if workers < 1 or threads < 1:
        raise InputError(f"a local cluster needs at least one worker and one thread a worker (got {workers} "
                         f"worker(s) of {threads} thread(s))")
    # Dask's nanny starts workers with MALLOC_TRIM_THRESHOLD_=65536: glibc then hands freed
    # memory back at once and, the threshold being set, stops raising its mmap threshold, so
    # every drive faults its arrays in afresh (60 000 page faults a 10-minute drive, twice the
    # time in the worker). Thresholds above a drive's arrays keep the memory for the next one.
    # and the core's text threads share the cores among the workers (two workers of two text
    # threads each on two cores contend)
    if text_threads is None:
        text_threads = shared_text_threads(workers, threads)
    env = {"MALLOC_TRIM_THRESHOLD_": str(KEEP_FREED_BYTES), "MALLOC_MMAP_THRESHOLD_": str(HEAP_BELOW_BYTES),
           "LANDNAV_THREADS": str(text_threads)}
    with dask.config.set(QUIET_CLUSTER), local_cluster(workers, threads, env) as cluster, Client(cluster) as client:
        if pin:
            pin_workers(client, workers)
        yield client


def drive_bytes(d: Drive) -> int:
    """The size of a drive's input files: the measure of its length that longest_first uses
    (a drive's time grows with its epochs, and its files with them). A file gone since the
    manifest was read counts 0: its drive then fails in its task, with its own row."""
    def size(p: str) -> int:
        try:
            if os.path.isdir(p):   # a recorded drive's folder: all its files
                return sum(os.path.getsize(os.path.join(r, f)) for r, _, fs in os.walk(p) for f in fs)
            return os.stat(p).st_size
        except OSError:
            return 0
    return sum(size(p) for p in (d.imu, d.gnss, d.odometer, d.drive) if p)


def longest_first(drives: list[Drive]) -> list[Drive]:
    """The drives by drive_bytes, largest first; equal sizes keep their order. A long drive
    that starts last keeps one worker busy while the others have nothing left to do. Started
    longest first, m workers end within 4/3 - 1/(3m) of the best split's time (Graham, 1969);
    in any order, within 2 - 1/m (Graham, 1966): the last drive can add its whole time."""
    return sorted(drives, key=drive_bytes, reverse=True)


def run_batch(drives: list[Drive], out_dir: str | Path, client=None, force: bool = False,
              on_end: Callable[[str], None] | None = None, listed_order: bool = False) -> pd.DataFrame:
    """Run the drives (skipping those done unless ``force``) and write ``summary.parquet``
    (rows in the listed order). ``on_end(name)`` is called as each drive ends (the skipped
    ones first). On a cluster the drives start longest first (longest_first), unless
    ``listed_order``: Dask starts the tasks of one group in the order they are given; their
    rows are fetched in one gather when all have ended (landnav.fleet.collect)."""
    from landnav.fleet.collect import collect, error_of, packed

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    todo = []
    for d in drives:
        done = out / d.name / DONE
        last = json.loads(done.read_text()) if done.exists() and not force else None
        if last is not None and last.pop("ran_on", None) == ran_on(d):
            rows.append(last | {"status": "skipped (done)"})
            if on_end:
                on_end(d.name)
        else:
            todo.append(d)
    if todo:
        if client is None:
            for d in todo:
                rows.append(run_drive(d.__dict__, str(out)))
                if on_end:
                    on_end(d.name)
        else:
            if not listed_order:
                todo = longest_first(todo)
            # one graph of all the drives: one message to the scheduler, not one a drive. Keys
            # (batch, drive name) put all the drives in one task group: Dask names a key's group
            # from its leading words, so "drive-monday-<stamp>" had made a group of its own of
            # each drive named in letters only, sent to a worker at once, ahead of the queue
            # and its order (drives named d01, d02... shared the group "drive")
            batch = f"landnav-drive-{time.time_ns()}"
            futures = client.map(packed, [run_drive] * len(todo), [d.__dict__ for d in todo],
                                 [str(out)] * len(todo), key=[(batch, d.name) for d in todo], pure=False,
                                 retries=1)
            ran, lost = collect(client, futures, on_end and (lambda fut: on_end(fut.key[1])))
            rows += ran
            # a drive whose worker died (Dask's allowed failures over) is still a row
            rows += [{"drive": f.key[1], "status": "failed", "error": f"worker lost: {error_of(f)}"} for f in lost]
    order = {d.name: i for i, d in enumerate(drives)}
    table = pd.DataFrame(rows).sort_values("drive", key=lambda c: c.map(order)).reset_index(drop=True)
    tmp = out / ".summary.parquet.tmp"
    table.to_parquet(tmp, index=False)
    os.replace(tmp, out / "summary.parquet")
    return table
