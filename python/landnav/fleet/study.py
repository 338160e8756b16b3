"""Monte-Carlo GNSS-outage study: for every grade and seed, simulate the scenario, process it
with outages of each length, and collect the maximum horizontal error of each outage. Each
(grade, seed) is one task; the numbers follow from the seeds alone."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd


OUTAGE_EVERY_S = 300.0
OUTAGE_FIRST_S = 300.0
LEVER_M = (0.0, 0.0, -1.0)


def run_case(grade_name: str, seed: int, scenario: str, lengths_s: list[float]) -> list[dict]:
    """One (grade, seed): every outage of every length, as rows."""
    from landnav import sim
    from landnav.config import config_for_grade
    from landnav.evaluate import outage_errors
    from landnav.io.formats import RunInputs
    from landnav.processing.pipeline import run

    grade = sim.GRADES[grade_name]
    s = sim.simulate(scenario, grade, seed, lever_arm_b_m=LEVER_M)
    cfg = config_for_grade(grade, LEVER_M)
    t0, t1 = s.truth.time_s[0], s.truth.time_s[-1]
    rows = []
    for length in lengths_s:
        starts = np.arange(t0 + OUTAGE_FIRST_S, t1 - length, OUTAGE_EVERY_S)
        windows = [(a, a + length) for a in starts]
        if not windows:
            continue
        try:
            sol = run(RunInputs(s.imu, s.gnss, week=s.info["week"]), cfg, withhold=windows)
        except Exception as e:  # a diverged run is a result of the study, not its end
            rows.append({"grade": grade_name, "length_s": float(length), "seed": seed, "outage": 0,
                         "start_s": np.nan, "forward_max_m": np.nan, "smoothed_max_m": np.nan,
                         "error": f"{type(e).__name__}: {e}"})
            continue
        table, _curve = outage_errors(sol, s.truth, windows)
        for r in table.itertuples():
            rows.append({"grade": grade_name, "length_s": float(length), "seed": seed, "outage": r.outage,
                         "start_s": r.start_s - t0, "forward_max_m": r.forward_max_m,
                         "smoothed_max_m": r.smoothed_max_m, "error": ""})
    return rows


def summarise(rows: pd.DataFrame) -> pd.DataFrame:
    """Median, 68 % and 95 % of the per-outage maximum error, per grade and length and pass."""
    out = []
    for (g, L), d in rows.groupby(["grade", "length_s"], sort=False):
        failed = int((d["error"] != "").sum())
        for p in ("forward", "smoothed"):
            x = d[f"{p}_max_m"].dropna().to_numpy()
            out.append({"grade": g, "length_s": L, "pass": p, "outages": len(x), "failed_runs": failed,
                        "median_m": float(np.median(x)), "p68_m": float(np.percentile(x, 68)),
                        "p95_m": float(np.percentile(x, 95))})
    return pd.DataFrame(out)


def check_study(grades, lengths_s, seeds: int, scenario: str) -> None:
    """The study's inputs, before anything runs: known grades and scenario, at least one seed,
    and outages that each fit at least once in the scenario's drive (the first starts
    OUTAGE_FIRST_S into it). An InputError names what is wrong; nothing is dropped silently."""
    import math

    from landnav import sim
    from landnav.errors import InputError

    if not grades:
        raise InputError("no IMU grade given")
    for g in grades:
        if g not in sim.GRADES:
            raise InputError(f"unknown grade {g!r}; choose from {', '.join(sim.GRADES)}")
    if scenario not in sim.SCENARIOS:
        raise InputError(f"unknown scenario {scenario!r}; choose from {', '.join(sim.SCENARIOS)}")
    if seeds < 1:
        raise InputError(f"seeds: {seeds}; at least 1")
    if not lengths_s:
        raise InputError("no outage length given")
    span_s = sim.scenario_span_s(scenario)   # as run_case simulates it (200 Hz)
    for length in lengths_s:
        if not (math.isfinite(length) and length > 0):
            raise InputError(f"outage length {length:g} s; it must be a positive number of seconds")
        if OUTAGE_FIRST_S + length >= span_s:
            raise InputError(f"an outage of {length:g} s does not fit in the {scenario!r} drive ({span_s:.0f} s; "
                             f"the first outage starts {OUTAGE_FIRST_S:.0f} s into it)")


def run_study(grades, lengths_s, seeds: int, scenario: str, out: str | Path, client=None, on_done=None) -> pd.DataFrame:
    """Every (grade, seed) of the study on ``client`` (or here, one after the other), the rows in
    study.parquet and their summary (summarise) in study_summary.parquet and .csv, returned."""
    from landnav.fleet.collect import collect, packed

    check_study(grades, lengths_s, seeds, scenario)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cases = [(g, s) for g in grades for s in range(1, seeds + 1)]
    rows: list[dict] = []
    if client is None:
        for g, s in cases:
            rows += run_case(g, s, scenario, list(lengths_s))
            if on_done:
                on_done()
    else:
        # one graph of all the cases, as a batch sends its drives: one message to the scheduler
        futs = client.map(packed, [run_case] * len(cases), [g for g, _ in cases], [s for _, s in cases],
                          scenario=scenario, lengths_s=list(lengths_s), pure=False, retries=1)
        done, lost = collect(client, futs, on_done and (lambda _: on_done()))
        if lost:
            lost[0].result()   # raises what ended the case
        for case_rows in done:
            rows += case_rows
    df = pd.DataFrame(rows).sort_values(["grade", "length_s", "seed", "outage"]).reset_index(drop=True)
    df.to_parquet(out / "study.parquet", index=False)
    summ = summarise(df)
    summ.to_parquet(out / "study_summary.parquet", index=False)
    summ.to_csv(out / "study_summary.csv", index=False, float_format="%.3f")
    return summ
