"""Kinematic positioning from the same code pseudoranges and Dopplers as the single-point
solution, over all epochs at once: a Kalman filter whose state is the receiver's position and
velocity (ECEF), a clock per system and the clock's drift, carried from epoch to epoch by a
car's motion and the receiver clock's model, and a Rauch-Tung-Striebel smoother over it.

Why: in a city most of an epoch's satellites may arrive reflected, and the reflections can
agree with each other well enough that a single epoch's test keeps them. Against the state
carried from the epoch before (a metre or two off, its velocity from the Doppler, which a
reflection hardly moves) a reflected pseudorange of tens of metres stands out. Each
pseudorange and each Doppler is tested alone against that prediction, its innovation over
its own std in the innovation covariance, at the single-point test's level
(``spp.FDE_ALPHA``), and a pseudorange is kept only where the epoch's own single-point test
(``spp.solve_epoch``) keeps it too, where that solves; the rest update the state together.

The models, none chosen on a drive's errors: the vehicle's acceleration is white, with
Groves's density for a car horizontally (2013, sec. 9.4.2.2: 10 m^2/s^3) and a tenth of it
vertically (a road's height changes slowly; ours, not tuned); the clock is the tightly coupled filter's TCXO
(Brown and Hwang's h0 = 2e-19, h-2 = 2e-20, one oscillator for every system's clock, whose
inter-system biases wander 1 cm/sqrt(s)); the measurements' variances are the single-point
solution's (``spp.pseudorange_variance``, ``spp.doppler_variance``), a pseudorange's widened
by ``CODE_CORRELATION_S`` over the epoch interval: its errors (multipath, reflections, the
atmosphere the models miss) are not new at every epoch, and fed as if they were they would
tell the filter in a minute what they tell it once per correlation time (the rule of
correlated fixes, ``processing/gnss_noise.py``). 15 s is the simulator's multipath correlation;
it was chosen over white code on the simulated canyon and the phone's city drive, where it
was better on both, before the Hong Kong drive was run with it. The code is not
Doppler-smoothed: the filter does that.

The filter starts from the first epoch the single-point solution solves and starts again
from one when it has lost the track (``LOST_EPOCHS`` epochs in a row where fewer than two of
five or more pseudoranges pass); the smoother runs over each track alone. A system's clock
is set from the median of its satellites' residuals when it first appears, and again when
the receiver steps it (all off by more than ``CLOCK_RESET_M``).
"""

from __future__ import annotations

import numpy as np
from scipy.stats import chi2

from landnav.ephemeris import Ephemerides, GlonassEphemerides, Klobuchar
from landnav.gnss import geometry, spp
from landnav.gnss.fixes import c_en
from landnav.gnss.geometry import C_M_S
from landnav.observations import Observations

SYSTEMS = "GREC"
CLK, DRIFT, DIM = 6, 10, 11                     # clock of system k at CLK + k
ACCEL_PSD_M2_S3 = (10.0, 10.0, 1.0)             # north, east, down
CLOCK_BIAS_PSD = 2e-19 / 2 * C_M_S ** 2
CLOCK_DRIFT_PSD = 2 * np.pi ** 2 * 2e-20 * C_M_S ** 2
ISB_PSD = 1e-4
CLOCK_INIT_VAR = 100.0 ** 2
UNSEEN_VAR = 1e4 ** 2                           # a clock (or drift) no satellite has shown yet
CLOCK_RESET_M = 1e4
GATE = float(np.sqrt(chi2.ppf(1.0 - spp.FDE_ALPHA, 1)))
LOST_EPOCHS = 3
CODE_CORRELATION_S = 15.0


