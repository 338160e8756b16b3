"""The errors and warnings landnav raises on bad input.

Every problem with input data names where it is: the file and line for text files, the sample
index for arrays, and what is wrong. Recoverable damage is a :class:`DataWarning` that says how
many places were affected and where the first ones are.
"""

from __future__ import annotations

import threading
import warnings
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path


class InputError(ValueError):
    """Bad input data: a file, line or sample that cannot be used as it is."""

    def __init__(self, message: str, *, source: str | Path | None = None, line: int | None = None):
        self.source = str(source) if source is not None else None
        self.line = line
        self.reason = message
        where = ""
        if self.source is not None:
            where = self.source + (f", line {line}" if line is not None else "") + ": "
        elif line is not None:
            where = f"line {line}: "
        super().__init__(where + message)


class DataWarning(UserWarning):
    """Recoverable damage in input data (gaps, skipped lines), with counts and places."""


def warn_counted(what: str, places: Sequence[str], source: str | Path | None = None) -> None:
    """Warn once about ``len(places)`` occurrences of ``what``, listing the first few."""
    shown = ", ".join(places[:5]) + (", ..." if len(places) > 5 else "")
    prefix = f"{source}: " if source is not None else ""
    _warn(f"{prefix}{len(places)} {what}: {shown}")


def warn_data(message: str, source: str | Path | None = None) -> None:
    """One recoverable problem of the input, said once (a placeholder column, a rescaled clock)."""
    prefix = f"{source}: " if source is not None else ""
    _warn(prefix + message)


_thread = threading.local()


@contextmanager
def recorded_data_warnings() -> Iterator[list[str]]:
    """The messages of the DataWarnings that this thread gives in the block, in order (a batch's
    drive keeps them in its summary row). They are warned as well. The record is kept per
    thread, so that drives on one worker's threads keep theirs apart (``warnings.catch_warnings``
    is one state for the whole process)."""
    before = getattr(_thread, "log", None)
    log: list[str] = []
    _thread.log = log
    try:
        yield log
    finally:
        _thread.log = before


def _warn(text: str) -> None:
    log = getattr(_thread, "log", None)
    if log is not None:
        log.append(text)
    warnings.warn(text, DataWarning, stacklevel=4)   # where warn_counted / warn_data was called
