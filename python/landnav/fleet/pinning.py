"""Local Dask workers held to cores of their own: what ``landnav batch`` and ``landnav study``
do with the LocalCluster they start (not with a scheduler they are given, whose machines they do
not know). Linux only; elsewhere the kernel places the workers."""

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
    project's 2-core virtual machine two pinned workers ran 3-8 % faster than two left to the
    kernel in its calm runs (medians of alternating rounds, 2026-12-17, benches/bench_batch.py),
    and as often slower as faster in runs where other work shared the cores (``--no-pin``). The kernel moved
    the unpinned workers only about twice a drive, so the moves themselves do not explain it;
    perhaps the wake-ups between a worker's threads, which then stay on one core (waking a
    thread on another virtual core goes through the hypervisor)."""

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
