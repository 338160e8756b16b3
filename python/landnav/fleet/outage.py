"""GNSS-outage studies on one drive: withhold the fixes in windows, run, and measure how far the
bridged (forward) and smoothed solutions wander from a reference during each outage."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from landnav.config import Config
from landnav.errors import InputError
from landnav.evaluate import outage_errors
from landnav.io.formats import RunInputs
from landnav.processing.integrate import Solution
from landnav.processing.pipeline import Windows, run
from landnav.trajectory import Trajectory


def windows_every(t_start: float, t_end: float, every_s: float, length_s: float, first_s: float | None = None) -> Windows:
    """Outage windows of ``length_s`` every ``every_s`` seconds (absolute times), the first
    starting ``first_s`` (default ``every_s``) after ``t_start``, all ending before ``t_end``."""
    if not (every_s > 0 and length_s > 0):
        raise InputError("--every and --length must be positive")
    out, a = [], t_start + (every_s if first_s is None else first_s)
    while a + length_s <= t_end:
        out.append((a, a + length_s))
        a += every_s
    if not out:
        raise InputError(f"no {length_s:g} s outage fits into {t_end - t_start:.1f} s of data")
    return out


def windows_for(inputs: RunInputs, relative: Windows | None = None, every_s: float | None = None,
                length_s: float | None = None) -> Windows:
    """Absolute outage windows: ``relative`` ones (s from the start of the IMU data), or one of
    ``length_s`` every ``every_s``."""
    t0, t1 = float(inputs.imu.time_s[0]), float(inputs.imu.time_s[-1])
    if relative is not None and every_s is None and length_s is None:
        if not relative:
            raise InputError("no outage window given")
        return [(t0 + a, t0 + b) for a, b in relative]
    if relative is None and every_s is not None and length_s is not None:
        return windows_every(t0, t1, every_s, length_s)
    raise InputError("give --outages, or --every with --length")


@dataclass
class OutageStudy:
    table: pd.DataFrame     # one row per outage: start, end, max and RMS horizontal error of each pass
    growth: pd.DataFrame    # error against time into the outage, by pass (per second, mean and max)
    solution: Solution      # the run with the fixes withheld
    reference_kind: str

    def summary(self) -> dict:
        t = self.table
        return {"reference": self.reference_kind, "outages": len(t),
                "forward_max_m": float(t.forward_max_m.max()), "smoothed_max_m": float(t.smoothed_max_m.max()),
                "forward_mean_of_max_m": float(t.forward_max_m.mean()),
                "smoothed_mean_of_max_m": float(t.smoothed_max_m.mean())}


def study(inputs: RunInputs, cfg: Config, windows: Windows, reference: Trajectory | None = None,
          progress=None) -> OutageStudy:
    """Run with the fixes inside ``windows`` (absolute times) withheld and compare both passes
    with ``reference`` (a truth), or else with the smoothed solution of the run with all GNSS;
    ``progress(stage, fraction)`` is told each pass of each run."""
    def told(what: str):
        return None if progress is None else (lambda stage, f: progress(f"{what}: {stage}", f))
    if cfg.get("processing", "mechanization") == "thesis":
        raise InputError("an outage study measures how the GNSS/INS filter bridges withheld fixes; "
                         "processing.mechanization = \"thesis\" uses no fixes")
    kind = "truth"
    if reference is None:
        full = run(inputs, cfg, progress=told("the reference run with all GNSS"))
        reference = full.smoothed
        kind = "smoothed solution with all GNSS"
    sol = run(inputs, cfg, withhold=windows, progress=told(f"the run with {len(windows)} outages"))
    table, curve = outage_errors(sol, reference, windows)
    return OutageStudy(table, curve, sol, kind)


def write_study(res: OutageStudy, out: str | Path) -> dict[str, Path]:
    """The run with the outages as a results folder (write_run), outages.csv, outage_growth.csv
    and .png; summary.json holds the outage summary under "outage_study"."""
    from landnav.output.results import write_run
    from landnav.plotting.analysis import plot_outage_growth
    out = Path(out)
    paths = write_run(res.solution, out, {"outage_study": res.summary()})
    paths["outages.csv"] = out / "outages.csv"
    paths["outage_growth.csv"] = out / "outage_growth.csv"
    res.table.to_csv(paths["outages.csv"], index=False, float_format="%.4f")
    res.growth.to_csv(paths["outage_growth.csv"], index=False, float_format="%.4f")
    paths["outage_growth.png"] = plot_outage_growth(res.growth, out / "outage_growth.png")
    return paths
