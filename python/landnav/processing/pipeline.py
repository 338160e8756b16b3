"""The one run path. Every command that processes a drive (``process``, ``outage``, ``batch``,
``study``, ``score``, ``demo`` and the thesis commands) goes through :func:`run`, and every
results folder is written by :func:`landnav.output.results.write_run`, so the same inputs give
the same trajectory whichever command asked.

What :func:`run` does with the inputs depends on them and on the configuration:

- a six-axis IMU: the GNSS/INS filter and RTS smoother (:func:`landnav.processing.integrate.process`);
- a Gyroview log (the RGA300CA's reduced set): full mode with its inclinometer
  (:func:`landnav.thesis.reduced.process_log`);
- ``processing.mechanization = "thesis"``: the 2004 study's mechanization of a Gyroview log.

``withhold`` removes the GNSS fixes inside time windows (outage studies, withholding
scores): everything else, the initial state and the mounting estimate included, then sees
only the fixes that remain.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from landnav.config import Config, load as load_config, with_overrides
from landnav.errors import InputError
from landnav.io.formats import RunInputs, read_run
from landnav.processing.integrate import Solution, process
from landnav.types import GnssPositions

Windows = list[tuple[float, float]]


@dataclass
class ThesisSolution:
    """The study's mechanization of a log: a table of time, x along the initial heading, y
    right, z down (m), velocities (m/s) and yaw (deg); ``meta`` as for :class:`Solution`."""

    table: object          # pandas.DataFrame
    denoiser: str
    meta: dict[str, Any] = field(default_factory=dict)


def load(config: str | Path, imu: str | Path | None = None, gnss: str | Path | None = None,
         odometer: str | Path | None = None, strict: bool = False,
         overrides: dict[str, Any] | None = None) -> tuple[Config, RunInputs]:
    """The configuration (with ``overrides``, checked like the file) and the run's data in
    landnav's types, from any supported format; files default to those the configuration
    names."""
    cfg = load_config(config)
    if overrides:
        cfg = with_overrides(cfg, overrides, f"overrides of {config}")
    imu_p = imu or cfg.path("imu")
    gnss_p = gnss or cfg.path("gnss")
    if imu_p is None or gnss_p is None:
        raise InputError("no IMU or GNSS file: give --imu and --gnss or name them in the configuration", source=config)
    odo_p = odometer or cfg.path("odometer")
    inputs = read_run(cfg, Path(imu_p), Path(gnss_p), Path(odo_p) if odo_p else None, strict)
    if inputs.week is None and cfg.get("input", "gps_week") >= 0:
        inputs.week = cfg.get("input", "gps_week")
    inputs.notes["configuration"] = str(config)
    return cfg, inputs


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
        setup: dict[str, Any] | None = None, nominal: bool = False) -> Solution | ThesisSolution:
    """The run's solution (see the module docstring). ``setup``: for a Gyroview log, the
    mounting and start found by an earlier run of the same log (reused instead of estimated
    again, as a calibration drive would be). ``nominal``: keep the IMU-rate nominal for output
    at any time (:mod:`landnav.processing.poses`; ``landnav process`` asks for it when
    ``--rate``, ``--at`` or ``output.rate_hz`` want it)."""
    windows = [(float(a), float(b)) for a, b in (withhold or [])]
    gnss = withhold_fixes(inputs.gnss, windows) if windows else inputs.gnss
    meta = inputs.describe() | {"configuration_values": cfg.values}
    if windows:
        meta["withheld_windows_s"] = windows
        meta["withheld_fixes"] = len(inputs.gnss) - len(gnss)
    if cfg.get("processing", "mechanization") == "thesis":
        return _thesis(inputs, cfg, meta)
    if inputs.gyroview is not None:
        from landnav.thesis.reduced import process_log
        sol, found = process_log(inputs.gyroview, gnss, cfg, setup, week=inputs.week, nominal=nominal)
        meta["reduced_set_setup"] = found
    else:
        sol = process(inputs.imu, gnss, cfg, inputs.odometer, week=inputs.week, nominal=nominal)
    sol.meta = meta
    return sol


def _thesis(inputs: RunInputs, cfg: Config, meta: dict[str, Any]) -> ThesisSolution:
    import pandas as pd

    from landnav.thesis import mechanization as thesis
    from landnav.thesis.experiments import denoisers
    if inputs.gyroview is None:
        raise InputError("processing.mechanization = \"thesis\" needs a Gyroview log (the unit's roll and pitch "
                         "outputs): set input.imu_format = \"gyroview\"", source=inputs.imu.source)
    log = inputs.gyroview
    p = cfg.values["processing"]
    s = thesis.mechanize(log, denoise=denoisers(log.rate_hz)[p["thesis_denoiser"]], gain_m_s2=p["thesis_gain_m_s2"])
    table = pd.DataFrame({"time_s": s.time_s, "x_m": s.pos_m[:, 0], "y_m": s.pos_m[:, 1], "z_m": s.pos_m[:, 2],
                          "vx_m_s": s.vel_m_s[:, 0], "vy_m_s": s.vel_m_s[:, 1], "vz_m_s": s.vel_m_s[:, 2],
                          "yaw_deg": np.degrees(s.yaw_rad)})
    return ThesisSolution(table, p["thesis_denoiser"], meta)
