"""Preprocessing that prepares the engine's inputs: the standstill detector, the automatic
initial alignment. It reads no files and computes no navigation solution."""

from __future__ import annotations

import math

import numpy as np

from . import _core
from .errors import InputError
from .types import GnssPositions, ImuIncrements, NavState
from .units import DEG


def _moving(x: np.ndarray, w: int) -> tuple[np.ndarray, np.ndarray]:
    """Centred moving mean and std over ``w`` samples (cumulative sums; edges shrink)."""
    n = len(x)
    c1 = np.concatenate(([0.0], np.cumsum(x)))
    c2 = np.concatenate(([0.0], np.cumsum(x * x)))
    lo = np.clip(np.arange(n) - w // 2, 0, n)
    hi = np.clip(np.arange(n) + (w - w // 2), 0, n)
    cnt = hi - lo
    mean = (c1[hi] - c1[lo]) / cnt
    var = np.maximum((c2[hi] - c2[lo]) / cnt - mean * mean, 0.0)
    return mean, np.sqrt(var)


def gnss_speed(gnss: GnssPositions) -> tuple[np.ndarray, np.ndarray]:
    """Horizontal speed and course (rad) from central differences of the fixes, with the
    velocity column when the file has one."""
    if gnss.v_n is not None:
        v = gnss.v_n
        return np.hypot(v[:, 0], v[:, 1]), np.arctan2(v[:, 1], v[:, 0])
    if len(gnss) < 2:
        return np.zeros(len(gnss)), np.zeros(len(gnss))
    rm, rn = _core.radii(np.ascontiguousarray(gnss.lat_rad))
    t = gnss.time_s
    vn = np.gradient(gnss.lat_rad, t) * (rm + gnss.height_m)
    ve = np.gradient(np.unwrap(gnss.lon_rad), t) * (rn + gnss.height_m) * np.cos(gnss.lat_rad)
    # a difference across an outage is no speed
    gap = np.diff(t) > 1.5 * np.median(np.diff(t))
    bad = np.zeros(len(t), dtype=bool)
    bad[1:] |= gap
    bad[:-1] |= gap
    speed = np.where(bad, np.nan, np.hypot(vn, ve))
    return speed, np.arctan2(ve, vn)


def detect_stationary(imu: ImuIncrements, gnss: GnssPositions | None, window_s: float, accel_std_max: float,
                      gyro_max_rad_s: float, gnss_speed_max: float, delay_s: float = 1.0) -> np.ndarray:
    """True where the vehicle stands still: over every centred window around the sample no
    specific-force axis varies by more than ``accel_std_max`` and the mean angular rate is small; where GNSS
    fixes exist nearby (within one fix interval), their speed must be small too. The first
    ``delay_s`` of each standstill are left out: the end of a smooth stop is quiet before the
    wheels stop, and a zero-velocity update there pins a wrong velocity with a tiny std."""
    dt = imu.dt_s
    w = max(2, int(round(window_s / np.median(dt))))
    # the std of each specific-force axis, not of its magnitude: a steady braking changes the
    # direction of f far more than its size (|f| grows only by a^2 / 2g)
    f = imu.dv_b / dt[:, None]
    f_std = np.max([_moving(f[:, k], w)[1] for k in range(3)], axis=0)
    rate = np.stack([_moving(imu.dtheta_b[:, k] / dt, w)[0] for k in range(3)], -1)
    quiet = (f_std < accel_std_max) & (np.linalg.norm(rate, axis=1) < gyro_max_rad_s)
    # a sample is still only if every window containing it is quiet: this erosion keeps the
    # ZUPT off the last and first moments of motion, when a smooth stop looks quiet already
    still = _moving(quiet.astype(float), w)[0] > 1 - 0.5 / w
    if gnss is not None and len(gnss) > 1:
        speed, _c = gnss_speed(gnss)
        i = np.clip(np.searchsorted(gnss.time_s, imu.time_s), 1, len(gnss) - 1)
        near_t = np.where(np.abs(gnss.time_s[i] - imu.time_s) < np.abs(gnss.time_s[i - 1] - imu.time_s), i, i - 1)
        close = np.abs(gnss.time_s[near_t] - imu.time_s) <= 1.5 * np.median(np.diff(gnss.time_s))
        s = speed[near_t]
        still &= ~(close & ~(s < np.maximum(gnss_speed_max, _still_speed_noise(gnss)[near_t])))
    return drop_run_starts(still, imu.time_s, delay_s)


def _still_speed_noise(gnss: GnssPositions) -> np.ndarray:
    """Per fix, the horizontal speed that a vehicle at rest exceeds with probability 1e-3 by
    GNSS noise alone (Rayleigh): a 0.5 m fix noise makes 1.3 m/s of central-difference speed,
    and a fixed threshold below that would veto every standstill."""
    if gnss.v_n is not None and gnss.v_std_ned is not None:
        sv = np.hypot(gnss.v_std_ned[:, 0], gnss.v_std_ned[:, 1]) / np.sqrt(2)
    else:
        dt = float(np.median(np.diff(gnss.time_s)))
        sv = np.hypot(gnss.std_ned_m[:, 0], gnss.std_ned_m[:, 1]) / np.sqrt(2) / (np.sqrt(2) * dt)
    return sv * np.sqrt(-2 * np.log(1e-3))


def runs_of(mask: np.ndarray) -> list[tuple[int, int]]:
    """The runs of True in ``mask`` as (start, end) sample indices, end exclusive."""
    d = np.diff(np.r_[0, np.asarray(mask).astype(np.int8), 0])
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))


def drop_run_starts(mask: np.ndarray, t: np.ndarray, delay_s: float) -> np.ndarray:
    """``mask`` without the first ``delay_s`` of each run of True."""
    if delay_s <= 0 or not mask.any():
        return mask
    out = mask.copy()
    for a, b in runs_of(mask):
        out[a:min(b, int(np.searchsorted(t, t[a] + delay_s)))] = False
    return out


def auto_align(imu: ImuIncrements, gnss: GnssPositions, stationary: np.ndarray, speed_min: float,
               lever_b: np.ndarray, mounting_yaw_rad: float) -> tuple[NavState, np.ndarray]:
    """Initial state from the data: roll and pitch from the mean specific force of the first
    standstill (levelling), heading from the GNSS course at the first fix faster than
    ``speed_min`` (a MEMS gyro cannot find north), position and velocity from GNSS there.

    Returns the state at the IMU record nearest that fix and the attitude std (rad) it
    justifies.
    """
    speed, course = gnss_speed(gnss)
    fast = np.flatnonzero(speed > speed_min)
    if not len(fast):
        raise InputError(f"automatic initialisation: GNSS speed never exceeds {speed_min:g} m/s, so the heading "
                         "cannot be found; give init.mode = \"config\" with the attitude", source=gnss.source)
    g = int(fast[0])
    k = int(np.argmin(np.abs(imu.time_s - gnss.time_s[g])))
    # levelling on the first standstill of at least one second before the start
    still = np.flatnonzero(stationary[:k])
    if len(still) >= 1.0 / np.median(imu.dt_s):
        first = still[: np.argmax(np.diff(np.r_[still, still[-1] + 2]) > 1) + 1]
        f = imu.dv_b[first].sum(axis=0) / imu.dt_s[first].sum()
        roll, pitch = math.atan2(-f[1], -f[2]), math.atan2(f[0], math.hypot(f[1], f[2]))
        att_std = np.array([0.5, 0.5, 0.0]) * DEG
    else:
        roll, pitch = 0.0, 0.0
        att_std = np.array([3.0, 3.0, 0.0]) * DEG
    yaw = course[g] - mounting_yaw_rad
    # the course is noisy in proportion to GNSS noise over speed
    sig_h = float(np.hypot(*gnss.std_ned_m[g, :2]))
    att_std[2] = max(1.0 * DEG, math.atan2(2.0 * sig_h, speed[g]))
    c_bn = _core.dcm_from_euler(np.array([[roll, pitch, yaw]])).reshape(3, 3)
    l_n = c_bn @ lever_b
    rm, rn = (float(x[0]) for x in _core.radii(np.array([gnss.lat_rad[g]])))
    lat = gnss.lat_rad[g] - l_n[0] / (rm + gnss.height_m[g])
    lon = gnss.lon_rad[g] - l_n[1] / ((rn + gnss.height_m[g]) * math.cos(lat))
    h = gnss.height_m[g] + l_n[2]
    v = np.array([speed[g] * math.cos(course[g]), speed[g] * math.sin(course[g]), 0.0])
    if gnss.v_n is not None:
        v = gnss.v_n[g].copy()
    yaw = (yaw + math.pi) % (2 * math.pi) - math.pi
    return NavState(float(imu.time_s[k]), float(lat), float(lon), float(h), v, np.array([roll, pitch, yaw]),
                    source="automatic initialisation"), att_std


# --- the 2004 study's signal processing: bias removal, low-pass filters, wavelet denoising ---

def remove_bias(x: np.ndarray, window: slice | None = None) -> np.ndarray:
    """``x`` minus its mean over ``window`` (samples; default the whole record, as the 2004
    study did: for a rest-to-rest run the true mean acceleration is zero). Works on columns."""
    x = np.asarray(x, dtype=float)
    w = x[window] if window is not None else x
    if len(w) == 0:
        raise InputError("the bias window holds no samples")
    return x - w.mean(axis=0)


def lowpass_butter(x: np.ndarray, fs_hz: float, cutoff_hz: float, order: int = 4, zero_phase: bool = True) -> np.ndarray:
    """Butterworth low-pass (scipy.signal, second-order sections), zero-phase (forward and
    backward, doubling the order's attenuation) or causal. Works on columns."""
    from scipy.signal import butter, sosfilt, sosfiltfilt
    if not 0 < cutoff_hz < fs_hz / 2:
        raise InputError(f"cutoff {cutoff_hz:g} Hz must lie between 0 and the Nyquist frequency {fs_hz / 2:g} Hz")
    sos = butter(order, cutoff_hz, fs=fs_hz, output="sos")
    xt = np.ascontiguousarray(np.asarray(x, dtype=float).T)   # filter along contiguous rows: 5x faster
    y = sosfiltfilt(sos, xt, axis=-1) if zero_phase else sosfilt(sos, xt, axis=-1)
    return y.T


def fir_taps(fs_hz: float, cutoff_hz: float, transition_hz: float | None = None, numtaps: int = 101,
             pass_ripple_db: float | None = None, stop_atten_db: float = 80.0) -> np.ndarray:
    """Equiripple (Parks-McClellan) low-pass taps, as Matlab's FDATool designs by default: pass
    band up to ``cutoff_hz``, stop band from ``cutoff_hz + transition_hz``. With
    ``pass_ripple_db`` (FDATool's Apass, peak to peak) and ``stop_atten_db`` (Astop) the bands
    are weighted by their allowed deviations, so the gain anywhere in the pass band, DC
    included, may sit anywhere within that ripple; otherwise both bands weigh alike."""
    from scipy.signal import remez
    tr = transition_hz if transition_hz is not None else 0.5 * cutoff_hz
    if not (0 < cutoff_hz and cutoff_hz + tr < fs_hz / 2):
        raise InputError(f"pass band {cutoff_hz:g} Hz and transition {tr:g} Hz must fit below {fs_hz / 2:g} Hz")
    weight = None
    if pass_ripple_db is not None:
        g = 10 ** (pass_ripple_db / 20)
        weight = [1.0 / ((g - 1) / (g + 1)), 1.0 / 10 ** (-stop_atten_db / 20)]
    return remez(numtaps, [0, cutoff_hz, cutoff_hz + tr, fs_hz / 2], [1, 0], weight=weight, fs=fs_hz)


def lowpass_fir(x: np.ndarray, fs_hz: float, cutoff_hz: float, transition_hz: float | None = None,
                numtaps: int = 101, zero_phase: bool = True, pass_ripple_db: float | None = None,
                stop_atten_db: float = 80.0) -> np.ndarray:
    """The :func:`fir_taps` low-pass applied to columns. Zero-phase (forwards and backwards:
    the gain is squared), or causal with its delay of (numtaps - 1) / 2 samples."""
    from scipy.signal import filtfilt, lfilter
    taps = fir_taps(fs_hz, cutoff_hz, transition_hz, numtaps, pass_ripple_db, stop_atten_db)
    xt = np.ascontiguousarray(np.asarray(x, dtype=float).T)
    y = filtfilt(taps, [1.0], xt, axis=-1) if zero_phase else lfilter(taps, [1.0], xt, axis=-1)
    return y.T


def wavelet_denoise(x: np.ndarray, wavelet: str = "db4", level: int | None = 5, threshold="universal",
                    mode: str = "soft") -> np.ndarray:
    """Wavelet shrinkage (PyWavelets): decompose, threshold the detail coefficients, rebuild.
    ``threshold``: "universal" (sigma sqrt(2 ln n), Donoho and Johnstone), "sure" (Stein's
    unbiased risk estimate per level) or a number; sigma from the median absolute deviation of
    the finest details; ``level`` 5 by default (the deepest the signal allows when None).
    ``mode``: "soft" or "hard". Works on columns."""
    import pywt
    x = np.asarray(x, dtype=float)
    if x.ndim == 2:
        return np.column_stack([wavelet_denoise(x[:, k], wavelet, level, threshold, mode) for k in range(x.shape[1])])
    if mode not in ("soft", "hard"):
        raise InputError(f"threshold mode {mode!r} is neither 'soft' nor 'hard'")
    w = pywt.Wavelet(wavelet)
    top = pywt.dwt_max_level(len(x), w.dec_len)
    lev = top if level is None else min(level, top)
    coeffs = pywt.wavedec(x, w, level=lev)
    sigma = np.median(np.abs(coeffs[-1])) / 0.6745
    out = [coeffs[0]]
    for d in coeffs[1:]:
        if threshold == "universal":
            thr = sigma * np.sqrt(2 * np.log(len(x)))
        elif threshold == "sure":
            thr = _sure_threshold(d, sigma)
        elif isinstance(threshold, (int, float)):
            thr = float(threshold)
        else:
            raise InputError(f"threshold {threshold!r}: 'universal', 'sure' or a number")
        out.append(pywt.threshold(d, thr, mode=mode))
    return pywt.waverec(out, w)[: len(x)]


def _sure_threshold(d: np.ndarray, sigma: float) -> float:
    """The threshold minimising Stein's unbiased risk for soft thresholding (SureShrink)."""
    if sigma == 0 or len(d) == 0:
        return 0.0
    y = np.sort(np.abs(d / sigma)) ** 2
    n = len(y)
    risk = (n - 2 * np.arange(1, n + 1) + np.cumsum(y) + np.arange(n - 1, -1, -1) * y) / n
    return float(np.sqrt(y[int(np.argmin(risk))]) * sigma)
