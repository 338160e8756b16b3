"""Drives of days: the KF-GINS IMU text read, prepared and filtered a chunk at a time, the
smoother's records kept on disk, so memory stays bounded by the chunk and the 5 Hz results.

An hour at 200 Hz is 720 000 IMU records (40 MB as arrays, 100 MB as text) and 18 000 smoother
records (5.5 kB each: 100 MB); a whole run of a day holds 24 times that. Streamed, the run
holds two chunks of IMU records (``processing.stream_chunk_s``, 10 min by default), keeps the
smoother records the forward pass makes in memory up to ``processing.stream_memory_mb`` (64
MB, 40 min) and beyond that all of them in a scratch file beside the results, and reads them
back a chunk at a time, last first, for the RTS pass (``landnav_core::smoother::rts_chunk``:
the same numbers as one pass). What stays in memory for the whole run are the forward and
smoothed epochs at the covariance rate (43 numbers each, 150 MB a day each) and the updates.

The records are read back with explicit reads, not a memory map: a mapped file's pages count
in the process's resident memory as they are touched, the reads keep it at one chunk.

Everything done to a whole run is done to each chunk with margins of the neighbouring chunks'
records either side (``MARGIN_S``), wider than every window that looks across samples: the
standstill detector (its window twice, for the erosion, and the delay), the glitch repair
(``input.spike_max_samples``). A streamed run therefore equals the run of the whole file bit
for bit (tested), except what needs the whole drive first, found here from the first chunk
and said in the summary: the initial alignment (it needs only the start), the GNSS stamp lag
(``time.estimate_gnss_lag``) and an "auto" mounting (a first pass without the non-holonomic
constraint over the first chunk). Output at the IMU rate (``--rate``, ``--at``) needs the
nominal at every record, which a drive of days does not keep: refused with the reason.
"""

from __future__ import annotations

import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

import numpy as np

from landnav import _core
from landnav.config import Config
from landnav.errors import InputError
from landnav.io.imu_chunks import HEAD_BYTES, HEAD_S, ImuStream, join_imu
from landnav.types import GnssPositions, Inclinometer, ImuIncrements, Odometer

if TYPE_CHECKING:
    from landnav.processing.integrate import Solution

MARGIN_S = 30.0

Progress = Callable[[str, float], None]      # (stage, fraction done)


def with_margins(chunks: Iterator[ImuIncrements], margin: int) -> Iterator[tuple[ImuIncrements, int, int]]:
    """Each chunk with up to ``margin`` records of its neighbours either side: (records, lo,
    hi), the chunk itself being ``records[lo:hi]``. Holds two chunks at a time."""
    prev: ImuIncrements | None = None
    cur = next(chunks, None)
    while cur is not None:
        nxt = next(chunks, None)
        parts = []
        if prev is not None:
            parts.append(_tail(prev, margin))
        parts.append(cur)
        if nxt is not None:
            parts.append(_head(nxt, margin))
        lo = len(parts[0]) if prev is not None else 0
        yield join_imu(parts), lo, lo + len(cur)
        prev, cur = cur, nxt


def _tail(imu: ImuIncrements, m: int) -> ImuIncrements:
    k = max(len(imu) - m, 0)
    first = imu.dt_s[k]
    return ImuIncrements(imu.time_s[k:], imu.dtheta_b[k:], imu.dv_b[k:], imu.source,
                         None if imu.lines is None else imu.lines[k:], float(first))


def _head(imu: ImuIncrements, m: int) -> ImuIncrements:
    return ImuIncrements(imu.time_s[:m], imu.dtheta_b[:m], imu.dv_b[:m], imu.source,
                         None if imu.lines is None else imu.lines[:m], imu.first_dt_s)


