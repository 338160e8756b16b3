"""GLONASS satellite positions, velocities and clocks from broadcast ephemerides (ICD GLONASS
CDMA/FDMA 2008, A.3.1.2): the broadcast PZ-90 state integrated from its time to the time asked
with fourth-order Runge-Kutta, under the central field with the J2 term, the Earth's rotation
(the frame turns) and the broadcast luni-solar acceleration held constant. Steps of at most 60 s
(the integration error is below 1 mm over the 15 min a record is used for; tested against a
one-second step). The clock: -tau_n + gamma_n (t - toe); the relativistic effect is in the
broadcast clock. PZ-90.11 and WGS84 agree at the centimetre level.
"""

from __future__ import annotations

import numpy as np

from landnav.ephemeris import GlonassEphemerides
from landnav.gnss.orbits import records_at

MU_M3_S2 = 398600.4418e9
AE_M = 6378136.0
J2 = 1082625.75e-9
OMEGA_E = 7.292115e-5
MAX_STEP_S = 60.0
MAX_AGE_S = 1800.0          # |t - toe| of a usable record (records come every 30 min)
L1_BASE_HZ, L1_STEP_HZ = 1602.0e6, 0.5625e6


def _rate(x: np.ndarray, acc: np.ndarray) -> np.ndarray:
    """d/dt of the states ``x`` (n, 6) in the rotating PZ-90 frame."""
    r = x[:, :3]
    v = x[:, 3:]
    r2 = np.einsum("ij,ij->i", r, r)
    rr = np.sqrt(r2)
    mu_r3 = MU_M3_S2 / (r2 * rr)
    j2 = 1.5 * J2 * MU_M3_S2 * AE_M ** 2 / (r2 ** 2 * rr)
    z2 = 5.0 * r[:, 2] ** 2 / r2
    a = np.empty_like(r)
    a[:, 0] = -mu_r3 * r[:, 0] - j2 * r[:, 0] * (1.0 - z2) + OMEGA_E ** 2 * r[:, 0] + 2.0 * OMEGA_E * v[:, 1]
    a[:, 1] = -mu_r3 * r[:, 1] - j2 * r[:, 1] * (1.0 - z2) + OMEGA_E ** 2 * r[:, 1] - 2.0 * OMEGA_E * v[:, 0]
    a[:, 2] = -mu_r3 * r[:, 2] - j2 * r[:, 2] * (3.0 - z2)
    return np.hstack([v, a + acc])


def states(geph: GlonassEphemerides, t_s: np.ndarray, max_step_s: float = MAX_STEP_S
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Positions (m), velocities (m/s), clock offsets (s) and drifts (s/s) of record k at
    ``t_s[k]`` (GPS seconds since the GPS epoch)."""
    t = np.asarray(t_s, dtype=float)
    span = t - geph.toe_s
    n = max(1, int(np.ceil(np.max(np.abs(span)) / max_step_s))) if len(t) else 1
    h = (span / n)[:, None]
    x = np.hstack([geph.pos_m, geph.vel_m_s]).astype(float)
    acc = geph.acc_m_s2
    for _ in range(n):
        k1 = _rate(x, acc)
        k2 = _rate(x + 0.5 * h * k1, acc)
        k3 = _rate(x + 0.5 * h * k2, acc)
        k4 = _rate(x + h * k3, acc)
        x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    clock = -geph.tau_n_s + geph.gamma_n * span
    return x[:, :3], x[:, 3:], clock, np.asarray(geph.gamma_n, dtype=float)


def usable(geph: GlonassEphemerides, sat: str, t_s: float) -> int | None:
    """The record of ``sat`` to use at ``t_s``: healthy, its toe nearest within 30 min
    (``orbits.records_at``)."""
    k = int(records_at(geph.sat, geph.toe_s, geph.health == 0, np.array([sat]), np.array([t_s]), MAX_AGE_S)[0])
    return k if k >= 0 else None


def frequency_hz(channel: np.ndarray) -> np.ndarray:
    """The G1 carrier of FDMA channel k: 1602 MHz + k 0.5625 MHz."""
    out: np.ndarray = L1_BASE_HZ + np.asarray(channel, dtype=float) * L1_STEP_HZ
    return out
