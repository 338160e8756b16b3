"""Whitespace-separated numeric tables: a fast reader with exact diagnostics, an atomic writer.

The fast path hands the file's bytes to the Rust core (``landnav_core::text``: one pass,
Rust's correctly rounded float parser, the line of every row kept). Only when that refuses
the table (a bad token, a non-finite value, another width) is the file read again, by
pandas and then line by line in Python, to name the first bad line precisely, so good files
never pay for the diagnostics. The writer formats in the core too, digit for digit what
Python's ``%`` formatting writes (``%.Nf``, ``%.Ne`` and ``%d`` of whole numbers), or the
shortest digits that read back bit for bit (:data:`SHORTEST`).
"""

from __future__ import annotations

import io
import math
import mmap
import os
import stat
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from landnav.errors import InputError


def _data_line_numbers(raw: bytes) -> np.ndarray:
    """1-based numbers of the lines that hold data (not blank, not only a comment)."""
    return np.array([i for i, line in enumerate(raw.splitlines(), 1)
                     if line.split(b"#", 1)[0].strip()], dtype=np.int64)


def _fast_line_numbers(raw: bytes, n: int) -> np.ndarray | None:
    """Line numbers when comments and blank lines occur only at the top (the usual layout);
    None when the file needs the exact scan. Scans with numpy: bytes searches are slower."""
    buf = np.frombuffer(raw, dtype=np.uint8)
    ends = np.flatnonzero(buf == 10)
    starts = np.concatenate(([0], ends + 1))
    top = 0
    while top < len(starts) and not raw[starts[top]:starts[top] + 4096].split(b"\n", 1)[0].split(b"#", 1)[0].strip():
        top += 1
        if top > 1000:  # a long commented preamble: let the exact scan handle it
            return None
    body = starts[top]
    if (buf[body:] == 35).any():
        return None
    lengths = np.diff(np.concatenate((starts[top:], [len(raw) + 1]))) - 1   # without the newline
    lengths = lengths[:-1] if raw.endswith(b"\n") else lengths
    if len(lengths) != n or (lengths <= 1).any():  # blank (or "\r"-only) lines inside
        return None
    return np.arange(top + 1, top + n + 1)


def _diagnose(path: Path, raw: bytes, ncols: Sequence[int]) -> InputError:
    """Find the first line that makes the table unusable and describe it."""
    width = None
    for lineno, line in enumerate(raw.decode("utf-8", errors="replace").splitlines(), 1):
        fields = line.split("#", 1)[0].split()
        if not fields:
            continue
        if width is None:
            if len(fields) not in ncols:
                return InputError(f"expected {_columns(ncols)} columns, found {len(fields)}",
                                  source=path, line=lineno)
            width = len(fields)
        elif len(fields) != width:
            return InputError(f"expected {width} columns like the lines before, found {len(fields)}",
                              source=path, line=lineno)
        for k, f in enumerate(fields, 1):
            try:
                v = float(f)
            except ValueError:
                return InputError(f"column {k}: {f!r} is not a number", source=path, line=lineno)
            if not math.isfinite(v):
                return InputError(f"column {k}: {f!r} is not a finite number", source=path, line=lineno)
    if width is None:
        return InputError("no data lines (only blanks or comments)", source=path)
    return InputError("could not be parsed", source=path)


def _columns(ncols: Sequence[int]) -> str:
    return " or ".join(str(n) for n in ncols)


def read_table(path: str | Path, ncols: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
    """Read a numeric table.

    Returns
    -------
    data : ndarray, shape (n, k), float64, with ``k`` in ``ncols``
    lines : ndarray of int, shape (n,)
        The file line of each row, for messages.
    """
    path = Path(path)
    try:
        f = path.open("rb")
    except FileNotFoundError:
        raise InputError("file not found", source=path) from None
    except IsADirectoryError:
        raise InputError("is a directory, not a file", source=path) from None
    with f:
        st = os.fstat(f.fileno())
        # a regular file is mapped, not read: the core parses the page cache in place (a read
        # copied 117 MB for an hour at 200 Hz into 28 000 fresh pages). The file's size is fixed
        # at the mapping: a log still being appended to is read up to there (one cut short by
        # another program while it is parsed would end the process with SIGBUS, as for any
        # mapped reader). A pipe, an empty file or a file system that cannot map is read.
        if stat.S_ISREG(st.st_mode) and st.st_size > 0:
            try:
                raw = mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ)
            except (OSError, ValueError):
                pass
            else:
                with raw:
                    return parse_table(raw, path, ncols)
        return parse_table(f.read(), path, ncols)