def process_streamed(stream: ImuStream, head: ImuIncrements, gnss: GnssPositions, cfg: Config,
                     odometer: Odometer | None = None,
                     week: int | None = None, inclinometer: Inclinometer | None = None,
                     scratch_dir: Path | None = None, progress: Progress | None = None,
                     meta: dict[str, Any] | None = None) -> Solution:
    """:func:`landnav.processing.integrate.process` over a streamed IMU file: the same
    :class:`~landnav.processing.integrate.Solution`, bit for bit (see the module docstring).
    ``head``: the stream's head as prepared (its glitches repaired), for the start."""
    from landnav.processing import integrate as ig
    from landnav.processing.spikes import repair_spikes, warn_glitches
    from landnav.units import DEG
    ig.check_finite_inputs(gnss, odometer, inclinometer)
    i = cfg.values["input"]
    spike = (i["spike_gyro_deg_s"] * DEG, i["spike_accel_m_s2"], i["spike_max_samples"])
    margin = int(np.ceil(MARGIN_S * stream.rate_hz))
    total = max(stream.size_bytes, 1)
    done = [0]

    def read(n: int) -> None:
        done[0] += n
        if progress:
            progress("forward pass", min(done[0] / total, 1.0))

    gz = np.stack([gnss.lat_rad, gnss.lon_rad, gnss.height_m], -1)
    c = np.ascontiguousarray
    fw = None
    glitches: list[dict[str, Any]] = []
    epochs = _expected_epochs(stream, cfg, len(gnss))
    forward = Rows(_core.OUTPUT_ROW[-1][2], epochs)
    updates = Rows(len(_core.UPDATE_COLUMNS), 2 * epochs + 2 * len(gnss))
    counts: list[int] = []
    still = [0, 0]
    # the start from the head, as a whole run finds it (the head reaches beyond the alignment)
    head_still = ig.stationary_mask(head, gnss, cfg)
    ig.check_rate(head, cfg)
    if gnss.time_s[-1] < head.time_s[0]:
        raise InputError(f"the GNSS fixes end ({gnss.time_s[-1]:.3f} s) before the IMU records begin "
                         f"({head.time_s[0]:.3f} s)", source=gnss.source)
    init, std0, alignment = ig.initial_state(head, gnss, cfg, head_still)
    if init.time_s > head.time_s[-1] - MARGIN_S:
        raise InputError(f"the initial state ({init.time_s:.3f} s) lies beyond the first {HEAD_S:g} s the stream "
                         "aligns on", source=stream.path)
    settings, init_d, aid = ig.engine_arguments(cfg, init, std0, gnss, odometer, inclinometer, False)
    store = Store(cfg.get("processing", "stream_memory_mb") * 1e6, scratch_dir)
    with store:
        for ext, lo, hi in with_margins(stream.chunks(read=read), margin):
            ext, found = repair_spikes(ext, *spike, interior=(lo, hi), warn=False)
            glitches += found
            stationary = ig.stationary_mask(ext, gnss, cfg)[lo:hi]
            imu = _head(_tail(ext, len(ext) - lo), hi - lo) if (lo, hi) != (0, len(ext)) else ext
            if fw is None:
                k = int(np.searchsorted(imu.time_s, init.time_s - 1e-6))
                if k >= len(imu):
                    continue                        # before the start
                prev = np.concatenate([imu.dtheta_b[k], imu.dv_b[k], [imu.dt_s[k]]])
                try:
                    fw = _core.ForwardPass(settings, init_d, prev, c(gnss.time_s), c(gz), c(gnss.std_ned_m), **aid)
                except RuntimeError as e:
                    raise InputError(str(e), source=f"{stream.path} + {gnss.source}") from None
                sl = slice(k + 1, None)
            else:
                sl = slice(None)
            try:
                fw.feed(c(imu.time_s[sl]), c(imu.dtheta_b[sl]), c(imu.dv_b[sl]), c(stationary[sl]))
            except RuntimeError as e:
                raise InputError(str(e), source=f"{stream.path} + {gnss.source}") from None
            still[0] += int(stationary[sl].sum())
            still[1] += len(stationary[sl])
            d = fw.drain()
            store.append(d["records"])
            counts.append(len(d["forward"]))
            forward.append(d["forward"])
            updates.append(d["updates"])
        if fw is None or still[1] == 0:
            raise InputError(f"no IMU data after the initial time {init.time_s:.3f} s", source=stream.path)
        if glitches:
            warn_glitches(glitches, str(stream.path))
        end = fw.finish()
        fwd_rows = forward.array()
        smoothed, seconds = _smooth_backward(store, fwd_rows, counts, progress)
    timing = dict(end["timing"])
    timing["smoothing_s"] = seconds
    timing["total_s"] += seconds
    out = {"forward": fwd_rows, "smoothed": smoothed, "updates": updates.array(), "timing": timing,
           "gnss_outside": end["gnss_outside"], "nominal": None}
    if meta is not None:
        meta["imu_glitches"] = glitches
        meta["imu_records"] = stream.records
        meta["streamed"] = {"chunk_s": stream.chunk_s, "chunks": len(counts), "margin_s": MARGIN_S,
                            "smoother_records_mb": round(len(fwd_rows) * _core.SMOOTHER_RECORD * 8 / 1e6, 1),
                            "smoother_records_on_disk": store.on_disk}
    return ig.solution_of(out, init, still[0] / max(still[1], 1), alignment, week)


