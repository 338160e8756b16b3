"""A KF-GINS IMU text file read a chunk at a time (a drive of days: processing/stream.py),
checked as :func:`landnav.io.read_imu` checks a whole file, with the file's own lines in
every message."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from landnav.errors import InputError, warn_counted
from landnav.io.table import parse_table
from landnav.types import ImuIncrements

if TYPE_CHECKING:
    from landnav.config import Config

# the alignment looks for a standstill and then a straight chord of track: minutes at most
HEAD_S = 900.0
HEAD_BYTES = 1 << 16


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
    block_bytes: int = 0      # bytes per read; 0: about chunk_s of data (tests and fuzzing cut finer)

    @property
    def size_bytes(self) -> int:
        return self.path.stat().st_size

    def _block_bytes(self) -> int:
        if self.block_bytes > 0:
            return self.block_bytes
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
        return join_imu(parts)

    def chunks(self, warn: bool = True, read: Callable[[int], None] | None = None) -> Iterator[ImuIncrements]:
        """The records in chunks, checked as :func:`landnav.io.read_imu` checks a whole file:
        times increase across chunks, gaps are counted (one warning at the end) or, with
        ``strict``, an error. ``read(n)``: told the bytes read after each block."""
        try:
            f = self.path.open("rb")
        except FileNotFoundError:
            raise InputError("file not found", source=self.path) from None
        except IsADirectoryError:
            raise InputError("is a directory, not a file", source=self.path) from None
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
                if piece and not piece.isspace():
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


def join_imu(parts: list[ImuIncrements]) -> ImuIncrements:
    """Consecutive pieces of one IMU record as one."""
    if len(parts) == 1:
        return parts[0]
    lines = None if any(p.lines is None for p in parts) else np.concatenate([p.lines for p in parts])
    return ImuIncrements(np.concatenate([p.time_s for p in parts]), np.concatenate([p.dtheta_b for p in parts]),
                         np.concatenate([p.dv_b for p in parts]), parts[0].source, lines, parts[0].first_dt_s)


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
        return bool(imu_path.stat().st_size > cfg.get("processing", "stream_above_mb") * 1e6)
    except OSError:
        return False


def stream_of(cfg: Config, imu_path: Path, strict: bool) -> ImuStream:
    """The stream of a run's IMU file, as its configuration sets it."""
    i = cfg.values["input"]
    return ImuStream(imu_path, cfg.get("processing", "stream_chunk_s"), i["imu_rate_hz"], i["start_s"], i["end_s"], strict)
