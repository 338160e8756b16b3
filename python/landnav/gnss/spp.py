"""Single-point positioning: each epoch's receiver position, clock per system, velocity and clock
drift from code pseudoranges and Doppler, by weighted least squares.

Per satellite: the signal's transmission time from its pseudorange, the satellite's position
and clock there (``orbits``; its group delay for the signal), the range with the Sagnac term,
the Klobuchar ionosphere (scaled to the signal's frequency) and the Saastamoinen troposphere.
Weights follow the signal's C/N0 by the SIGMA-epsilon model (Hartinger and Brunner 1999:
sigma^2 = 1.61e4 m^2 Hz x 10^(-C/N0 / 10) for L1 C/A, sigma 0.7 m at 45 dB-Hz, 4 m at 30) with
the atmosphere models' own errors added (RTKLIB's: half the ionosphere delay, 0.3 m of the
troposphere's zenith at the elevation). None of these was chosen by looking at a drive's errors.

A city's reflected signals are measurements with a bias no weight knows. Each solution is
tested (its weighted residuals' sum against the chi-square quantile ``1 - FDE_ALPHA`` for its
degrees of freedom); while it fails, the satellite with the largest standardised residual
(the residual over its own std in the residual covariance) is excluded and the epoch solved
again, down to one degree of freedom. An epoch that still fails, or has no degree of freedom
left, gets no fix. The std of a fix is the solution's covariance, scaled by the residuals'
a-posteriori variance factor where that exceeds 1 (the weights were too optimistic there): the
larger of the final solution's and that of all the epoch's satellites before any was excluded.
Excluding satellites until the rest agree leaves residuals that agree by construction, while
the reflected signals that remain still move the fix; the first factor keeps what the epoch's
measurements said of their own quality. (On the simulated city canyon this brings RMS(z) from
2.9 to 1.6 and leaves the fixes as they were.)

A reflected signal that the fix follows alone (high leverage: it is the only one in its
direction) leaves a small residual and no trace in either factor. The covariance that does not
trust the weights, the heteroscedasticity-consistent one (HC3, MacKinnon and White 1985), sums
each satellite's leave-one-out shift of the solution, ``C H' W diag(v^2 / (1 - h)^2) W H C``
with h the satellite's leverage; where its position trace is larger, the std is scaled up to
it. ``std_scale`` is the factor applied. (Chosen on the simulated canyon and the phone's city
drive before the Hong Kong drive was run: canyon RMS(z) 1.54 and 2.64 to 0.98 and 2.10; with
white noise at the weights' own level it is 0.95 before and 0.85 after, a std some 10 % too
large where the weights are right.)
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np
from scipy.stats import chi2

from landnav.ephemeris import Ephemerides, GlonassEphemerides, Klobuchar
from landnav.gnss import atmosphere, geometry, orbits, smoothing
from landnav.gnss import glonass as glonass_orbits
from landnav.gnss.geometry import C_M_S
from landnav.observations import Observations

# the signal each system's fix uses: code, Doppler and C/N0 codes, carrier frequency (Hz)
SIGNALS = {"G": ("C1C", "D1C", "S1C", 1575.42e6), "E": ("C1C", "D1C", "S1C", 1575.42e6),
           "C": ("C2I", "D2I", "S2I", 1561.098e6), "R": ("C1C", "D1C", "S1C", 1602.0e6)}   # GLONASS: by channel
# the same signal under another attribute: Galileo E1 as B+C combined (RINEX 2 files, some receivers)
ALTERNATES = {"E": (("C1X", "D1X", "S1X"),)}
SIGMA_EPSILON_M2HZ = 1.61e4
IONO_MISS = 0.5                # the share of the Klobuchar delay it misses (1 sigma; RTKLIB's)
TROP_ZENITH_M = 0.3            # the troposphere model's error at the zenith (m; RTKLIB's)
ELEVATION_MASK_RAD = np.radians(15.0)
FDE_ALPHA = 1e-3
MAX_ITERATIONS = 10


@dataclass
class EpochFix:
    """One epoch's solution: ECEF position (m) and its 3x3 covariance, receiver clock (m of
    range) per system, velocity (m/s) and its covariance (NaN without Doppler), the satellites
    used and excluded, the variance factors of the satellites used and of all before any was
    excluded, and the factor their covariance was scaled by (``cov_m2`` includes it)."""

    time_s: float
    ecef_m: np.ndarray
    cov_m2: np.ndarray
    clock_m: dict[str, float]
    used: list[str]
    excluded: list[str]
    variance_factor: float
    velocity_m_s: np.ndarray = field(default_factory=lambda: np.full(3, np.nan))
    velocity_cov: np.ndarray = field(default_factory=lambda: np.full((3, 3), np.nan))
    first_variance_factor: float = np.nan
    std_scale: float = 1.0


@dataclass
class _Sat:
    """What one epoch knows about each satellite it tracks (arrays over the satellites)."""

    sat: np.ndarray
    system: np.ndarray
    pr_m: np.ndarray
    doppler_hz: np.ndarray
    cn0: np.ndarray
    freq_hz: np.ndarray
    pos: np.ndarray
    vel: np.ndarray
    clock_s: np.ndarray
    drift: np.ndarray


def signals(sat: np.ndarray, values: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per row: the pseudorange, Doppler, C/N0 and carrier of the signal its system's fix uses
    (``SIGNALS``, with ``ALTERNATES`` where the first is blank); NaN for no such signal."""
    m = len(sat)
    system = np.array([str(x)[:1] for x in sat])
    out = [np.full(m, np.nan) for _ in range(4)]
    for letter, (code, dop, cn0, freq) in SIGNALS.items():
        rows = system == letter
        for c, d, n in ((code, dop, cn0), *ALTERNATES.get(letter, ())):
            if c not in values:
                continue
            take = rows & ~np.isfinite(out[0]) & np.isfinite(values[c])
            out[0][take] = values[c][take]
            for a, key in ((out[1], d), (out[2], n)):
                if key in values:
                    a[take] = values[key][take]
            out[3][take] = freq
    return out[0], out[1], out[2], out[3]