def _expected_epochs(stream: ImuStream, cfg: Config, fixes: int) -> int:
    """The forward epochs a streamed file will give, from its size (for one allocation)."""
    with stream.path.open("rb") as f:
        head = f.read(HEAD_BYTES)
    records = stream.size_bytes / max(len(head) / max(head.count(b"\n"), 1), 1.0)
    return int(records / stream.rate_hz * cfg.get("filter", "covariance_rate_hz") * 1.02) + fixes + 16


class Rows:
    """Rows appended chunk by chunk into one array (grown by half when full): a long run's
    results in one block. Kept as a list of each chunk's arrays, they sat between the chunks'
    temporaries and fragmented the heap (25 MB of resident memory an hour, measured)."""

    def __init__(self, cols: int, capacity: int):
        self.a = np.empty((max(capacity, 1), cols))
        self.n = 0

    def append(self, x: np.ndarray) -> None:
        need = self.n + len(x)
        if need > len(self.a):
            grown = np.empty((max(need, len(self.a) * 3 // 2), self.a.shape[1]))
            grown[:self.n] = self.a[:self.n]
            self.a = grown
        self.a[self.n:need] = x
        self.n = need

    def array(self) -> np.ndarray:
        return self.a[:self.n]


class Store:
    """The smoother's records, in memory up to ``budget_bytes`` and then all in a scratch file
    in ``folder`` (removed when closed)."""

    def __init__(self, budget_bytes: float, folder: Path | None):
        self.budget, self.folder = budget_bytes, folder
        self.parts: list[np.ndarray] = []
        self.bytes = 0
        self.file: IO[bytes] | None = None

    @property
    def on_disk(self) -> bool:
        return self.file is not None

    def append(self, records: np.ndarray) -> None:
        self.bytes += records.nbytes
        if self.file is None and self.bytes > self.budget:
            if self.folder is not None:
                Path(self.folder).mkdir(parents=True, exist_ok=True)
            f = self.file = tempfile.TemporaryFile(dir=self.folder, prefix="landnav-smoother-")
            for p in self.parts:
                p.tofile(f)
            self.parts = []
        if self.file is not None:
            records.tofile(self.file)
        else:
            self.parts.append(records)

    def read(self, j: int, a: int, b: int, stride: int) -> np.ndarray:
        """The records of the ``j``-th append, ``a`` to ``b`` in the store's numbering (in
        memory, given up: the backward pass reads each once)."""
        if self.file is None:
            part, self.parts[j] = self.parts[j], np.empty((0, stride))
            return part
        self.file.seek(a * stride * 8)
        return np.fromfile(self.file, dtype=np.float64, count=(b - a) * stride).reshape(b - a, stride)

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc: object) -> None:
        if self.file is not None:
            self.file.close()


def _smooth_backward(store: Store, forward: np.ndarray, counts: list[int],
                     progress: Progress | None) -> tuple[np.ndarray, float]:
    """The RTS pass over the stored records, a forward chunk at a time, last first."""
    import time
    started = time.perf_counter()
    stride = _core.SMOOTHER_RECORD
    ends = np.cumsum(counts)
    out = np.empty_like(forward)
    carry = None
    for j in range(len(counts) - 1, -1, -1):
        a, b = int(ends[j] - counts[j]), int(ends[j])
        records = store.read(j, a, b, stride)
        carried = float(forward[b, 0]) if b < len(forward) else float("nan")
        try:
            out[a:b], carry = _core.smooth_chunk(records, forward[a:b], carry, carried)
        except RuntimeError as e:
            raise InputError(str(e)) from None
        if progress:
            progress("smoothing", 1 - a / len(forward))
    return out, time.perf_counter() - started
