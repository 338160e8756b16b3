"""A run's results folder: written by :func:`write_run` (every command's one writer) and read
back by :func:`read_results` (export, plots, report)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from landnav.io import read_imu_errors, read_nav, read_std
from landnav.io.table import atomic_write_text
from landnav.processing.integrate import kinds_at
from landnav.processing.updates import Updates
from landnav.trajectory import ImuErrors, Passes, StateStd


def write_run(sol, out: str | Path, extra: dict | None = None, times: np.ndarray | None = None,
              states_at_times: bool = False) -> dict[str, Path]:
    """A run's results folder, as every command writes it, whichever engine ran: forward.nav,
    smoothed.nav, imu_err.txt, std.txt (and their smoothed_ twins), updates.csv and
    summary.json; a file of quantities the engine does not estimate (thesis mode's stds and IMU
    errors) is left out and named in the summary's ``not_estimated``. The summary
    holds the solution's own summary, what the run was given (``sol.meta``) and ``extra``.
    ``times``: write the trajectories at these times instead of the covariance epochs
    (:func:`landnav.processing.poses.at_times`; the IMU rate or a divisor); the stds and IMU
    errors stay at the epochs, where the filter computes them (between two they are a straight
    line), unless ``states_at_times``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    p = {name: out / name for name in ("forward.nav", "smoothed.nav", "imu_err.txt", "std.txt",
                                       "smoothed_imu_err.txt", "smoothed_std.txt", "updates.csv", "summary.json")}
    # a file of quantities the engine does not estimate (thesis mode's stds and IMU errors) is
    # not written: NaN throughout is no table, and the KF-GINS layout has no word for it
    absent = [name for name, attr in UNESTIMATED_FILES.items() if _unestimated(getattr(sol, attr))]
    for name in absent:
        (out / name).unlink(missing_ok=True)
    _write_passes(sol, times, p, states_at_times, skip=set(absent))
    sol.updates.write_csv(p["updates.csv"], OUTPUT_BLOCK)
    summary = sol.summary()
    if absent:
        summary["not_estimated"] = absent
    if times is not None:
        summary["output"] = {"epochs": int(len(times)), "rate_hz": float((len(times) - 1) / max(times[-1] - times[0], 1e-9)),
                             "states_at": "output times" if states_at_times else "covariance epochs"}
    summary |= sol.meta | (extra or {})
    atomic_write_text(p["summary.json"], json.dumps(summary, indent=1, default=_json_default) + "\n")
    return p


OUTPUT_BLOCK = 65536   # output times per block: the memory of the output stays that of one block
UNESTIMATED_FILES = {"std.txt": "forward_std", "smoothed_std.txt": "smoothed_std", "imu_err.txt": "forward_imu_errors",
                     "smoothed_imu_err.txt": "smoothed_imu_errors"}


def _unestimated(x) -> bool:
    """Stds or IMU errors that are NaN throughout: none estimated."""
    import dataclasses
    arrays = [v for f in dataclasses.fields(x) if f.name not in ("time_s", "lines")
              and isinstance(v := getattr(x, f.name), np.ndarray)]
    return all(np.isnan(a).all() for a in arrays)


def _sliced(x, a: int, b: int):
    """A trajectory, stds or IMU errors with only their rows ``a:b``."""
    import dataclasses
    n = len(x.time_s)
    rows = {f.name: v[a:b] for f in dataclasses.fields(x)
            if isinstance(v := getattr(x, f.name), np.ndarray) and v.ndim and len(v) == n}
    return dataclasses.replace(x, **rows)


def _write_passes(sol, times: np.ndarray | None, p: dict, states_at_times: bool, skip: set[str] = frozenset()) -> None:
    """The six per-epoch files (less those in ``skip``): at the covariance epochs, or the
    trajectories (and with ``states_at_times`` the rest) at ``times``, block by block
    (poses.at_times per block)."""
    from contextlib import ExitStack

    from landnav.io.kfgins import IMU_ERR_HEADER, NAV_HEADER, STD_HEADER, imu_errors_columns, nav_columns, std_columns
    from landnav.io.table import TableWriter
    from landnav.processing.poses import at_times
    files = (("forward.nav", NAV_HEADER, nav_columns, "forward"), ("smoothed.nav", NAV_HEADER, nav_columns, "smoothed"),
             ("imu_err.txt", IMU_ERR_HEADER, imu_errors_columns, "forward_imu_errors"),
             ("std.txt", STD_HEADER, std_columns, "forward_std"),
             ("smoothed_imu_err.txt", IMU_ERR_HEADER, imu_errors_columns, "smoothed_imu_errors"),
             ("smoothed_std.txt", STD_HEADER, std_columns, "smoothed_std"))
    files = tuple(f for f in files if f[0] not in skip)
    at_rate = files if states_at_times or times is None else files[:2]
    with ExitStack() as stack:
        writers = [stack.enter_context(TableWriter(p[name], [head])) for name, head, _c, _a in at_rate]
        if times is None:
            # the epochs in blocks too: a day's std.txt is 110 MB of text
            n = len(sol.forward.time_s)
            for a in range(0, n, OUTPUT_BLOCK):
                for w, (_name, _head, columns, attr) in zip(writers, at_rate):
                    w.write(*columns(_sliced(getattr(sol, attr), a, a + OUTPUT_BLOCK)))
        else:
            for src in (at_times(sol, times[a:a + OUTPUT_BLOCK], states=states_at_times)
                        for a in range(0, len(times), OUTPUT_BLOCK)):
                for w, (_name, _head, columns, attr) in zip(writers, at_rate):
                    w.write(*columns(getattr(src, attr)))
        for name, head, columns, attr in files[len(at_rate):]:
            stack.enter_context(TableWriter(p[name], [head])).write(*columns(getattr(sol, attr)))


