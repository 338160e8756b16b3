"""Signal processing of the 2004 study's kind: bias removal, low-pass filters (Butterworth and
equiripple FIR) and wavelet denoising. It reads no files and computes no navigation."""

from __future__ import annotations

import numpy as np

from landnav.errors import InputError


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


LOWPASS_CUTOFF_HZ = 5.0  # the study's cutoff survives only in a lost figure: ours, stated


def denoisers(rate_hz: float) -> dict:
    """The study's denoisers by name (``processing.thesis_denoiser``): functions of an (n, k)
    array of samples at ``rate_hz``, or None."""
    return {"none": None,
            "lowpass": lambda a: lowpass_butter(a, rate_hz, LOWPASS_CUTOFF_HZ),
            "wavelet": wavelet_denoise}
