"""The results of a cluster's futures, fetched in one gather once all have ended.

Each ``future.result()`` is a round trip of its own: the client asks the scheduler where the
result is and fetches it from its worker, on the cores the drives run on. One gather at the end
fetches all of a worker's results in one message (benches/bench_batch.py's task stream: the
main process's and the workers' event loops' CPU in a batch, docs/benchmarks.md).

The tasks return their results pickled (``packed``): Dask sends a dict or list that a worker
holds value by value, each with a header and a frame of its own (a drive's row of 14 values, 14
frames), and that cost the worker's CPU and the gather's wait at the batch's end
(benches/bench_dask_costs.py).
"""

from __future__ import annotations

import pickle
from collections.abc import Callable


def packed(fn: Callable, *args, **kwargs) -> bytes:
    """``fn(*args, **kwargs)`` pickled: a task's result that Dask sends whole (see above)."""
    return pickle.dumps(fn(*args, **kwargs), protocol=pickle.HIGHEST_PROTOCOL)


def collect(client, futures: list, on_end: Callable | None = None) -> tuple[list, list]:
    """Wait for ``futures`` (tasks of ``packed``), calling ``on_end(future)`` as each ends
    (finished, failed or its worker lost), then fetch the results of those that finished in one
    gather. Returns (their results unpickled, in the order of ``futures``; the futures that did
    not finish)."""
    from distributed import as_completed

    for fut in as_completed(futures):
        if on_end:
            on_end(fut)
    # the gather waits for all of them again: a worker that dies takes the results it holds,
    # and Dask runs those tasks again ("finished" for a while, then pending once more). A
    # failed future is left out of the dict (errors="skip"); a packed result is never None
    got = client.gather(dict(enumerate(futures)), errors="skip")
    return [pickle.loads(got[i]) for i in range(len(futures)) if got.get(i) is not None], \
        [f for i, f in enumerate(futures) if got.get(i) is None]


def error_of(fut) -> str:
    """What ended a future that did not finish (its exception, or its status)."""
    try:
        e = fut.exception()
    except Exception as raised:   # a cancelled future raises instead of returning its error
        e = raised
    return f"{type(e).__name__}: {e}" if e is not None else fut.status