def _json_default(x):
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    raise TypeError(f"{type(x).__name__} is not JSON serialisable")


@dataclass
class Results(Passes):
    """A results folder as ``landnav process`` wrote it, read back: both passes, the updates
    table and the summary."""

    folder: Path
    updates: Updates
    summary: dict

    @property
    def week(self) -> int | None:
        w = self.summary.get("gps_week")
        return None if w is None else int(w)

    def leap_seconds(self, given: int = -1) -> int:
        """GPS - UTC (s) for this run's UTC times: ``given`` when 0 or more, else the run's own
        ``time.leap_seconds`` when it set one, else by the data's date (the dated table), as
        ``landnav process`` does."""
        from landnav.gpstime import leap_seconds
        run = ((self.summary.get("configuration_values") or {}).get("time") or {}).get("leap_seconds", -1)
        return leap_seconds(given if given >= 0 else run, self.week)

    def solution(self, name: str):
        """(trajectory, stds at the trajectory's times) of the "smoothed" or "forward" pass:
        a folder written at the IMU rate keeps its stds at the covariance epochs, and they are
        interpolated here."""
        tr, sd = (self.smoothed, self.smoothed_std) if name == "smoothed" else (self.forward, self.forward_std)
        same = len(sd.time_s) == len(tr.time_s) and np.array_equal(sd.time_s, tr.time_s)
        return tr, sd if same else sd.at(tr.time_s)

    def kinds(self, time_s: np.ndarray, solution: str = "forward") -> np.ndarray:
        """Per epoch: "gnss", "constrained" or "free" (see Solution.kind_of_epochs); of the
        smoothed pass also "forward_fallback" where the smoother gave the forward state."""
        spans = (self.summary.get("smoothed_fallback") or {}).get("spans_s") if solution == "smoothed" else None
        return kinds_at(time_s, self.updates, fallback=spans)

    def gaps(self) -> list[dict]:
        """The GNSS gaps of the run (Solution.gaps), as summary.json keeps them; an older
        folder's from its updates."""
        if "gnss_gaps" in self.summary:
            return list(self.summary["gnss_gaps"])
        from landnav.processing.integrate import gnss_gaps
        t = self.forward.time_s
        return [{"start_s": a, "end_s": b, "length_s": b - a} for a, b in gnss_gaps(self.updates, t[0], t[-1])]


def read_results(folder: str | Path) -> Results:
    from landnav.errors import InputError
    folder = Path(folder)
    need = ("forward.nav", "smoothed.nav", "std.txt", "smoothed_std.txt", "imu_err.txt", "smoothed_imu_err.txt",
            "updates.csv", "summary.json")
    summary = json.loads((folder / "summary.json").read_text()) if (folder / "summary.json").exists() else {}
    absent = set(summary.get("not_estimated", ()))
    missing = [n for n in need if n not in absent and not (folder / n).exists()]
    if missing:
        raise InputError(f"not a landnav results folder: {', '.join(missing)} missing (write one with landnav "
                         "process)", source=folder)
    import pandas as pd
    u = Updates.from_frame(pd.read_csv(folder / "updates.csv"))
    fwd, sm = read_nav(folder / "forward.nav"), read_nav(folder / "smoothed.nav")

    def nan(t: np.ndarray, k: int) -> list[np.ndarray]:
        return [np.full((len(t), 3), np.nan)] * k

    def std(name: str, t: np.ndarray) -> StateStd:
        return StateStd(t, *nan(t, 7), source=f"{folder / name}: not estimated") if name in absent else read_std(folder / name)

    def errs(name: str, t: np.ndarray) -> ImuErrors:
        return (ImuErrors(t, *nan(t, 4), source=f"{folder / name}: not estimated") if name in absent
                else read_imu_errors(folder / name))
    return Results(fwd, sm, std("std.txt", fwd.time_s), std("smoothed_std.txt", sm.time_s),
                   errs("imu_err.txt", fwd.time_s), errs("smoothed_imu_err.txt", sm.time_s), folder=folder, updates=u,
                   summary=summary)
