"""A run's measurement updates, one row each, as numpy columns.

Not a DataFrame: importing pandas takes 0.4-0.6 s, a sixth of processing an hour of 200 Hz
data, and a run needs only masks and counts of its updates. :meth:`Updates.frame` gives a
DataFrame for the report and for users; ``updates.csv`` is written here, byte for byte what
``DataFrame.to_csv(float_format="%.12g")`` writes (tested).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from landnav.processing.states import INNOVATION_UNITS, UPDATE_COLUMNS, UPDATE_KINDS

if TYPE_CHECKING:
    import pandas as pd

FLOATS = ("time_s", "innovation_1", "innovation_2", "innovation_3", "nis", "normalised_innovation")
COLUMNS = ("time_s", "kind", "dim", "innovation_1", "innovation_2", "innovation_3", "nis", "normalised_innovation",
           "accepted", "forced")


@dataclass(frozen=True, eq=False)
class Updates:
    """Every update of a run in the order the filter made them: its time, kind (a name of
    ``UPDATE_KINDS``), rows, innovation (unused rows NaN), NIS, sqrt(NIS / dim), whether the
    gate accepted it and whether the recovery forced it in; tightly coupled, the satellite of
    each pseudorange and Doppler ("G05"; "" for the other kinds). Indexing with a mask or
    indices gives the selected rows; ``len`` is the row count."""

    time_s: np.ndarray
    kind: np.ndarray
    dim: np.ndarray
    innovation_1: np.ndarray
    innovation_2: np.ndarray
    innovation_3: np.ndarray
    nis: np.ndarray
    normalised_innovation: np.ndarray
    accepted: np.ndarray
    forced: np.ndarray
    satellite: np.ndarray | None = None

    @classmethod
    def empty(cls) -> Updates:
        """No update at all (an engine that makes none: thesis mode)."""
        return cls.from_engine(np.zeros((0, len(UPDATE_COLUMNS))))

    @classmethod
    def from_engine(cls, rows: np.ndarray, satellite: np.ndarray | None = None) -> Updates:
        """From the engine's updates rows (the columns of ``_core.UPDATE_COLUMNS``) and, tightly
        coupled, each row's satellite name."""
        col = {name: rows[:, i] for name, i in UPDATE_COLUMNS.items()}
        dim = col["dim"].astype(int)
        return cls(col["time_s"], np.array(UPDATE_KINDS)[col["kind"].astype(int)], dim, col["innovation_1"],
                   np.where(dim >= 2, col["innovation_2"], np.nan), np.where(dim >= 3, col["innovation_3"], np.nan),
                   col["nis"], np.sqrt(col["nis"] / dim), col["accepted"] > 0.5, col["forced"] > 0.5, satellite)

    @classmethod
    def from_frame(cls, table: pd.DataFrame) -> Updates:
        """From a table with these columns (``updates.csv`` read back; a folder written before
        the forced column had none: no update forced)."""
        n = len(table)
        forced = table["forced"].to_numpy(bool) if "forced" in table else np.zeros(n, bool)
        sat = table["satellite"].fillna("").to_numpy(str) if "satellite" in table else None
        return cls(table["time_s"].to_numpy(float), table["kind"].to_numpy(str),
                   table["dim"].to_numpy(int), *(table[c].to_numpy(float) for c in FLOATS[1:]),
                   table["accepted"].to_numpy(bool), forced, sat)

    def __len__(self) -> int:
        return len(self.time_s)

    def __getitem__(self, rows: Any) -> Updates:
        return Updates(*(getattr(self, c)[rows] for c in COLUMNS),
                       None if self.satellite is None else self.satellite[rows])

    def kinds(self) -> list[str]:
        """The kinds present, in the order of their first update."""
        names, first = np.unique(self.kind, return_index=True)
        return [str(k) for k in names[np.argsort(first)]]

    def equals(self, other: Updates) -> bool:
        """Every column equal, NaN where the other has NaN."""
        same_sat = (self.satellite is None) == (other.satellite is None) and (
            self.satellite is None or np.array_equal(self.satellite, other.satellite))
        return same_sat and all(np.array_equal(getattr(self, c), getattr(other, c), equal_nan=c in FLOATS)
                                for c in COLUMNS)

    def frame(self) -> pd.DataFrame:
        import pandas as pd
        cols = {c: getattr(self, c) for c in COLUMNS}
        if self.satellite is not None:
            cols["satellite"] = self.satellite
        return pd.DataFrame(cols)

    def pseudoranges_per_epoch(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Tightly coupled: each epoch with pseudoranges, its satellites accepted and rejected."""
        pr = self.kind == "pseudorange"
        t, inv = np.unique(np.asarray(self.time_s[pr], dtype=float), return_inverse=True)
        used = np.bincount(inv, weights=self.accepted[pr], minlength=len(t)).astype(int)
        return t, used, np.bincount(inv, minlength=len(t)) - used

    def per_satellite(self) -> dict[str, dict[str, int]]:
        """Tightly coupled: per satellite, its pseudoranges and Dopplers accepted and rejected."""
        if self.satellite is None:
            return {}
        out: dict[str, dict[str, int]] = {}
        for name in sorted(set(self.satellite[self.satellite != ""])):
            m = self.satellite == name
            out[str(name)] = {f"{k}_{w}": int((m & (self.kind == k) & (self.accepted == (w == "accepted"))).sum())
                              for k in ("pseudorange", "doppler") for w in ("accepted", "rejected")}
        return out

    def write_csv(self, path: Path, block: int = 65536) -> None:
        """``updates.csv`` with each kind's innovation unit, ``block`` rows at a time (a day's
        updates as one string would be 100 MB), all or nothing. Floats as ``%.12g``, NaN
        empty, booleans True/False: what pandas writes, without importing it. Formatted in
        the core, the names and flags as labels of small codes (in Python, at 1.1 us a
        number, it took a tenth of a 10-minute drive's time at 200 Hz)."""
        from landnav import _core
        names, code = np.unique(self.kind, return_inverse=True)
        k = len(names)
        labels = [*map(str, names), *(INNOVATION_UNITS[str(n)] for n in names), "False", "True"]
        specs = [("g", 12), ("l", 0), ("f", 0), *[("g", 12)] * (len(FLOATS) - 1), ("l", 0), ("l", 0), ("l", 0)]
        head = COLUMNS + ("innovation_unit",)
        if self.satellite is not None:       # tightly coupled: each satellite's name, after the unit
            sats, sat_code = np.unique(self.satellite, return_inverse=True)
            sat_code = sat_code + len(labels)
            labels += [*map(str, sats)]
            specs.append(("l", 0))
            head += ("satellite",)
        tmp = path.with_name(f".{path.name}.tmp")
        try:
            with open(tmp, "wb") as f:
                f.write((",".join(head) + "\n").encode())
                for a in range(0, len(self), block):
                    u, c = self[a:a + block], code[a:a + block]
                    extra = [sat_code[a:a + block]] if self.satellite is not None else []
                    rows = np.column_stack([u.time_s, c, u.dim, *(getattr(u, f) for f in FLOATS[1:]),
                                            u.accepted + 2 * k, u.forced + 2 * k, c + k, *extra]
                                           ).astype(np.float64, copy=False)
                    f.write(_core.format_table([rows], specs, sep=",", nan="", labels=labels))
            tmp.replace(path)
        finally:
            tmp.unlink(missing_ok=True)