def read_table_head(path: str | Path, ncols: Sequence[int], until: float, column: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """The rows of a table up to the first whose ``column`` reaches ``until`` (and a little
    beyond), reading the file in growing pieces: a truth's first epoch needs the first lines
    of a file, not its 100 MB."""
    path = Path(path)
    size = 1 << 16
    try:
        with path.open("rb") as f:
            while True:
                f.seek(0)
                raw = f.read(size)
                whole = len(raw) < size
                if not whole:
                    raw = raw[: raw.rfind(b"\n") + 1]
                d, lines = parse_table(raw, path, ncols)
                if whole or (len(d) and d[-1, column] >= until):
                    return d, lines
                size *= 4
    except FileNotFoundError:
        raise InputError("file not found", source=path) from None
    except IsADirectoryError:
        raise InputError("is a directory, not a file", source=path) from None


def parse_table(raw: bytes | mmap.mmap, path: Path, ncols: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
    """:func:`read_table` on the file's bytes (or the file mapped read-only)."""
    from landnav import _core
    fast = _core.parse_table(raw, list(ncols))
    if fast is not None:
        return fast[0], fast[1].view(np.int64)   # line numbers < 2^63: the same bits
    raw = bytes(raw)   # the diagnostics below need bytes' methods; a bad file's copy is cheap
    if not raw.strip():
        raise InputError("file is empty", source=path)
    import pandas as pd   # the slow path only: an import of 0.2 s that good files skip
    try:
        data = pd.read_csv(io.BytesIO(raw), sep=r"\s+", header=None, comment="#",
                           dtype=np.float64, engine="c", skip_blank_lines=True).to_numpy()
    except (ValueError, pd.errors.ParserError, pd.errors.EmptyDataError):
        data = None
    if data is None or data.shape[1] not in ncols or not np.isfinite(data).all():
        raise _diagnose(path, raw, ncols)
    lines = _fast_line_numbers(raw, len(data))
    if lines is None:
        lines = _data_line_numbers(raw)
    return np.ascontiguousarray(data), lines


def format_rows(columns: Sequence[np.ndarray], formats: Sequence[str]) -> bytes:
    """Columns (each (n,) or (n, k)) as text lines with per-column printf formats."""
    n = len(columns[0])
    cols = [np.asarray(c).reshape(n, -1) for c in columns]
    fmts = []
    for c, f in zip(cols, formats):
        fmts.extend([f] * c.shape[1])
    specs = [_spec(f) for f in fmts]
    whole = all(np.array_equal(c, np.round(c)) for c, f in zip(cols, formats) if f == "%d")
    if all(s is not None for s in specs) and whole:
        from landnav import _core
        # the arrays as they are (read in place by the core; a copy only of what is not float64 rows)
        return _core.format_table([np.ascontiguousarray(c, dtype=np.float64) for c in cols], specs)
    fmt = " ".join(fmts) + "\n"
    # tolist() gives Python ints and floats: the %-formatting below then runs at C speed
    rows = list(zip(*[col.tolist() for c in cols for col in c.T]))
    return "".join(map(fmt.__mod__, rows)).encode()


BLOCK_VALUES = 1 << 19   # numbers formatted at a time: 4 MB of float64, 5-10 MB of text


class TableWriter:
    """A table written in pieces (``write`` per block of rows), all or nothing: to a temporary
    file beside ``path``, renamed on a clean ``close`` (or the end of a ``with`` block)."""

    def __init__(self, path: str | Path, header: Sequence[str] = ()):
        self.path = Path(path)
        self.tmp = self.path.with_name(f".{self.path.name}.tmp")
        self.f = self.tmp.open("wb")
        self.f.write("".join(f"# {h}\n" for h in header).encode())

    def write(self, columns: Sequence[np.ndarray], formats: Sequence[str]) -> None:
        # in blocks of about BLOCK_VALUES numbers: each block's text is made and written while
        # it is in the cache, in memory freed by the block before (the hour's nav as one text
        # of 100 MB faulted 49 000 fresh pages and took 0.1-0.3 s more)
        cols = [np.asarray(c) for c in columns]
        n = len(cols[0])
        width = sum(int(np.prod(c.shape[1:], dtype=int)) for c in cols)
        step = max(1024, BLOCK_VALUES // max(width, 1))
        for a in range(0, n, step):
            self.f.write(format_rows([c[a:a + step] for c in cols], formats))

    def write_bytes(self, data: bytes) -> None:
        self.f.write(data)

    def close(self, ok: bool = True) -> None:
        self.f.close()
        try:
            if ok:
                os.replace(self.tmp, self.path)
        finally:
            if self.tmp.exists():
                self.tmp.unlink()

    def __enter__(self) -> TableWriter:
        return self

    def __exit__(self, kind, value, tb) -> None:
        self.close(ok=kind is None)


def write_table(path: str | Path, columns: Sequence[np.ndarray], formats: Sequence[str],
                header: Sequence[str] = ()) -> None:
    """Write columns with per-column printf formats; all or nothing (temporary file + rename)."""
    with TableWriter(path, header) as w:
        w.write(columns, formats)


SHORTEST = "%r"   # the fewest digits that read back bit for bit, e-notation (the core's Spec::Shortest)


def _spec(fmt: str) -> tuple[str, int] | None:
    """``%.Nf`` -> ("f", N), ``%.Ne`` -> ("e", N), ``%d`` -> ("f", 0) (of whole numbers),
    :data:`SHORTEST` -> ("r", 0)."""
    if fmt == "%d":
        return ("f", 0)
    if fmt == SHORTEST:
        return ("r", 0)
    if fmt.startswith("%.") and fmt[-1] in "fe" and fmt[2:-1].isdigit():
        return (fmt[-1], int(fmt[2:-1]))
    return None


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write ``data`` all or nothing: to a temporary file beside ``path``, then rename."""
    with TableWriter(path) as w:
        w.write_bytes(data)


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write ``text`` all or nothing (see :func:`atomic_write_bytes`)."""
    atomic_write_bytes(path, text.encode())
