"""What a results folder says, as tables: GNSS outages, std statistics, update statistics,
errors against a truth. The plots and the report draw these; nothing here navigates."""

from __future__ import annotations

import numpy as np
import pandas as pd

from landnav.evaluate import compare
from landnav.processing.states import normalised_gate
from landnav.output.results import Results

POSITION_KINDS = ("gnss_position",)


def gnss_outages(res: Results) -> list[tuple[float, float]]:
    """Spans without an accepted GNSS position: the run's GNSS gaps (no accepted fix within 1.5
    fix intervals: processing.integrate.gnss_gaps)."""
    return [(float(g["start_s"]), float(g["end_s"])) for g in res.gaps()]


def std_stats(res: Results) -> pd.DataFrame:
    """Median, 95th percentile and maximum of the horizontal and vertical position std and the
    yaw std, per pass."""
    rows = []
    for name in ("forward", "smoothed"):
        _tr, sd = res.solution(name)
        for what, x in (("horizontal position (m)", np.hypot(sd.pos_ned_m[:, 0], sd.pos_ned_m[:, 1])),
                        ("vertical position (m)", sd.pos_ned_m[:, 2]), ("yaw (deg)", np.degrees(sd.att_rpy_rad[:, 2]))):
            rows.append({"pass": name, "std of": what, "median": float(np.median(x)),
                         "95 %": float(np.percentile(x, 95)), "max": float(np.max(x))})
    return pd.DataFrame(rows)


def update_stats(res: Results) -> pd.DataFrame:
    u = res.updates
    rows = []
    for kind in u.kinds():
        g = u[u.kind == kind]
        rows.append({"update": kind, "accepted": int(g.accepted.sum()), "rejected": int((~g.accepted).sum()),
                     "forced": int(g.forced.sum()),
                     "median normalised innovation": float(np.median(g.normalised_innovation))})
    return pd.DataFrame(rows)


def satellites_per_epoch(res: Results) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Tightly coupled: per epoch with pseudoranges, its time and the satellites used and
    rejected; None for a run without satellites."""
    return None if res.updates.satellite is None else res.updates.pseudoranges_per_epoch()


def gates(res: Results) -> dict[str, float]:
    """The gate on the normalised innovation sqrt(NIS / dim) of each update kind."""
    p = (res.summary.get("configuration_values") or {}).get("filter", {}).get("gate_probability", 0.9999)
    out = {}
    u = res.updates
    for kind in sorted(u.kinds()):
        out[kind] = normalised_gate(p, int(u.dim[u.kind == kind][0]))
    return out


def errors_against(res: Results, truth) -> dict:
    """compare() of each pass against ``truth``."""
    return {name: compare(tr, truth) for name, tr in (("forward", res.forward), ("smoothed", res.smoothed))}


def error_stats(errors: dict) -> pd.DataFrame:
    rows = []
    for name, e in errors.items():
        for what, x in (("horizontal (m)", e.horizontal_m), ("vertical (m)", np.abs(e.vertical_m)),
                        ("yaw (deg)", np.abs(np.degrees(e.att_rpy_rad[:, 2])))):
            rows.append({"pass": name, "error": what, "RMS": float(np.sqrt(np.mean(x * x))),
                         "95 %": float(np.percentile(x, 95)), "max": float(np.max(x))})
    return pd.DataFrame(rows)


def outage_table(res: Results, outages, truth=None) -> pd.DataFrame:
    """Per outage: start (s of week), length, the largest horizontal std of each pass, and
    with a truth the largest horizontal error of each pass."""
    rows = []
    for i, (a, b) in enumerate(outages, 1):
        row = {"outage": i, "start_s": a, "length_s": b - a}
        for name in ("forward", "smoothed"):
            _tr, sd = res.solution(name)
            m = (sd.time_s >= a) & (sd.time_s <= b)
            row[f"{name} max std (m)"] = float(np.hypot(sd.pos_ned_m[m, 0], sd.pos_ned_m[m, 1]).max()) if m.any() else np.nan
        rows.append(row)
    table = pd.DataFrame(rows)
    if truth is not None and outages:
        from landnav.evaluate import outage_errors
        errs, curve = outage_errors(res, truth, outages)
        table["forward max error (m)"] = errs.forward_max_m.to_numpy()
        table["smoothed max error (m)"] = errs.smoothed_max_m.to_numpy()
        table.attrs["curve"] = curve
    return table
