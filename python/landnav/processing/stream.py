"""Drives of days: the KF-GINS IMU text read, prepared and filtered a chunk at a time, the
smoother's records kept on disk, so memory stays bounded by the chunk and the 5 Hz results.

An hour at 200 Hz is 720 000 IMU records (40 MB as arrays, 100 MB as text) and 18 000 smoother
records (5.5 kB each: 100 MB); a whole run of a day holds 24 times that. Streamed, the run
holds two chunks of IMU records (``processing.stream_chunk_s``, 30 min by default), writes each
chunk's smoother records to a scratch file beside the results as the forward pass makes them,
and reads them back a chunk at a time, last first, for the RTS pass
(``landnav_core::smoother::rts_chunk``: the same numbers as one pass). What stays in memory
for the whole run are the forward and smoothed epochs at the covariance rate (43 numbers each,
70 MB a day each) and the updates.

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
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from landnav import _core
from landnav.config import Config
from landnav.errors import InputError, warn_counted
from landnav.io.table import parse_table
from landnav.types import GnssPositions, Inclinometer, ImuIncrements, Odometer

MARGIN_S = 30.0
# the alignment looks for a standstill and then a straight chord of track: minutes at most
HEAD_S = 900.0
HEAD_BYTES = 1 << 16

Progress = Callable[[str, float], None]      # (stage, fraction done)


@dataclass
class ImuStream:
    """A KF-GINS IMU text file read in chunks of about ``chunk_s`` of data."""

    path: Path
    chunk_s: float
    rate_hz: float
    start_s: float = 0.0
    end_s: float = -1.0
    strict: bool = False
    max_gap_intervals: float = 5.0
    records: int = 0          # read by the last pass of chunks()

    @property
    def size_bytes(self) -> int:
        return self.path.stat().st_size

    def _block_bytes(self) -> int:
        with self.path.open("rb") as f:
            head = f.read(HEAD_BYTES)
        per_line = len(head) / max(head.count(b"\n"), 1)
        return max(1 << 16, int(self.chunk_s * self.rate_hz * per_line))

    def head(self) -> ImuIncrements:
        """The first ``HEAD_S`` of the data, or the first chunk if longer: what the alignment,
        the GNSS lag and an "auto" mounting are found from."""
        parts = []
        for c in self.chunks(warn=False):
            parts.append(c)
            if c.time_s[-1] - parts[0].time_s[0] >= HEAD_S:
                break
        return _join(parts)

    def chunks(self, warn: bool = True, read: Callable[[int], None] | None = None) -> Iterator[ImuIncrements]:
        """The records in chunks, checked as :func:`landnav.io.read_imu` checks a whole file:
        times increase across chunks, gaps are counted (one warning at the end) or, with
        ``strict``, an error. ``read(n)``: told the bytes read after each block."""
        try:
            f = self.path.open("rb")
        except FileNotFoundError:
            raise InputError("file not found", source=self.path) from None
        block = self._block_bytes()
        self.records = 0
        lines_before = 0
        rest = b""
        prev_t: float | None = None
        nominal_dt: float | None = None
        gaps: list[str] = []
        with f:
            while True:
                new = f.read(block)
                if read is not None:
                    read(len(new))
                data = rest + new
                if new:
                    cut = data.rfind(b"\n") + 1
                    if cut == 0:       # a line longer than the block: read on
                        rest = data
                        continue
                    piece, rest = data[:cut], data[cut:]
                else:
                    piece, rest = data, b""
                if piece.strip():
                    imu = self._parse(piece, lines_before, prev_t)
                    if imu is not None:
                        if nominal_dt is None:
                            nominal_dt = imu.nominal_dt_s
                        gaps += self._gaps(imu, prev_t, nominal_dt)
                        prev_t = float(imu.time_s[-1])
                        self.records += len(imu)
                        kept = self._within(imu)
                        if kept is not None:
                            yield kept
                        if self.end_s > 0 and prev_t > self.end_s:
                            break
                lines_before += piece.count(b"\n")
                if not new:
                    break
        if prev_t is None:
            raise InputError("no data lines (only blanks or comments)", source=self.path)
        if gaps and warn:
            warn_counted(f"gaps longer than {self.max_gap_intervals:g} sample intervals ({nominal_dt:.6g} s)", gaps,
                         source=self.path)

    def _parse(self, piece: bytes, lines_before: int, prev_t: float | None) -> ImuIncrements | None:
        try:
            d, lines = parse_table(piece, self.path, (7,))
        except InputError as e:
            if e.reason.startswith("no data lines"):
                return None       # a block of comments only
            raise InputError(e.reason, source=self.path,
                             line=None if e.line is None else e.line + lines_before) from None
        lines = lines + lines_before
        c = np.ascontiguousarray
        if prev_t is not None and not d[0, 0] > prev_t:
            what = "duplicate time stamp" if d[0, 0] == prev_t else "time goes backwards"
            raise InputError(f"{what}: {float(d[0, 0])!r} s after {prev_t!r} s", source=self.path, line=int(lines[0]))
        first_dt = None if prev_t is None else float(d[0, 0] - prev_t)
        return ImuIncrements(c(d[:, 0]), c(d[:, 1:4]), c(d[:, 4:7]), source=str(self.path), lines=lines,
                             first_dt_s=first_dt)

    def _gaps(self, imu: ImuIncrements, prev_t: float | None, nominal_dt: float) -> list[str]:
        t = imu.time_s if prev_t is None else np.concatenate(([prev_t], imu.time_s))
        d = np.diff(t)
        at = np.flatnonzero(d > self.max_gap_intervals * nominal_dt)
        if not len(at):
            return []
        rec = at + (0 if prev_t is not None else 1)     # the record after each gap
        assert imu.lines is not None
        if self.strict:
            raise InputError(f"gap of {d[at[0]]:.6g} s: longer than {self.max_gap_intervals:g} sample intervals "
                             f"({nominal_dt:.6g} s)", source=self.path, line=int(imu.lines[rec[0]]))
        return [f"line {imu.lines[i]} ({g:.6g} s after the previous record)" for i, g in zip(rec, d[at])]

    def _within(self, imu: ImuIncrements) -> ImuIncrements | None:
        """The records between input.start_s and input.end_s (as a whole run slices them)."""
        keep = np.ones(len(imu), dtype=bool)
        if self.start_s > 0:
            keep &= imu.time_s >= self.start_s - 1e-9
        if self.end_s > 0:
            keep &= imu.time_s <= self.end_s + 1e-9
        if keep.all():
            return imu
        if not keep.any():
            return None
        k = int(np.argmax(keep))
        first = imu.dt_s[k]
        return ImuIncrements(imu.time_s[keep], imu.dtheta_b[keep], imu.dv_b[keep], imu.source,
                             None if imu.lines is None else imu.lines[keep], float(first))


def wants_stream(cfg: Config, imu_path: Path | None, fmt: str) -> bool:
    """Whether a run streams its IMU file (``processing.stream``; "auto": a KF-GINS text file
    over ``processing.stream_above_mb``)."""
    mode = cfg.get("processing", "stream")
    if mode == "off" or imu_path is None:
        return False
    if fmt != "kfgins":
        if mode == "on":
            raise InputError(f"processing.stream = \"on\" reads KF-GINS IMU text; this file is {fmt}", source=imu_path)
        return False
    if mode == "on":
        return True
    try:
        return imu_path.stat().st_size > cfg.get("processing", "stream_above_mb") * 1e6
    except OSError:
        return False


def stream_of(cfg: Config, imu_path: Path, strict: bool) -> ImuStream:
    i = cfg.values["input"]
    return ImuStream(imu_path, cfg.get("processing", "stream_chunk_s"), i["imu_rate_hz"], i["start_s"], i["end_s"], strict)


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
        yield _join(parts), lo, lo + len(cur)
        prev, cur = cur, nxt


def _tail(imu: ImuIncrements, m: int) -> ImuIncrements:
    k = max(len(imu) - m, 0)
    first = imu.dt_s[k]
    return ImuIncrements(imu.time_s[k:], imu.dtheta_b[k:], imu.dv_b[k:], imu.source,
                         None if imu.lines is None else imu.lines[k:], float(first))


def _head(imu: ImuIncrements, m: int) -> ImuIncrements:
    return ImuIncrements(imu.time_s[:m], imu.dtheta_b[:m], imu.dv_b[:m], imu.source,
                         None if imu.lines is None else imu.lines[:m], imu.first_dt_s)


def _join(parts: list[ImuIncrements]) -> ImuIncrements:
    if len(parts) == 1:
        return parts[0]
    lines = None if any(p.lines is None for p in parts) else np.concatenate([p.lines for p in parts])
    return ImuIncrements(np.concatenate([p.time_s for p in parts]), np.concatenate([p.dtheta_b for p in parts]),
                         np.concatenate([p.dv_b for p in parts]), parts[0].source, lines, parts[0].first_dt_s)


def process_streamed(stream: ImuStream, head: ImuIncrements, gnss: GnssPositions, cfg: Config,
                     odometer: Odometer | None = None,
                     week: int | None = None, inclinometer: Inclinometer | None = None,
                     scratch_dir: Path | None = None, progress: Progress | None = None, meta: dict | None = None):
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
    glitches: list[dict] = []
    forward, updates = [], []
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
    if scratch_dir is not None:
        Path(scratch_dir).mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryFile(dir=scratch_dir, prefix="landnav-smoother-") as scratch:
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
            d["records"].tofile(scratch)
            counts.append(len(d["forward"]))
            forward.append(d["forward"])
            updates.append(d["updates"])
        if fw is None or still[1] == 0:
            raise InputError(f"no IMU data after the initial time {init.time_s:.3f} s", source=stream.path)
        if glitches:
            warn_glitches(glitches, str(stream.path))
        end = fw.finish()
        fwd_rows = np.concatenate(forward)
        del forward
        smoothed, seconds = _smooth_backward(scratch, fwd_rows, counts, progress)
    timing = dict(end["timing"])
    timing["smoothing_s"] = seconds
    timing["total_s"] += seconds
    out = {"forward": fwd_rows, "smoothed": smoothed, "updates": np.concatenate(updates), "timing": timing,
           "gnss_outside": end["gnss_outside"], "nominal": None}
    if meta is not None:
        meta["imu_glitches"] = glitches
        meta["imu_records"] = stream.records
        meta["streamed"] = {"chunk_s": stream.chunk_s, "chunks": len(counts), "margin_s": MARGIN_S,
                            "smoother_records_mb": round(len(fwd_rows) * _core.SMOOTHER_RECORD * 8 / 1e6, 1)}
    return ig.solution_of(out, init, still[0] / max(still[1], 1), alignment, week)


def _smooth_backward(scratch, forward: np.ndarray, counts: list[int],
                     progress: Progress | None) -> tuple[np.ndarray, float]:
    """The RTS pass over the scratch file's records, a forward chunk at a time, last first."""
    import time
    started = time.perf_counter()
    stride = _core.SMOOTHER_RECORD
    ends = np.cumsum(counts)
    out = np.empty_like(forward)
    carry = None
    for j in range(len(counts) - 1, -1, -1):
        a, b = int(ends[j] - counts[j]), int(ends[j])
        scratch.seek(a * stride * 8)
        records = np.fromfile(scratch, dtype=np.float64, count=(b - a) * stride).reshape(b - a, stride)
        carried = float(forward[b, 0]) if b < len(forward) else float("nan")
        try:
            out[a:b], carry = _core.smooth_chunk(records, forward[a:b], carry, carried)
        except RuntimeError as e:
            raise InputError(str(e)) from None
        if progress:
            progress("smoothing", 1 - a / len(forward))
    return out, time.perf_counter() - started
