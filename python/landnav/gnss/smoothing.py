"""Doppler-smoothed pseudoranges (the Hatch filter with the range change integrated from the
Doppler instead of the carrier phase): per satellite and signal, along a continuous track,

    P_s(k) = P(k) / n + (1 - 1/n) (P_s(k-1) + dR(k)),   n = min(k, WINDOW_EPOCHS),
    dR(k) = -lambda (D(k-1) + D(k)) / 2 (t(k) - t(k-1)),

so the code's noise and fast multipath average down over the window while the range follows the
Doppler. The receiver clock's drift is in both the code and the Doppler, so it cancels. A track
restarts at a gap of more than 1.5 epoch intervals, a missing Doppler, or where the code leaves
the smoothed range by more than ``JUMP_M`` (a reflection appearing or ending). The carrier's
loss-of-lock flag does not restart it: the Doppler is the tracking loop's frequency, which a
cycle slip leaves whole. (Restarting there, the simulated canyon's fixes with the carrier's
flags were 9.50 m and 11.16 m horizontal RMS, 4.85 m and 7.82 m without; chosen there, the
phone's log has no carrier, before the Hong Kong drive was run.)
The window is the Hatch filter's usual 100 s (Hatch 1982; RTKLIB's default smoothing window);
the jump is ten times a weak signal's code noise (4 m at 30 dB-Hz). Neither was chosen on a
drive's score.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from landnav.gnss.geometry import C_M_S
from landnav.observations import Observations

WINDOW_S = 100.0
JUMP_M = 40.0
# code, Doppler, carrier (Hz) of the signals smoothed (GLONASS is on a channel's frequency: not here)
SIGNALS = (("C1C", "D1C", 1575.42e6, "GEJ"), ("C1X", "D1X", 1575.42e6, "E"), ("C2I", "D2I", 1561.098e6, "C"))


def doppler_smoothed(obs: Observations, window_s: float = WINDOW_S, jump_m: float = JUMP_M
                     ) -> tuple[Observations, dict[str, int]]:
    """``obs`` with its code pseudoranges smoothed (see the module docstring), and counts of the
    values smoothed and of the restarts."""
    values = dict(obs.values)
    counts = {"smoothed": 0, "restarts": 0}
    sat = obs.sat.astype(str)
    epochs = obs.epochs()
    step = float(np.median(np.diff(epochs))) if len(epochs) > 1 else 1.0
    window = max(1, int(round(window_s / step)))
    for code, dop, freq, systems in SIGNALS:
        if code not in values or dop not in values:
            continue
        p = values[code].copy()
        d = values[dop]
        lam = C_M_S / freq
        for s in np.unique(sat):
            if s[0] not in systems:
                continue
            rows = np.flatnonzero((sat == s) & np.isfinite(p))
            n = 0
            prev_t = prev_d = smoothed = 0.0
            for r in rows:
                t = float(obs.time_s[r])
                restart = n == 0 or t - prev_t > 1.5 * step or not np.isfinite(d[r]) or not np.isfinite(prev_d)
                if not restart:
                    predicted = smoothed - lam * 0.5 * (prev_d + d[r]) * (t - prev_t)
                    if abs(p[r] - predicted) > jump_m:
                        restart = True
                        counts["restarts"] += 1
                if restart:
                    n, smoothed = 1, float(p[r])
                else:
                    n = min(n + 1, window)
                    smoothed = p[r] / n + (1.0 - 1.0 / n) * predicted
                    counts["smoothed"] += 1
                p[r] = smoothed
                prev_t, prev_d = t, float(d[r])
        values[code] = p
    return replace(obs, values=values), counts
