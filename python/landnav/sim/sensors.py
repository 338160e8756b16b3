"""IMU error models and grade presets.

The measured increment over an interval of length ``dt`` is

    dtheta = (I + S_g + M_g) dtheta_true + (b_g + b_g,GM(t)) dt + n_g
    dv     = (I + S_a + M_a) dv_true     + (b_a + b_a,GM(t)) dt + n_a

with ``S`` diagonal scale-factor errors, ``M`` off-diagonal axis misalignment (small angles),
``b`` a constant (turn-on) bias, ``b_GM`` a first-order Gauss-Markov bias instability with std
``sigma`` and correlation time ``tau``, and ``n`` white noise of std ``ARW sqrt(dt)`` (angle
random walk) or ``VRW sqrt(dt)`` (velocity random walk). Then the range: a mean rate beyond it
is clipped (saturation, counted), and quantization to the increment's least significant bit,
carrying the remainder so that no angle or velocity is lost over time.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy.signal import lfilter

from landnav.characterize.noise import gm_avar
from landnav.units import DEG, DEG_PER_H, DEG_PER_SQRT_H, G0_M_S2, M_S_PER_SQRT_H, MG, PPM


@dataclass(frozen=True)
class Grade:
    """Error parameters of one IMU grade, in datasheet units (1-sigma unless noted)."""

    name: str
    source: str
    gyro_bias_dph: float = 0.0            # constant (turn-on) bias, deg/h
    gyro_instability_dph: float = 0.0     # Gauss-Markov bias std, deg/h
    gyro_corr_time_s: float = 3600.0
    arw_dpsh: float = 0.0                 # deg/sqrt(h)
    gyro_scale_ppm: float = 0.0
    gyro_misalign_deg: float = 0.0
    gyro_range_dps: float = math.inf      # deg/s
    gyro_lsb_rad: float = 0.0             # increment quantum, rad
    gyro_rrw_dphsh: float = 0.0           # rate random walk, deg/h/sqrt(h)
    gyro_flicker_dph: float = 0.0         # flicker bias instability B (Allan floor 0.664 B), deg/h
    accel_bias_mg: float = 0.0
    accel_instability_mg: float = 0.0
    accel_corr_time_s: float = 3600.0
    vrw_mpsph: float = 0.0                # m/s/sqrt(h)
    accel_scale_ppm: float = 0.0
    accel_misalign_deg: float = 0.0
    accel_range_g: float = math.inf
    accel_lsb_m_s: float = 0.0            # increment quantum, m/s
    accel_rrw_mgsh: float = 0.0           # acceleration random walk, mg/sqrt(h)
    accel_flicker_mg: float = 0.0         # flicker bias instability B, mg
    flicker_band_s: tuple = (10.0, 3000.0)  # cluster times over which the flicker floor is flat

    def as_dict(self) -> dict:
        return {k: (None if isinstance(v, float) and math.isinf(v) else v) for k, v in asdict(self).items()}


GRADES = {
    "perfect": Grade("perfect", "error-free sensors"),
    # Crossbow RGA300CA datasheet (Table 2 of the 2004 study): yaw rate range 100 deg/s, bias
    # < 0.1 deg/s, scale factor < 1 %, ARW < 2.25 deg/sqrt(h); accelerometers range 2 g, bias
    # < 30 mg, VRW < 0.15 m/s/sqrt(h). The maxima are taken as 1-sigma (conservative). The
    # datasheet states no bias instability or misalignment. All three gyro axes get the yaw
    # gyro's figures (the unit's reduced sensor set is modelled in thesis mode).
    "rga300ca": Grade("rga300ca", "Crossbow RGA300CA datasheet (2004 study, Table 2)",
                      gyro_bias_dph=0.1 * 3600, arw_dpsh=2.25, gyro_scale_ppm=1e4, gyro_range_dps=100.0,
                      accel_bias_mg=30.0, vrw_mpsph=0.15, accel_range_g=2.0),
    # The same unit as the study's static test saw it: its Table 3 drift (0.011 m after 10 s,
    # about t^2 growth to 1.1 m at 100 s) is 3x below what the datasheet's maximum VRW gives at
    # 10 s and grows faster than white noise can. A VRW of 0.04 m/s/sqrt(h) (inside the
    # datasheet's < 0.15) and an acceleration random walk of 1 mg/sqrt(h) (warm-up and
    # temperature drift; the datasheet states none) reproduce it to within 0.8-1.9x (8 seeds).
    # Chosen to match Table 3: a fitted unit, not an independent prediction.
    "rga300ca-typical": Grade("rga300ca-typical", "RGA300CA, noise fitted to the 2004 study's Table 3",
                              gyro_bias_dph=0.1 * 3600, arw_dpsh=2.25, gyro_scale_ppm=1e4, gyro_range_dps=100.0,
                              accel_bias_mg=30.0, vrw_mpsph=0.04, accel_rrw_mgsh=1.0, accel_range_g=2.0),
    # ADIS16465-2 datasheet: range +-500 deg/s, 2 deg/h in-run bias stability, 0.15 deg/sqrt(h)
    # ARW, +-0.05 deg axis-to-axis misalignment, accelerometers +-8 g with 3.6 ug in-run bias
    # stability. Turn-on bias residuals (20 deg/h, 1 mg), scale factor (500 ppm) and VRW
    # (0.03 m/s/sqrt(h)) are typical of the class, not datasheet figures.
    "mems-automotive": Grade("mems-automotive", "ADIS16465-2 datasheet; residuals typical of the class",
                             gyro_bias_dph=20.0, gyro_instability_dph=2.0, arw_dpsh=0.15,
                             gyro_scale_ppm=500.0, gyro_misalign_deg=0.05, gyro_range_dps=500.0,
                             accel_bias_mg=1.0, accel_instability_mg=0.0036, vrw_mpsph=0.03,
                             accel_scale_ppm=500.0, accel_misalign_deg=0.05, accel_range_g=8.0),
    # Tactical grade, within the ranges of Groves (2013), sec. 4.4 (gyro bias 1-10 deg/h,
    # ARW 0.05-0.5 deg/sqrt(h); accelerometer bias 0.1-1 mg), e.g. a Honeywell HG1700 class unit.
    "tactical": Grade("tactical", "Groves 2013, sec. 4.4, tactical grade (HG1700 class)",
                      gyro_bias_dph=1.0, gyro_instability_dph=0.5, arw_dpsh=0.05, gyro_scale_ppm=100.0,
                      gyro_misalign_deg=0.01, gyro_range_dps=1000.0,
                      accel_bias_mg=0.3, accel_instability_mg=0.05, vrw_mpsph=0.03,
                      accel_scale_ppm=100.0, accel_misalign_deg=0.01, accel_range_g=20.0),
    # Navigation grade (Groves 2013, sec. 4.4: gyro bias about 0.01 deg/h, accelerometer bias
    # 0.03-0.1 mg), e.g. a ring-laser-gyro INS.
    "navigation": Grade("navigation", "Groves 2013, sec. 4.4, navigation grade (RLG INS class)",
                        gyro_bias_dph=0.01, gyro_instability_dph=0.005, arw_dpsh=0.002, gyro_scale_ppm=5.0,
                        gyro_misalign_deg=0.001, gyro_range_dps=400.0,
                        accel_bias_mg=0.03, accel_instability_mg=0.005, vrw_mpsph=0.002,
                        accel_scale_ppm=10.0, accel_misalign_deg=0.001, accel_range_g=20.0),
}


def grade(name: str) -> Grade:
    try:
        return GRADES[name]
    except KeyError:
        raise ValueError(f"unknown grade {name!r}; choose one of {', '.join(GRADES)}") from None


@dataclass
class SensorRealisation:
    """The errors drawn for one run (SI units): what a filter should recover."""

    gyro_bias_rad_s: np.ndarray       # (3,) constant part
    accel_bias_m_s2: np.ndarray
    gyro_scale: np.ndarray            # (3,) ratio
    accel_scale: np.ndarray
    gyro_misalign: np.ndarray         # (3, 3), zero diagonal
    accel_misalign: np.ndarray
    gyro_bias_gm_rad_s: np.ndarray    # (n, 3) Gauss-Markov and random-walk part at each record
    accel_bias_gm_m_s2: np.ndarray
    saturated_gyro: int = 0
    saturated_accel: int = 0

    def summary(self) -> dict:
        return {
            "gyro_bias_dph": (self.gyro_bias_rad_s / DEG_PER_H).tolist(),
            "accel_bias_mg": (self.accel_bias_m_s2 / MG).tolist(),
            "gyro_scale_ppm": (self.gyro_scale / PPM).tolist(),
            "accel_scale_ppm": (self.accel_scale / PPM).tolist(),
            "gyro_misalign_rad": self.gyro_misalign.tolist(),
            "accel_misalign_rad": self.accel_misalign.tolist(),
            "saturated_gyro_samples": self.saturated_gyro,
            "saturated_accel_samples": self.saturated_accel,
        }


def _gauss_markov(rng, n: int, dt: float, sigma: float, tau: float) -> np.ndarray:
    """First-order Gauss-Markov sequence, stationary from the first sample, shape (n, 3)."""
    if sigma == 0 or n == 0:
        return np.zeros((n, 3))
    phi = math.exp(-dt / tau)
    w = rng.standard_normal((n, 3)) * sigma * math.sqrt(1 - phi * phi)
    w[0] = rng.standard_normal(3) * sigma
    return lfilter([1.0], [1.0, -phi], w, axis=0)


def _random_walk(rng, n: int, dt: float, k: float) -> np.ndarray:
    """Bias random walk of root-PSD ``k`` (units/s/sqrt(s)), zero at the start, shape (n, 3)."""
    if k == 0 or n == 0:
        return np.zeros((n, 3))
    return np.cumsum(rng.standard_normal((n, 3)) * k * math.sqrt(dt), axis=0)


def _flicker_components(b: float, band: tuple[float, float]) -> tuple[np.ndarray, float]:
    """Correlation times and the common std of Gauss-Markov processes whose sum has a flat
    Allan deviation of 0.664 b across ``band`` (log-spaced, three per decade: a standard
    approximation of flicker noise)."""
    lo, hi = band
    tcs = np.logspace(math.log10(lo / 1.89), math.log10(hi / 1.89), int(3 * math.log10(hi / lo)) + 1)
    mid = math.sqrt(lo * hi)
    unit = float(sum(gm_avar(mid, 1.0, tc) for tc in tcs))
    return tcs, 0.664 * b / math.sqrt(unit)


def _flicker(rng, n: int, dt: float, b: float, band) -> np.ndarray:
    if b == 0 or n == 0:
        return np.zeros((n, 3))
    tcs, sigma = _flicker_components(b, band)
    return sum(_gauss_markov(rng, n, dt, sigma, tc) for tc in tcs)


def _misalignment(rng, sigma_rad: float) -> np.ndarray:
    m = rng.standard_normal((3, 3)) * sigma_rad
    np.fill_diagonal(m, 0.0)
    return m


def _quantize(x: np.ndarray, lsb: float) -> np.ndarray:
    """Quantize increments, carrying the remainder (the running sum is kept to one LSB)."""
    if lsb == 0:
        return x
    counts = np.round(np.cumsum(x, axis=0) / lsb)
    return np.diff(counts, axis=0, prepend=0.0) * lsb


def apply_errors(g: Grade, dtheta: np.ndarray, dv: np.ndarray, dt: np.ndarray,
                 rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, SensorRealisation]:
    """Corrupt true increments with the grade's errors; returns measured increments."""
    n = len(dt)
    dtn = float(np.median(dt)) if n else 0.0
    real = SensorRealisation(
        gyro_bias_rad_s=rng.standard_normal(3) * g.gyro_bias_dph * DEG_PER_H,
        accel_bias_m_s2=rng.standard_normal(3) * g.accel_bias_mg * MG,
        gyro_scale=rng.standard_normal(3) * g.gyro_scale_ppm * PPM,
        accel_scale=rng.standard_normal(3) * g.accel_scale_ppm * PPM,
        gyro_misalign=_misalignment(rng, g.gyro_misalign_deg * DEG),
        accel_misalign=_misalignment(rng, g.accel_misalign_deg * DEG),
        gyro_bias_gm_rad_s=_gauss_markov(rng, n, dtn, g.gyro_instability_dph * DEG_PER_H, g.gyro_corr_time_s)
        + _random_walk(rng, n, dtn, g.gyro_rrw_dphsh * DEG_PER_H / 60.0)
        + _flicker(rng, n, dtn, g.gyro_flicker_dph * DEG_PER_H, g.flicker_band_s),
        accel_bias_gm_m_s2=_gauss_markov(rng, n, dtn, g.accel_instability_mg * MG, g.accel_corr_time_s)
        + _random_walk(rng, n, dtn, g.accel_rrw_mgsh * MG / 60.0)
        + _flicker(rng, n, dtn, g.accel_flicker_mg * MG, g.flicker_band_s),
    )
    col = dt[:, None]
    out = []
    for true, scale, mis, bias, gm, white, rng_lim, lsb in (
        (dtheta, real.gyro_scale, real.gyro_misalign, real.gyro_bias_rad_s, real.gyro_bias_gm_rad_s,
         g.arw_dpsh * DEG_PER_SQRT_H, g.gyro_range_dps * DEG, g.gyro_lsb_rad),
        (dv, real.accel_scale, real.accel_misalign, real.accel_bias_m_s2, real.accel_bias_gm_m_s2,
         g.vrw_mpsph * M_S_PER_SQRT_H, g.accel_range_g * G0_M_S2, g.accel_lsb_m_s),
    ):
        m = np.eye(3) + np.diag(scale) + mis
        x = true @ m.T + (bias + gm) * col
        if white:
            x = x + rng.standard_normal(x.shape) * (white * np.sqrt(col))
        limit = rng_lim * col
        sat = np.abs(x) > limit
        x = np.clip(x, -limit, limit)
        out.append((_quantize(x, lsb), int(sat.any(axis=1).sum())))
    (dtheta_m, real.saturated_gyro), (dv_m, real.saturated_accel) = out
    return dtheta_m, dv_m, real
