"""The GNSS fixes' noise as the filter sees it: the one home of the rules that turn what a
receiver said (and did not say) into each fix's std. Readers decode and report, leaving NaN
where the receiver gave nothing; :func:`completed` runs once when a drive is loaded
(``processing.pipeline.load``), :func:`decorrelated` once per run on the fixes it keeps.

What a receiver did not say (``[drive]``, each use noted in the run's notes):

- a position std it gave none of, beside a DOP (an NMEA fix without a GST): HDOP x
  ``drive.gnss_uere_m`` horizontally, 1.5 times that vertically;
- a position std it gave none of, nor a DOP (a WID trial, comma2k19's live fixes, a
  placeholder column of a phone): ``drive.gnss_std_ned_m``;
- a height it gave none of (a 2-D fix, gpsd's mode 2): the height of the fix before (after,
  for the first; 0 without any) with a vertical std of 10 km, no information;
- a velocity from its speed and course accuracies (a phone's): along the track the speed
  accuracy (``drive.gnss_speed_std_m_s`` where it gave none), floored at that same value (a
  phone's speed accuracy is optimistic: the city drive's median is 0.018 m/s), and across the
  track speed x the course accuracy; both horizontal axes carry their root sum of squares;
- a horizontal velocity not measured (no course): 0 with a std of 1 km/s, no information;
- a vertical velocity not measured (a phone gives none): 0 with
  ``drive.gnss_vertical_speed_std_m_s`` (a land vehicle climbs little).

A receiver's position error is not white: PPP converges and wanders over minutes, a phone's
multipath and its own filter over seconds. Fed at 5 Hz as independent measurements at the
receiver's stated accuracy, the fixes would tell the filter 5 times a second what it only
learns once per correlation time, and it grows overconfident within minutes. With
``gnss.error_correlation_s = T`` a fix that follows the one before by ``dt < T`` has its
variance (position and velocity) widened by ``T / dt``: the information per second is that
of one fix per T, at any fix rate. A fix after a gap (``dt >= T``) is taken as it is. 0
(the default) keeps every fix independent."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from landnav.errors import InputError
from landnav.types import GnssPositions

NO_VELOCITY_STD_M_S = 1e3     # a horizontal velocity that was not measured: no information
NO_HEIGHT_STD_M = 1e4         # a 2-D fix's height: no information


def completed(gnss: GnssPositions, cfg, notes: dict) -> GnssPositions:
    """``gnss`` with every std and velocity the filter needs (see the module docstring); what
    was filled in is counted in ``notes["gnss_noise"]``."""
    if gnss.complete:
        return gnss
    d = cfg.values["drive"]
    said: dict = {}
    std = gnss.std_ned_m.copy()
    if gnss.hdop is not None:
        dop = np.isnan(std).any(axis=1) & np.isfinite(gnss.hdop)
        if dop.any():
            u = d["gnss_uere_m"]
            std[dop] = gnss.hdop[dop, None] * np.array([u, u, 1.5 * u])
            said["position_std_from_hdop"] = f"HDOP x drive.gnss_uere_m = {u:g} m (vertical 1.5x) for {int(dop.sum())} fixes"
    h = gnss.height_m
    flat = np.isnan(h)
    if flat.any():
        k3 = np.flatnonzero(~flat)
        j = np.clip(np.searchsorted(k3, np.flatnonzero(flat)) - 1, 0, None)
        h = h.copy()
        h[flat] = h[k3[j]] if len(k3) else 0.0
        std[flat, 2] = NO_HEIGHT_STD_M
        said["no_height"] = (f"{int(flat.sum())} 2-D fixes: the height of the fix before, vertical std "
                             f"{NO_HEIGHT_STD_M:g} m")
    missing = np.isnan(std)
    if missing.any():
        std = np.where(missing, np.asarray(d["gnss_std_ned_m"], dtype=float), std)
        said["position_std"] = f"drive.gnss_std_ned_m = {list(d['gnss_std_ned_m'])} m for {int(missing.any(axis=1).sum())} fixes"
    v, v_std = gnss.v_n, gnss.v_std_ned
    if v is not None:
        v = v.copy()
        if v_std is None:
            v_std = np.full((len(gnss), 3), np.nan)
            if gnss.speed_std_m_s is not None:
                floor = d["gnss_speed_std_m_s"]
                sacc = np.where(np.isnan(gnss.speed_std_m_s), floor, gnss.speed_std_m_s)
                cross = np.zeros(len(gnss)) if gnss.course_std_m_s is None else np.nan_to_num(gnss.course_std_m_s)
                sh = np.hypot(np.maximum(sacc, floor), cross)
                v_std[:, 0] = v_std[:, 1] = sh
                said["velocity_std"] = (f"along the track the speed accuracy floored at drive.gnss_speed_std_m_s = "
                                        f"{floor:g} m/s, across it speed x course accuracy")
        else:
            v_std = v_std.copy()
        flat = np.isnan(v[:, :2]).any(axis=1)
        if flat.any():
            v[flat, :2] = 0.0
            v_std[flat, :2] = NO_VELOCITY_STD_M_S
            said["no_horizontal_velocity"] = int(flat.sum())
        up = np.isnan(v[:, 2])
        if up.any():
            v[up, 2] = 0.0
            v_std[up, 2] = d["gnss_vertical_speed_std_m_s"]
            said["vertical_velocity"] = (f"not measured at {int(up.sum())} fixes: 0 +- drive.gnss_vertical_speed_std_m_s"
                                         f" = {d['gnss_vertical_speed_std_m_s']:g} m/s")
        left = np.isnan(v_std)
        if left.any():
            raise InputError(f"{int(left.any(axis=1).sum())} fixes have a velocity without a std", source=gnss.source)
    notes["gnss_noise"] = said
    return replace(gnss, height_m=h, std_ned_m=std, v_n=v, v_std_ned=v_std, speed_std_m_s=None, course_std_m_s=None,
                   hdop=None)


def decorrelated(gnss: GnssPositions, correlation_s: float) -> GnssPositions:
    """``gnss`` with each std widened by ``sqrt(max(1, correlation_s / dt))``, ``dt`` the time
    since the fix before (the first fix: as after a gap)."""
    if not correlation_s > 0 or len(gnss) < 2:
        return gnss
    dt = np.r_[np.inf, np.diff(gnss.time_s)]
    k = np.sqrt(np.maximum(1.0, correlation_s / dt))[:, None]
    return replace(gnss, std_ned_m=gnss.std_ned_m * k,
                   v_std_ned=None if gnss.v_std_ned is None else gnss.v_std_ned * k)