def at_transmission(eph: Ephemerides, glonass: GlonassEphemerides | None, system: np.ndarray, rec: np.ndarray,
                    t_rx: np.ndarray, pr_m: np.ndarray, freq_hz: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Each satellite (record ``rec`` of ``eph``, or of ``glonass`` for system "R") at its
    signal's transmission time (t_rx - P / c - satellite clock: the receiver clock is inside P):
    position, velocity, clock for the signal (less its group delay: GPS TGD, BeiDou TGD1,
    Galileo BGD E5b/E1), clock drift, and the carrier (GLONASS's by its FDMA channel)."""
    n = len(system)
    pos, vel = np.zeros((n, 3)), np.zeros((n, 3))
    clk, drift = np.zeros(n), np.zeros(n)
    freq = np.array(freq_hz, dtype=float)
    kep = system != "R"
    if kep.any():
        e = eph.select(rec[kep])
        _p, c0 = orbits.positions(e, t_rx[kep], -pr_m[kep] / C_M_S)
        p_, v_, c_, d_ = orbits.states(e, t_rx[kep] - pr_m[kep] / C_M_S - c0)
        pos[kep], vel[kep], clk[kep], drift[kep] = p_, v_, c_ - np.nan_to_num(e.tgd_s), d_
    if (~kep).any() and glonass is not None:
        g = glonass.select(rec[~kep])
        t_tx = t_rx[~kep] - pr_m[~kep] / C_M_S
        _p, _v, c0, _d = glonass_orbits.states(g, t_tx)
        pos[~kep], vel[~kep], clk[~kep], drift[~kep] = glonass_orbits.states(g, t_tx - c0)
        freq[~kep] = glonass_orbits.frequency_hz(g.channel)
    return pos, vel, clk, drift, freq


def satellites(eph: Ephemerides, t_rx: float, sats: np.ndarray, values: dict[str, np.ndarray],
               rows: np.ndarray, glonass: GlonassEphemerides | None = None) -> _Sat:
    """The epoch's satellites with a pseudorange and a usable ephemeris, each at its
    transmission time (``at_transmission``); GLONASS's where ``glonass`` has records."""
    rows = np.asarray(rows, dtype=int)
    sat = np.asarray(sats)[rows]
    pr, dop, cn0, freq = signals(sat, {k: v[rows] for k, v in values.items()})
    keep, ks = [], []
    for i in np.flatnonzero(np.isfinite(pr)):
        s = str(sat[i])
        if s[0] == "R":
            found = glonass_orbits.usable(glonass, s, t_rx) if glonass is not None else None
        else:
            found = orbits.usable(eph, s, t_rx)
        if found is not None:
            keep.append(i)
            ks.append(found)
    use = np.array(keep, dtype=int)
    names = np.array([str(x) for x in sat[use]], dtype=str)
    sys_ = np.array([x[0] for x in names], dtype=str)
    pos, vel, clk, drift, f = at_transmission(eph, glonass, sys_, np.array(ks, dtype=int), np.full(len(use), t_rx),
                                              pr[use], freq[use])
    return _Sat(names, sys_, pr[use], dop[use], cn0[use], f, pos, vel, clk, drift)


def _llh(ecef: np.ndarray) -> tuple[float, float, float]:
    import pymap3d
    lat, lon, h = pymap3d.ecef2geodetic(*ecef, deg=False)
    return float(lat), float(lon), float(h)


def _sub(s: _Sat, use: np.ndarray) -> _Sat:
    return _Sat(*(getattr(s, f.name)[use] for f in fields(_Sat)))


def atmosphere_m(klob: Klobuchar | None, lat_rad: float | np.ndarray, lon_rad: float | np.ndarray,
                 h_m: float | np.ndarray, az_rad: np.ndarray, el_rad: np.ndarray,
                 t_rx: float | np.ndarray, freq_hz: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The modelled ionosphere (Klobuchar, scaled to the signal's frequency; none without its
    parameters) and troposphere (Saastamoinen) delays (m) towards each satellite, from one
    receiver or one per satellite."""
    iono = (atmosphere.klobuchar_m(klob, lat_rad, lon_rad, az_rad, el_rad, t_rx % 604800.0) if klob is not None
            else np.zeros(len(el_rad))) * (atmosphere.L1_HZ / freq_hz) ** 2
    return iono, atmosphere.saastamoinen_m(lat_rad, h_m, el_rad)


def pseudorange_variance(cn0: np.ndarray, iono_m: np.ndarray, el_rad: np.ndarray) -> np.ndarray:
    """The pseudorange's variance (m^2): the SIGMA-epsilon noise by C/N0 and the atmosphere
    models' own errors (see the module docstring)."""
    c = np.where(np.isfinite(cn0) & (cn0 > 0), cn0, 30.0)   # unreported: a weak signal's
    out: np.ndarray = SIGMA_EPSILON_M2HZ * 10.0 ** (-c / 10.0) + atmosphere_variance(iono_m, el_rad)
    return out


def atmosphere_variance(iono_m: np.ndarray, el_rad: np.ndarray) -> np.ndarray:
    """The atmosphere models' own errors (m^2): the part of ``pseudorange_variance`` that stays
    over a satellite's pass."""
    out: np.ndarray = (IONO_MISS * iono_m) ** 2 + (TROP_ZENITH_M / (np.sin(el_rad) + 0.1)) ** 2
    return out


def delays(s: _Sat, rx_ecef: np.ndarray, t_rx: float, klob: Klobuchar | None
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """For a receiver at ``rx_ecef`` (near the Earth's surface): each satellite's geometric
    range with the Sagnac term, its modelled atmospheric delay (m), the pseudorange's variance
    (m^2) and its elevation."""
    rng, los = geometry.ranges(s.pos, rx_ecef)
    lat, lon, h = _llh(rx_ecef)
    az, el = geometry.azimuth_elevation(lat, lon, los)
    iono, trop = atmosphere_m(klob, lat, lon, h, az, el, t_rx, s.freq_hz)
    return rng, iono + trop, pseudorange_variance(s.cn0, iono, el), el


def _model(s: _Sat, x: np.ndarray, t_rx: float, klob: Klobuchar | None, systems: list[str]
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """At the state ``x`` (x, y, z, a clock per system): the residuals (m), the design matrix,
    the residuals' variances (m^2) and the elevations. Far from the Earth's surface (the first
    iteration from its centre) no atmosphere and unit weights."""
    if np.linalg.norm(x[:3]) < 6.0e6:
        rng, los = geometry.ranges(s.pos, x[:3])
        el = np.full(len(rng), np.pi / 2)
        delay = np.zeros(len(rng))
        var = np.full(len(rng), 100.0)
    else:
        rng, delay, var, el = delays(s, x[:3], t_rx, klob)
        los = geometry.ranges(s.pos, x[:3])[1]
    col = np.array([systems.index(c) for c in s.system])
    H = np.zeros((len(rng), 3 + len(systems)))
    H[:, :3] = -los
    H[np.arange(len(rng)), 3 + col] = 1.0
    v = s.pr_m - (rng + x[3 + col] - C_M_S * s.clock_s + delay)
    return v, H, var, el


def _wls(s: _Sat, x0: np.ndarray, t_rx: float, klob: Klobuchar | None, systems: list[str]
         ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
    """Gauss-Newton from ``x0``: the state, its covariance, and at it the residuals, the design
    matrix, the residuals' variances and the elevations; None if the geometry is singular or it
    does not converge."""
    x = x0.copy()
    for _ in range(MAX_ITERATIONS):
        v, H, var, _el = _model(s, x, t_rx, klob, systems)
        N = H.T @ (H / var[:, None])
        try:
            cov = np.linalg.inv(N)
        except np.linalg.LinAlgError:
            return None
        dx = cov @ (H.T @ (v / var))
        x = x + dx
        if np.linalg.norm(dx) < 1e-4:
            v, H, var, el = _model(s, x, t_rx, klob, systems)
            return x, np.linalg.inv(H.T @ (H / var[:, None])), v, H, var, el
    return None


def robust_covariance(cov: np.ndarray, v: np.ndarray, H: np.ndarray, var: np.ndarray) -> np.ndarray:
    """HC3 of a weighted least-squares solution (``cov`` = (H' W H)^-1, W = 1 / ``var``,
    residuals ``v``): the sum over the measurements of the solution's shift when each is left
    out, squared (to first order), so it holds whatever the measurements' real variances."""
    Hw = H / var[:, None]
    h = np.clip(np.einsum("ij,jk,ik->i", H, cov, H) / var, 0.0, 0.999)
    out: np.ndarray = cov @ ((Hw * (v ** 2 / (1.0 - h) ** 2)[:, None]).T @ Hw) @ cov
    return out


def robust_ratio(cov: np.ndarray, v: np.ndarray, H: np.ndarray, var: np.ndarray) -> float:
    """The position trace of ``robust_covariance`` over that of ``cov``."""
    return float(np.trace(robust_covariance(cov, v, H, var)[:3, :3]) / np.trace(cov[:3, :3]))


def solve_epoch(s: _Sat, t_rx: float, klob: Klobuchar | None, x0: np.ndarray | None = None) -> EpochFix | None:
    """The epoch's fix (see the module docstring), or None."""
    x3 = np.zeros(3) if x0 is None else np.asarray(x0, dtype=float)
    use = np.ones(len(s.sat), dtype=bool)
    excluded: list[str] = []
    first: float | None = None          # the variance factor of all the satellites above the mask
    for _ in range(len(s.sat)):
        systems = sorted(set(s.system[use]))
        n = 3 + len(systems)
        if use.sum() < n + 1:
            return None
        sub = _sub(s, use)
        got = _wls(sub, np.concatenate([x3, np.zeros(len(systems))]), t_rx, klob, systems)
        if got is None:
            return None
        x, cov, v, H, var, el = got
        low = el < ELEVATION_MASK_RAD
        if low.any():          # the mask needs a position: drop the low ones and solve again
            idx = np.flatnonzero(use)
            use[idx[low]] = False
            x3 = x[:3]
            continue
        dof = int(use.sum()) - n
        ssr = float(np.sum(v ** 2 / var))
        first = ssr / dof if first is None else first
        if ssr <= chi2.ppf(1.0 - FDE_ALPHA, dof):
            factor = ssr / dof
            clock = {c: float(x[3 + i]) for i, c in enumerate(systems)}
            scale = max(1.0, factor, first, robust_ratio(cov, v, H, var))
            return EpochFix(t_rx, x[:3], cov[:3, :3] * scale, clock, list(sub.sat), excluded,
                            factor, first_variance_factor=first, std_scale=scale)
        if dof < 2:
            return None
        # the standardised residuals: each over its std in the residual covariance R - H C H'
        r_var = var - np.einsum("ij,jk,ik->i", H, cov, H)
        w = np.abs(v) / np.sqrt(np.maximum(r_var, 1e-6 * var))
        worst = int(np.argmax(w))
        idx = np.flatnonzero(use)
        excluded.append(str(s.sat[idx[worst]]))
        use[idx[worst]] = False
        x3 = x[:3]
    return None


DOPPLER_SIGMA_M_S = 0.1        # a 45 dB-Hz signal's range-rate noise; weaker ones by the SIGMA-epsilon ratio


def doppler_variance(cn0: np.ndarray) -> np.ndarray:
    """The range rate's variance ((m/s)^2) by C/N0."""
    c = np.where(np.isfinite(cn0) & (cn0 > 0), cn0, 30.0)
    out: np.ndarray = DOPPLER_SIGMA_M_S ** 2 * 10.0 ** ((45.0 - c) / 10.0)
    return out


def velocity(s: _Sat, fix: EpochFix) -> None:
    """``fix``'s velocity and clock drift from the used satellites' Doppler (range rate
    -lambda D against the line of sight, the satellites' own velocity and clock drift, and
    their part of the Sagnac rate), by weighted least squares with the same test, exclusion and
    variance factors as the position; left NaN with fewer than five Dopplers."""
    use = np.isin(s.sat, fix.used) & np.isfinite(s.doppler_hz)
    first: float | None = None
    for _ in range(len(s.sat)):
        if use.sum() < 5:
            return
        sub = _sub(s, use)
        rng, los = geometry.ranges(sub.pos, fix.ecef_m)
        rate = -C_M_S / sub.freq_hz * sub.doppler_hz
        sagnac = geometry.OMEGA_E / C_M_S * (sub.vel[:, 0] * fix.ecef_m[1] - sub.vel[:, 1] * fix.ecef_m[0])
        y = rate - np.einsum("ij,ij->i", los, sub.vel) + C_M_S * sub.drift - sagnac
        H = np.column_stack([-los, np.ones(len(y))])
        var = doppler_variance(sub.cn0)
        cov = np.linalg.inv(H.T @ (H / var[:, None]))
        x = cov @ (H.T @ (y / var))
        v = y - H @ x
        dof = int(use.sum()) - 4
        ssr = float(np.sum(v ** 2 / var))
        first = ssr / dof if first is None else first
        if ssr <= chi2.ppf(1.0 - FDE_ALPHA, dof):
            fix.velocity_m_s = x[:3]
            fix.velocity_cov = cov[:3, :3] * max(1.0, ssr / dof, first)
            return
        r_var = var - np.einsum("ij,jk,ik->i", H, cov, H)
        worst = int(np.argmax(np.abs(v) / np.sqrt(np.maximum(r_var, 1e-6 * var))))
        use[np.flatnonzero(use)[worst]] = False


def solve(obs: Observations, eph: Ephemerides, klob: Klobuchar | None,
          x0: np.ndarray | None = None, glonass: GlonassEphemerides | None = None,
          smooth_s: float = smoothing.WINDOW_S) -> tuple[list[EpochFix], dict[str, int]]:
    """Every epoch of ``obs``: the fixes, and counts (epochs, solved, satellites used and
    excluded, code values Doppler-smoothed). The pseudoranges are Doppler-smoothed over
    ``smooth_s`` first (``gnss.smoothing``; 0: not). Each epoch starts from the fix before (or
    ``x0``, else the Earth's centre)."""
    fixes: list[EpochFix] = []
    counts = {"epochs": 0, "solved": 0, "satellites_used": 0, "satellites_excluded": 0, "no_fix": 0}
    if smooth_s > 0:
        obs, sm = smoothing.doppler_smoothed(obs, smooth_s)
        counts |= {"code_smoothed": sm["smoothed"], "smoothing_restarts": sm["restarts"]}
    order = np.argsort(obs.time_s, kind="stable")
    t_all = obs.time_s[order]
    bounds = np.flatnonzero(np.r_[True, np.diff(t_all) > 0, True])
    last = None if x0 is None else np.asarray(x0, dtype=float)
    for a, b in zip(bounds[:-1], bounds[1:]):
        rows = order[a:b]
        t = float(t_all[a])
        counts["epochs"] += 1
        s = satellites(eph, t, obs.sat, obs.values, rows, glonass)
        fix = solve_epoch(s, t, klob, last) if len(s.sat) else None
        if fix is None and last is not None:
            fix = solve_epoch(s, t, klob, None) if len(s.sat) else None     # a bad start: from the centre
        if fix is None:
            counts["no_fix"] += 1
            continue
        velocity(s, fix)
        fixes.append(fix)
        last = fix.ecef_m
        counts["solved"] += 1
        counts["satellites_used"] += len(fix.used)
        counts["satellites_excluded"] += len(fix.excluded)
    return fixes, counts
