"""Local Dask workers held to cores of their own: what ``landnav batch --pin`` and ``landnav
study --pin`` do with the LocalCluster they start (not with a scheduler they are given, whose
machines they do not know). Linux only; elsewhere the kernel places the workers. Off by default
since 2026-12-18: with each worker on its own text thread, two pinned workers were no faster
than two left to the kernel (docs/fleets.md)."""

from __future__ import annotations

import os

from distributed import Client
from distributed.diagnostics.plugin import WorkerPlugin


def worker_cores(workers: int, cores: list[int]) -> list[list[int]] | None:
    """The cores of each of ``workers`` local workers: ``cores`` cut into that many disjoint
    runs, the first ones one longer when they do not divide; None (no pinning) for one worker,
    which has all the cores, or for more workers than cores."""
    if workers < 2 or workers > len(cores):
        return None
    cores = sorted(cores)
    size, longer = divmod(len(cores), workers)
    starts = [i * size + min(i, longer) for i in range(workers + 1)]
    return [cores[a:b] for a, b in zip(starts, starts[1:])]


class PinToCores(WorkerPlugin):
    """A Dask worker plugin holding local worker ``name`` (0, 1, ... in a LocalCluster) to its
    run of cores, all its threads; a worker the nanny restarts gets the same run. On this
    project's 2-core virtual machine two pinned workers had run 3-8 % faster than two left to
    the kernel (2026-12-17), but each of them then ran two text threads on its one core (a
    process's first cluster set every later one's, fleet/batch.py's local_cluster); on one
    text thread each, the kernel's placement was as fast or faster (2026-12-18: 1.5-8 % in three
    benchmark runs; batches alternated on clusters alive at once favoured whichever cluster was
    started last, by 6-14 %, and tied once). A pinned worker cannot move away from a core that
    other work keeps busy, so pinning is asked for (``--pin``), not the default."""

    name = "landnav-pin-to-cores"
    idempotent = True

    def __init__(self, runs: list[list[int]]):
        self.runs = runs

    def setup(self, worker) -> None:
        cores = self.runs[int(worker.name) % len(self.runs)]
        for tid in os.listdir("/proc/self/task"):   # the threads already started; new ones inherit
            try:
                os.sched_setaffinity(int(tid), cores)
            except ProcessLookupError:                # a thread that ended meanwhile
                pass


def pin_workers(client: Client, workers: int) -> None:
    """Pin the ``workers`` local workers of ``client`` (worker_cores of this process's cores)."""
    if not hasattr(os, "sched_getaffinity"):
        return
    runs = worker_cores(workers, list(os.sched_getaffinity(0)))
    if runs:
        client.register_plugin(PinToCores(runs))
