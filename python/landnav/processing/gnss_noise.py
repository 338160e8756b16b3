"""The GNSS fixes' noise as the filter sees it: one rule, applied once per run after the
readers and the preset have given each fix its std.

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

from landnav.types import GnssPositions


def decorrelated(gnss: GnssPositions, correlation_s: float) -> GnssPositions:
    """``gnss`` with each std widened by ``sqrt(max(1, correlation_s / dt))``, ``dt`` the time
    since the fix before (the first fix: as after a gap)."""
    if not correlation_s > 0 or len(gnss) < 2:
        return gnss
    dt = np.r_[np.inf, np.diff(gnss.time_s)]
    k = np.sqrt(np.maximum(1.0, correlation_s / dt))[:, None]
    return replace(gnss, std_ned_m=gnss.std_ned_m * k,
                   v_std_ned=None if gnss.v_std_ned is None else gnss.v_std_ned * k)