def transition(x: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The state's transition and process noise over ``dt`` at the state ``x``."""
    F = np.eye(DIM)
    F[0:3, 3:6] = np.eye(3) * dt
    F[CLK:CLK + 4, DRIFT] = dt
    lat, lon, _h = spp._llh(x[:3])
    c_ne = c_en(np.asarray(lat), np.asarray(lon))     # ECEF to NED
    qa = c_ne.T @ np.diag(ACCEL_PSD_M2_S3) @ c_ne
    Q = np.zeros((DIM, DIM))
    Q[0:3, 0:3], Q[0:3, 3:6], Q[3:6, 3:6] = qa * dt ** 3 / 3, qa * dt ** 2 / 2, qa * dt
    Q[3:6, 0:3] = Q[0:3, 3:6]
    sf, sg = CLOCK_BIAS_PSD, CLOCK_DRIFT_PSD
    Q[CLK:CLK + 4, CLK:CLK + 4] = (sf * dt + sg * dt ** 3 / 3) + np.eye(4) * ISB_PSD * dt
    Q[CLK:CLK + 4, DRIFT] = Q[DRIFT, CLK:CLK + 4] = sg * dt ** 2 / 2
    Q[DRIFT, DRIFT] = sg * dt
    return F, Q


def measurements(s: spp._Sat, x: np.ndarray, t: float, klob: Klobuchar | None
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """At the state ``x``, the epoch's satellites above the mask: innovations (measured less
    predicted), their rows, variances, which are pseudoranges (else Dopplers), and each row's
    satellite (index into ``s``)."""
    r, v = x[:3], x[3:6]
    rng, delay, var, el = spp.delays(s, r, t, klob)
    los = geometry.ranges(s.pos, r)[1]
    up = el >= spp.ELEVATION_MASK_RAD
    col = np.array([SYSTEMS.index(c) for c in s.system], dtype=int)
    i_pr = np.flatnonzero(up)
    z_pr = s.pr_m[i_pr] - (rng[i_pr] + x[CLK + col[i_pr]] - C_M_S * s.clock_s[i_pr] + delay[i_pr])
    H_pr = np.zeros((len(i_pr), DIM))
    H_pr[:, 0:3] = -los[i_pr]
    H_pr[np.arange(len(i_pr)), CLK + col[i_pr]] = 1.0
    i_d = np.flatnonzero(up & np.isfinite(s.doppler_hz))
    rate = -C_M_S / s.freq_hz[i_d] * s.doppler_hz[i_d]
    sv = s.vel[i_d]
    sagnac = geometry.OMEGA_E / C_M_S * (sv[:, 0] * r[1] - sv[:, 1] * r[0])
    y = rate - np.einsum("ij,ij->i", los[i_d], sv) + C_M_S * s.drift[i_d] - sagnac
    z_d = y - (-los[i_d] @ v + x[DRIFT])
    H_d = np.zeros((len(i_d), DIM))
    H_d[:, 3:6] = -los[i_d]
    H_d[:, DRIFT] = 1.0
    return (np.r_[z_pr, z_d], np.vstack([H_pr, H_d]), np.r_[var[i_pr], spp.doppler_variance(s.cn0[i_d])],
            np.r_[np.ones(len(i_pr), bool), np.zeros(len(i_d), bool)], np.r_[i_pr, i_d])


def _set_clocks(s: spp._Sat, z: np.ndarray, is_pr: np.ndarray, idx: np.ndarray, x: np.ndarray, P: np.ndarray,
                F: np.ndarray, known: set[str]) -> int:
    """Sets each clock of a system seen here that is not yet known, or that the receiver
    stepped, from its satellites' median residual (``measurements``' innovations ``z``, moved
    with it): a state started afresh, in the covariance and in the transition into this epoch
    (the smoother then does not tie it to the old one); returns how many were stepped."""
    steps = 0
    for k, letter in enumerate(SYSTEMS):
        mine = is_pr & (s.system[idx] == letter)
        if not mine.any():
            continue
        m = float(np.median(z[mine]))
        if letter in known and abs(m) <= CLOCK_RESET_M:
            continue
        steps += letter in known
        x[CLK + k] += m
        z[mine] -= m
        P[CLK + k, :] = P[:, CLK + k] = 0.0
        P[CLK + k, CLK + k] = CLOCK_INIT_VAR
        F[CLK + k, :] = 0.0
        known.add(letter)
    return steps


def _start(fix: spp.EpochFix) -> tuple[np.ndarray, np.ndarray]:
    """A track's first state from a single-point fix (its velocity where it has one)."""
    x, P = np.zeros(DIM), np.eye(DIM) * UNSEEN_VAR
    x[:3], P[:3, :3] = fix.ecef_m, fix.cov_m2
    if np.isfinite(fix.velocity_m_s).all():
        x[3:6], P[3:6, 3:6] = fix.velocity_m_s, fix.velocity_cov
    else:
        P[3:6, 3:6] = np.eye(3) * 30.0 ** 2
    return x, P


Record = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def _rts(track: list[Record]) -> list[tuple[np.ndarray, np.ndarray]]:
    """The smoothed states of one track: (x-, P-, x+, P+, F into this epoch) per epoch."""
    xs, Ps = track[-1][2], track[-1][3]
    out = [(xs, Ps)]
    for k in range(len(track) - 2, -1, -1):
        _xm, _Pm, xp, Pp, _F = track[k]
        xm1, Pm1, _xp1, _Pp1, F1 = track[k + 1]
        C = np.linalg.solve(Pm1.T, (Pp @ F1.T).T).T
        xs = xp + C @ (xs - xm1)
        Ps = Pp + C @ (Ps - Pm1) @ C.T
        out.append((xs, (Ps + Ps.T) / 2))
    return out[::-1]


def solve(obs: Observations, eph: Ephemerides, klob: Klobuchar | None, x0: np.ndarray | None = None,
          glonass: GlonassEphemerides | None = None) -> tuple[list[spp.EpochFix], dict[str, int]]:
    """The smoothed fix of every epoch the tracks hold with at least one pseudorange, and
    counts (as ``spp.solve``'s, and the tracks, restarts and clock steps)."""
    counts = {"epochs": 0, "solved": 0, "satellites_used": 0, "satellites_excluded": 0, "no_fix": 0,
              "tracks": 0, "clock_steps": 0}
    order = np.argsort(obs.time_s, kind="stable")
    t_all = obs.time_s[order]
    bounds = np.flatnonzero(np.r_[True, np.diff(t_all) > 0, True])
    tracks: list[list[Record]] = []
    meta: list[list[tuple[float, list[str], list[str]]]] = []     # per epoch: time, satellites used, excluded
    x = P = None
    known: set[str] = set()
    t_prev, lost, last = 0.0, 0, (None if x0 is None else np.asarray(x0, dtype=float))
    for a, b in zip(bounds[:-1], bounds[1:]):
        t = float(t_all[a])
        counts["epochs"] += 1
        s = spp.satellites(eph, t, obs.sat, obs.values, order[a:b], glonass)
        if x is None or lost >= LOST_EPOCHS:
            fix = spp.solve_epoch(s, t, klob, last) if len(s.sat) else None
            if fix is None:
                counts["no_fix"] += 1
                continue
            spp.velocity(s, fix)
            x, P = _start(fix)
            known = set()
            z, _H, _R, is_pr, idx = measurements(s, x, t, klob)
            counts["clock_steps"] += _set_clocks(s, z, is_pr, idx, x, P, np.eye(DIM), known)
            tracks.append([(x.copy(), P.copy(), x.copy(), P.copy(), np.eye(DIM))])
            meta.append([(t, list(fix.used), list(fix.excluded))])
            t_prev, lost, last = t, 0, fix.ecef_m
            continue
        F, Q = transition(x, t - t_prev)
        x, P = F @ x, F @ P @ F.T + Q
        xm, Pm = x.copy(), P.copy()
        used: list[str] = []
        excluded: list[str] = []
        if len(s.sat):
            z, H, R, is_pr, idx = measurements(s, x, t, klob)
            counts["clock_steps"] += _set_clocks(s, z, is_pr, idx, x, P, F, known)
            xm, Pm = x.copy(), P.copy()       # a clock started afresh is part of the prior
            R = np.where(is_pr, R * max(1.0, CODE_CORRELATION_S / (t - t_prev)), R)
            ok = np.abs(z) <= GATE * np.sqrt(np.einsum("ij,jk,ik->i", H, P, H) + R)
            snap = spp.solve_epoch(s, t, klob, x[:3])
            if snap is not None:
                ok &= ~is_pr | np.isin(s.sat[idx].astype(str), snap.used)
            used = sorted({str(s.sat[i]) for i in idx[ok & is_pr]})
            excluded = sorted({str(s.sat[i]) for i in idx[~ok & is_pr]})
            if ok.any():
                Hk, Rk = H[ok], np.diag(R[ok])
                S = Hk @ P @ Hk.T + Rk
                K = np.linalg.solve(S, Hk @ P).T
                x = x + K @ z[ok]
                A = np.eye(DIM) - K @ Hk
                P = A @ P @ A.T + K @ Rk @ K.T
            n_pr = int(is_pr.sum())
            lost = lost + 1 if n_pr >= 5 and int((ok & is_pr).sum()) < 2 else 0
        tracks[-1].append((xm, Pm, x.copy(), P.copy(), F))
        meta[-1].append((t, used, excluded))
        t_prev, last = t, x[:3]
    fixes: list[spp.EpochFix] = []
    for track, info in zip(tracks, meta):
        counts["tracks"] += 1
        for (xs, Ps), (t, used, excluded) in zip(_rts(track), info):
            if not used:
                counts["no_fix"] += 1
                continue
            clock = {c: float(xs[CLK + k]) for k, c in enumerate(SYSTEMS) if any(u[0] == c for u in used)}
            fixes.append(spp.EpochFix(t, xs[:3], Ps[:3, :3], clock, used, excluded, np.nan,
                                      velocity_m_s=xs[3:6], velocity_cov=Ps[3:6, 3:6]))
            counts["solved"] += 1
            counts["satellites_used"] += len(used)
            counts["satellites_excluded"] += len(excluded)
    return fixes, counts
