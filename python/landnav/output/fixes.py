"""A single-point run's folder: ``gnss.txt`` (the fixes in the KF-GINS GNSS layout with velocity
and its std: what ``landnav process --gnss`` takes), ``epochs.csv`` (per fix, the satellites
used and excluded) and ``summary.json`` (counts, models, inputs)."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

from landnav.gnss.fixes import epoch_table, positions, summary
from landnav.gnss.spp import EpochFix
from landnav.io import write_gnss
from landnav.io.table import atomic_write_text


def write_fixes(folder: str | Path, fixes: list[EpochFix], counts: dict, inputs: dict,
                klobuchar_from: str | None) -> dict[str, Path]:
    """Writes the folder; returns the paths by name."""
    folder = Path(folder)
    paths = {k: folder / k for k in ("gnss.txt", "epochs.csv", "summary.json")}
    g, week = positions(fixes, inputs["observations"][0])
    write_gnss(paths["gnss.txt"], g)
    table = epoch_table(fixes)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(table)
    w.writerows(zip(*table.values()))
    atomic_write_text(paths["epochs.csv"], buf.getvalue())
    s = {"gps_week": week, "inputs": inputs} | summary(fixes, counts, klobuchar_from)
    atomic_write_text(paths["summary.json"], json.dumps(s, indent=1) + "\n")
    return paths
