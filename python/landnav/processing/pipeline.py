"""The one run path. Every command that processes a drive (``process``, ``outage``, ``batch``,
``study``, ``score``, ``demo`` and the thesis commands) goes through :func:`run`, and every
results folder is written by :func:`landnav.output.results.write_run`, so the same inputs give
the same trajectory whichever command asked.

What :func:`run` does with the inputs depends on them and on the configuration:

- a six-axis IMU: the GNSS/INS filter and RTS smoother (:func:`landnav.processing.integrate.process`);
- a Gyroview log (the RGA300CA's reduced set): full mode with its inclinometer
  (:func:`landnav.processing.reduced_set.process_log`);
- ``processing.mechanization = "thesis"``: the 2004 study's mechanization of a Gyroview log
  (:func:`landnav.processing.dead_reckoning.solve`).

Each gives a :class:`~landnav.processing.integrate.Solution`: callers never ask which engine ran.

``withhold`` removes the GNSS fixes inside time windows (outage studies, withholding
scores): everything else, the initial state and the mounting estimate included, then sees
only the fixes that remain.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from landnav.config import Config, load as load_config, with_overrides
from landnav.errors import InputError
from landnav.io.formats import RunInputs, read_run
from landnav.processing.integrate import Solution, process
from landnav.types import GnssPositions

Windows = list[tuple[float, float]]


def load(config: str | Path | None, imu: str | Path | None = None, gnss: str | Path | None = None,
         odometer: str | Path | None = None, strict: bool = False,
         overrides: dict[str, Any] | None = None, drive: str | Path | None = None,
         fmt: str | None = None, nav: list[str | Path] | None = None) -> tuple[Config, RunInputs]:
    """The configuration (with ``overrides``, checked like the file) and the run's data in
    landnav's types, from any supported format; files default to those the configuration
    names. A recorded drive (``drive`` read by the preset ``fmt``, or ``input.drive`` and
    ``input.format``) is read whole; without ``config`` its preset's configuration is used.
    With ``gnss.coupling = "tight"`` the GNSS file holds raw observations, solved with their
    own navigation data, ``input.gnss_nav`` and ``nav`` (processing/raw_inputs.py)."""
    if fmt:
        from landnav.presets import NAMES
        if fmt not in NAMES:
            raise InputError(f"--format {fmt!r}: the recorded drives' presets are {', '.join(NAMES)}")
    if config is None:
        if not fmt:
            raise InputError("no configuration: give --config (or --format for a recorded drive's preset)")
        from landnav.presets import config_path
        config = config_path(fmt)
    cfg = load_config(config)
    if fmt:
        overrides = {**(overrides or {}), "input": {**(overrides or {}).get("input", {}), "format": fmt}}
    if overrides:
        cfg = with_overrides(cfg, overrides, f"overrides of {config}")
    if cfg.get("input", "format"):
        from landnav.io.drives import read_drive
        where = drive or cfg.path("drive") or imu
        if where is None:
            raise InputError(f"input.format = {cfg.get('input', 'format')!r} reads a recorded drive: give its folder "
                             "(--drive) or input.drive", source=config)
        inputs = read_drive(cfg.get("input", "format"), Path(where), cfg)
        if cfg.get("gnss", "coupling") == "tight":
            inputs = _drive_raw(cfg, inputs, Path(where), nav)
        if odometer is not None:
            from landnav.io.odometer import read_odometer
            inputs.odometer = read_odometer(odometer)
    else:
        imu_p = imu or cfg.path("imu")
        gnss_p = gnss or cfg.path("gnss")
        if imu_p is None or gnss_p is None:
            raise InputError("no IMU or GNSS file: give --imu and --gnss or name them in the configuration",
                             source=config)
        odo_p = odometer or cfg.path("odometer")
        if cfg.get("gnss", "coupling") == "tight":
            inputs = _read_tight(cfg, Path(imu_p), Path(gnss_p), Path(odo_p) if odo_p else None, strict, nav)
        else:
            inputs = read_run(cfg, Path(imu_p), Path(gnss_p), Path(odo_p) if odo_p else None, strict)
    from landnav.processing.gnss_noise import completed
    inputs.gnss = completed(inputs.gnss, cfg, inputs.notes)
    if inputs.week is None and cfg.get("input", "gps_week") >= 0:
        inputs.week = cfg.get("input", "gps_week")
    inputs.notes["configuration"] = str(config)
    return cfg, inputs


def _read_tight(cfg: Config, imu_p: Path, gnss_p: Path, odo_p: Path | None, strict: bool,
                nav: list[str | Path] | None) -> RunInputs:
    from landnav.io.formats import file_readers
    from landnav.processing.raw_inputs import nav_paths, read_tight
    read_imu_file, _gnss, _kinds, notes = file_readers(cfg, strict)
    imu, w_imu, gyroview = read_imu_file(imu_p)
    if gyroview is not None:
        raise InputError("tight coupling needs a six-axis IMU (a Gyroview log runs in full mode, loosely coupled)",
                         source=imu_p)
    navs = nav_paths(cfg, nav or [])
    pivot = cfg.get("input", "gps_week")
    gnss, sats, week, raw_notes = read_tight(gnss_p, navs, pivot if pivot >= 0 else w_imu)
    if w_imu is not None and w_imu != week:
        raise InputError(f"the IMU file is in GPS week {w_imu}, the raw GNSS in week {week}", source=gnss_p)
    odo = None
    if odo_p is not None:
        from landnav.io.odometer import read_odometer
        odo = read_odometer(odo_p)
    return RunInputs(imu, gnss, odo, week, notes | raw_notes | {"gnss_from_raw": True}, None, None, satellites=sats)


def _drive_raw(cfg: Config, inputs: RunInputs, where: Path, nav: list[str | Path] | None) -> RunInputs:
    """A recorded drive's raw GNSS for tight coupling (a phone drive's ``*.nex``): its satellites;
    the drive's own fixes stay for the start, the mounting and the lag, which the satellites'
    epochs share (both are GPS time placed on the IMU's clock the same way)."""
    from dataclasses import replace

    from landnav.processing.raw_inputs import nav_paths, read_tight
    folder = where if where.is_dir() else where.parent
    found = sorted(folder.glob("*.nex"))
    if len(found) != 1:
        raise InputError(f"gnss.coupling = \"tight\" needs the drive's raw GNSS: expected one *.nex in the folder, "
                         f"found {len(found)}", source=folder)
    navs = nav_paths(cfg, nav or [])
    _own, sats, week, raw_notes = read_tight(found[0], navs, inputs.week, rough=inputs.gnss, rough_week=inputs.week)
    if inputs.week is not None and week != inputs.week:
        raise InputError(f"the raw GNSS is in GPS week {week}, the drive in week {inputs.week}", source=found[0])
    return replace(inputs, satellites=sats, notes=inputs.notes | raw_notes)


def withhold_fixes(gnss: GnssPositions, windows: Windows) -> GnssPositions:
    """``gnss`` without the fixes at times ``a <= t < b`` of each window."""
    keep = np.ones(len(gnss), dtype=bool)
    for a, b in windows:
        keep &= ~((gnss.time_s >= a) & (gnss.time_s < b))
    if not keep.any():
        raise InputError("the withheld windows remove every GNSS fix", source=gnss.source)
    def sel(a: np.ndarray | None) -> np.ndarray | None:
        return None if a is None else a[keep]
    return GnssPositions(gnss.time_s[keep], gnss.lat_rad[keep], gnss.lon_rad[keep], gnss.height_m[keep],
                         gnss.std_ned_m[keep], sel(gnss.v_n), sel(gnss.v_std_ned), gnss.source,
                         None if gnss.lines is None else gnss.lines[keep])


def run(inputs: RunInputs, cfg: Config, withhold: Windows | None = None,
        setup: dict[str, Any] | None = None, nominal: bool = False, scratch_dir: Path | None = None,
        progress: Any = None, keep_satellites: int = 0) -> Solution:
    """The run's solution (see the module docstring). ``setup``: for a Gyroview log, the
    mounting and start found by an earlier run of the same log (reused instead of estimated
    again, as a calibration drive would be). ``nominal``: keep the IMU-rate nominal for output
    at any time (:mod:`landnav.processing.poses`; ``landnav process`` asks for it when
    ``--rate``, ``--at`` or ``output.rate_hz`` want it). A streamed IMU file
    (:mod:`landnav.processing.stream`) keeps its smoother records in ``scratch_dir`` (default:
    the system's temporary folder) and tells ``progress(stage, fraction)``; a drive in memory
    tells each pass as it starts (``progress(stage, None)``: the mounting's first pass, the
    forward filter and smoother, each consider run). Tightly coupled (``inputs.satellites``),
    ``withhold`` also withholds the satellites in its windows but for each epoch's
    ``keep_satellites`` highest."""
    if inputs.imu_stream is not None and nominal:
        raise InputError("output at the IMU rate (--rate, --at, output.rate_hz) needs the nominal at every IMU "
                         "record, which a streamed drive does not keep: set processing.stream = \"off\" (memory "
                         "grows with the drive) or use the covariance epochs", source=inputs.imu.source)
    if not inputs.gnss.complete:
        raise InputError("a fix without a std or a velocity component (NaN: not reported): the GNSS noise model "
                         "(processing/gnss_noise.py completed, run by load) makes the fixes complete",
                         source=inputs.gnss.source)
    windows = [(float(a), float(b)) for a, b in (withhold or [])]
    sats = inputs.satellites
    if sats is not None and (inputs.imu_stream is not None or inputs.gyroview is not None
                             or cfg.get("processing", "mechanization") == "thesis"):
        raise InputError("tight coupling runs the filter on a six-axis IMU held in memory (not a stream, a "
                         "Gyroview log or thesis mode)", source=inputs.imu.source)
    meta = inputs.describe() | {"configuration_values": cfg.values}
    stamped = inputs.gnss          # as the reader gave them, before the lag is taken out
    if inputs.gyroview is None and cfg.get("processing", "mechanization") != "thesis":
        inputs = prepared(inputs, cfg, meta, windows)
    gnss = withhold_fixes(inputs.gnss, windows) if windows else inputs.gnss
    if windows:
        meta["withheld_windows_s"] = windows
        meta["withheld_fixes"] = len(inputs.gnss) - len(gnss)
    if inputs.gyroview is None:
        gnss = _noise_model(gnss, cfg)
    if sats is not None:
        lag = meta.get("gnss_lag_s") or 0.0
        sats = sats.shifted(lag) if lag else sats
        if windows:
            sats = sats.withheld(windows, keep_satellites)
            meta["withheld_satellites"] = int(len(inputs.satellites.table) - len(sats.table))
            meta["kept_satellites_per_epoch"] = keep_satellites
        meta["coupling"] = "tight"
    if cfg.get("processing", "mechanization") == "thesis":
        sol = _thesis(inputs, gnss, cfg, meta)
    elif inputs.gyroview is not None:
        from landnav.processing.reduced_set import process_log
        if cfg.get("vehicle", "mounting_rpy_deg") == "auto":   # the reduced set finds its own yaw
            cfg = with_overrides(cfg, {"vehicle": {"mounting_rpy_deg": [0.0, 0.0, 0.0]},
                                       "inclinometer": {"estimate_mounting": True}}, "mounting auto")
        sol, found = process_log(inputs.gyroview, gnss, cfg, setup, week=inputs.week, nominal=nominal)
        meta["reduced_set_setup"] = found
    else:
        cfg = _mounting(inputs, gnss, cfg, meta, progress)
        if inputs.imu_stream is not None:
            from landnav.processing.stream import process_streamed
            sol = process_streamed(inputs.imu_stream, inputs.imu, gnss, cfg, inputs.odometer, inputs.week,
                                   scratch_dir=scratch_dir, progress=progress, meta=meta)
            if any(_considered(inputs, cfg, meta)):
                meta["consider"] = {"not applied": "a streamed drive: each considered value would need its own "
                                                   "passes over the stream; the std is the filter's own"}
        else:
            _tell(progress, "forward filter and smoother")
            sol = process(inputs.imu, gnss, cfg, inputs.odometer, week=inputs.week, nominal=nominal, satellites=sats)
            _consider(sol, inputs, gnss, cfg, meta, stamped, windows, progress, sats)
    sol.meta = meta
    return sol


def _noise_model(gnss: GnssPositions, cfg: Config) -> GnssPositions:
    from landnav.processing.gnss_noise import decorrelated
    return decorrelated(gnss, cfg.get("gnss", "error_correlation_s"))


# the mounting's axes whose uncertainty reaches the solution: NHC and the odometer act along
# the vehicle's axes, which the pitch and yaw turn; the roll mixes lateral and vertical
# velocity only, a second-order term on a road (v_down is small)
CONSIDERED_AXES = {1: "pitch", 2: "yaw"}


def _considered(inputs: RunInputs, cfg: Config, meta: dict[str, Any]) -> tuple[dict[int, float], dict[str, Any]]:
    """What the run took as exact but only estimated: the mounting's axes with their std (where
    NHC or the odometer use the mounting) and the lag applied, estimated or configured (empty
    if exact)."""
    m = meta.get("mounting") or {}
    std = m.get("std_deg") if m.get("from", "").startswith("estimated") else cfg.get("vehicle", "mounting_std_deg")
    uses = cfg.get("nhc", "enabled") or inputs.odometer is not None
    axes = {k: float(std[k]) for k in CONSIDERED_AXES if std is not None and float(std[k]) > 0} if uses else {}
    lag = meta.get("gnss_lag_estimate") or {}
    if lag.get("lag_s") is None:
        # no estimate (none asked or the drive turns too little): the configured lag and its std
        lag = {"lag_s": cfg.get("time", "gnss_lag_s"), "std_s": cfg.get("time", "gnss_lag_std_s"),
               "velocity": lag.get("velocity")}
    return axes, lag if (lag.get("std_s") or 0) > 0 else {}


def _tell(progress: Any, stage: str) -> None:
    """A pass beginning, told to ``progress`` (a command's bar) if there is one."""
    if progress is not None:
        progress(stage, None)


def _consider(sol: Solution, inputs: RunInputs, gnss: GnssPositions, cfg: Config, meta: dict[str, Any],
              stamped: GnssPositions, windows: Windows, progress: Any = None, sats: Any = None) -> None:
    """Widen ``sol``'s stds by what the run took as exact but only estimated
    (processing/consider.py): one run with each of the mounting's pitch and yaw moved by its
    std (where NHC or the odometer use it), and one with the fixes' lag moved by its std. A
    configured mounting or lag of std 0 is exact."""
    from landnav.processing.consider import widened
    from landnav.processing.timing import shift_gnss
    axes, lag = _considered(inputs, cfg, meta)
    moved, said = [], {}
    rpy = list(cfg.get("vehicle", "mounting_rpy_deg"))
    runs = len(axes) + bool(lag)
    for n, (k, s) in enumerate(axes.items(), 1):
        _tell(progress, f"std: consider run {n} of {runs} (the mounting's {CONSIDERED_AXES[k]} moved by its std)")
        r = list(rpy)
        r[k] += s
        c = with_overrides(cfg, {"vehicle": {"mounting_rpy_deg": r}}, f"mounting {CONSIDERED_AXES[k]} + std")
        moved.append(process(inputs.imu, gnss, c, inputs.odometer, week=inputs.week, satellites=sats))
    if axes:
        said["mounting_std_deg"] = {CONSIDERED_AXES[k]: s for k, s in axes.items()}
    if lag:
        _tell(progress, f"std: consider run {runs} of {runs} (the fixes' lag moved by its std)")
        v_lag = (lag.get("velocity") or {}).get("lag_s")
        # the positions' lag moved; the velocity channel keeps its own estimate
        g = shift_gnss(stamped, lag["lag_s"] + lag["std_s"], v_lag)
        g = _noise_model(withhold_fixes(g, windows) if windows else g, cfg)
        moved.append(process(inputs.imu, g, cfg, inputs.odometer, week=inputs.week,
                             satellites=None if sats is None else sats.shifted(lag["std_s"])))
        said["gnss_lag_std_s"] = lag["std_s"]
    if not moved:
        return
    sol.forward_std = widened(sol.forward_std, sol.forward, [x.forward for x in moved])
    sol.smoothed_std = widened(sol.smoothed_std, sol.smoothed, [x.smoothed for x in moved])
    meta["consider"] = said | {"rule": "std widened by the runs with each value moved by its std "
                                       "(processing/consider.py)"}


def _mounting(inputs: RunInputs, gnss: GnssPositions, cfg: Config, meta: dict[str, Any],
              progress: Any = None) -> Config:
    """``cfg`` with the mounting it gives, or with the one estimated from a first pass
    without the non-holonomic constraint when it says "auto" (processing/mounting.py)."""
    given = cfg.get("vehicle", "mounting_rpy_deg")
    implicit = (not cfg.is_given("vehicle", "mounting_rpy_deg")
                and (cfg.get("nhc", "enabled") or inputs.odometer is not None))
    if given != "auto" and not implicit:
        meta["mounting"] = {"rpy_deg": given, "from": "configuration"}
        return cfg
    if implicit:
        # NHC with a mounting nobody measured degraded real drives up to 3x (docs/real-drives.md):
        # a mounting that is not given is estimated wherever a constraint needs it
        try:
            out = _estimated_mounting(inputs, gnss, cfg, meta, progress)
        except InputError as e:
            from landnav.errors import warn_data
            warn_data(f"vehicle.mounting_rpy_deg is not given and NHC or the odometer needs it, but it could not be "
                      f"estimated ({e}): the unit is taken as aligned with the vehicle [0, 0, 0]; give the mounting",
                      source=cfg.source)
            meta["mounting"] = {"rpy_deg": [0.0, 0.0, 0.0], "from": "not given, not estimable: taken as zero (warned)"}
            return cfg
        meta["mounting"]["from"] += " (not given, and NHC or the odometer needs it)"
        return out
    return _estimated_mounting(inputs, gnss, cfg, meta, progress)


def _estimated_mounting(inputs: RunInputs, gnss: GnssPositions, cfg: Config, meta: dict[str, Any],
                        progress: Any = None) -> Config:
    """``cfg`` with the mounting estimated from a first pass without NHC (processing/mounting.py)."""
    from landnav.processing.mounting import coarse_mounting, estimate_mounting
    _tell(progress, "the mounting's first pass (no NHC)")
    coarse = [float(a) for a in np.degrees(coarse_mounting(inputs.imu, gnss))]
    first = process(inputs.imu, gnss, with_overrides(cfg, {"vehicle": {"mounting_rpy_deg": coarse},
                                                           "nhc": {"enabled": False}}, "mounting pass"),
                    inputs.odometer, week=inputs.week)
    found = estimate_mounting(first.smoothed, first.smoothed_std.att_rpy_rad)
    span = "" if inputs.imu_stream is None else f" over the stream's head ({inputs.imu.time_s[-1] - inputs.imu.time_s[0]:.0f} s)"
    meta["mounting"] = found | {"from": f"estimated: a first pass without NHC{span}", "coarse_rpy_deg": coarse}
    return with_overrides(cfg, {"vehicle": {"mounting_rpy_deg": [round(a, 4) for a in found["rpy_deg"]]}},
                          "estimated mounting")


def prepared(inputs: RunInputs, cfg: Config, meta: dict[str, Any], withheld: Windows | None = None) -> RunInputs:
    """A six-axis run's inputs with IMU glitches repaired (processing/spikes.py) and the GNSS
    stamps' lag taken out (processing/timing.py), both said in ``meta``. The lag is found
    on the fixes that remain: none stamped in or near a ``withheld`` window is seen."""
    from dataclasses import replace

    from landnav.processing.spikes import repair_spikes
    from landnav.processing.timing import lag_estimates, shift_gnss
    from landnav.units import DEG
    i = cfg.values["input"]
    spike = (i["spike_gyro_deg_s"] * DEG, i["spike_accel_m_s2"], i["spike_max_samples"])
    if inputs.imu_stream is not None:
        # the first chunk, for what is found from the start; the stream repairs every chunk
        # itself (and reports the runs): its end here is not the data's end
        from landnav.processing.stream import MARGIN_S
        head = len(inputs.imu) - int(MARGIN_S * inputs.imu_stream.rate_hz)
        imu, _ = repair_spikes(inputs.imu, *spike, interior=(0, max(head, 1)), warn=False)
    else:
        imu, spikes = repair_spikes(inputs.imu, *spike)
        meta["imu_glitches"] = spikes
    lag = cfg.get("time", "gnss_lag_s")
    if inputs.notes.get("gnss_from_raw"):
        meta["gnss_lag_estimate"] = {"lag_s": None, "from": "not estimated: the fixes and the raw GNSS epochs are "
                                                             "GPS time"}
    elif cfg.get("time", "estimate_gnss_lag"):
        found = lag_estimates(imu, inputs.gnss, exclude=withheld)
        if inputs.imu_stream is not None:
            found["from"] = "the head of a streamed drive (processing/stream.py)"
        meta["gnss_lag_estimate"] = found
        lag = found["lag_s"] if found["lag_s"] is not None else lag
    meta["gnss_lag_s"] = lag
    v_lag = ((meta.get("gnss_lag_estimate") or {}).get("velocity") or {}).get("lag_s")
    gnss = shift_gnss(inputs.gnss, lag, v_lag) if lag or v_lag else inputs.gnss
    return replace(inputs, imu=imu, gnss=gnss)


def _thesis(inputs: RunInputs, gnss: GnssPositions, cfg: Config, meta: dict[str, Any]) -> Solution:
    from landnav.processing.dead_reckoning import solve
    if inputs.gyroview is None:
        raise InputError("processing.mechanization = \"thesis\" needs a Gyroview log (the unit's roll and pitch "
                         "outputs): set input.imu_format = \"gyroview\"", source=inputs.imu.source)
    p = cfg.values["processing"]
    meta["mechanization"] = {"engine": "thesis (processing/dead_reckoning.py)", "denoiser": p["thesis_denoiser"],
                             "gain_m_s2": p["thesis_gain_m_s2"]}
    return solve(inputs.gyroview, gnss, cfg, week=inputs.week)
