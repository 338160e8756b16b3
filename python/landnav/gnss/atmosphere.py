"""The signal's delays through the atmosphere, from broadcast and standard models: the
ionosphere by the Klobuchar model with the broadcast parameters (IS-GPS-200 20.3.3.5.2.5), the
troposphere by Saastamoinen's model with a standard atmosphere (RTKLIB's choice: 1013.25 hPa and
15 C at sea level, 70 % humidity). Delays in metres on GPS L1 (1575.42 MHz); a signal on
frequency f carries the ionosphere's times (1575.42 MHz / f)^2.
"""

from __future__ import annotations

import numpy as np

from landnav.ephemeris import Klobuchar
from landnav.gnss.geometry import C_M_S

L1_HZ = 1575.42e6


def klobuchar_m(k: Klobuchar, lat_rad: float | np.ndarray, lon_rad: float | np.ndarray, az_rad: np.ndarray,
                el_rad: np.ndarray, gps_tow_s: float | np.ndarray) -> np.ndarray:
    """The L1 ionosphere delay (m) towards each azimuth and elevation from the receiver at
    ``lat_rad``, ``lon_rad`` at GPS time of week ``gps_tow_s`` (semicircles inside, as the ICD);
    arrays of receivers and times too, one per satellite."""
    az, el = np.asarray(az_rad, dtype=float), np.asarray(el_rad, dtype=float)
    e_sc = el / np.pi
    psi = 0.0137 / (e_sc + 0.11) - 0.022                          # Earth angle to the pierce point
    phi = np.clip(lat_rad / np.pi + psi * np.cos(az), -0.416, 0.416)
    lam = lon_rad / np.pi + psi * np.sin(az) / np.cos(phi * np.pi)
    phi_m = phi + 0.064 * np.cos((lam - 1.617) * np.pi)             # geomagnetic latitude
    t = np.remainder(43200.0 * lam + gps_tow_s, 86400.0)            # local time at the pierce point
    f = 1.0 + 16.0 * (0.53 - e_sc) ** 3                             # obliquity
    powers = np.stack([np.ones_like(phi_m), phi_m, phi_m ** 2, phi_m ** 3])
    amp = np.maximum(np.tensordot(np.asarray(k.alpha), powers, 1), 0.0)
    per = np.maximum(np.tensordot(np.asarray(k.beta), powers, 1), 72000.0)
    x = 2.0 * np.pi * (t - 50400.0) / per
    day = np.where(np.abs(x) < 1.57, amp * (1.0 - x ** 2 / 2.0 + x ** 4 / 24.0), 0.0)
    out: np.ndarray = C_M_S * f * (5e-9 + day)
    return out


def saastamoinen_m(lat_rad: float | np.ndarray, h_m: float | np.ndarray, el_rad: np.ndarray,
                   humidity: float = 0.7) -> np.ndarray:
    """The troposphere's slant delay (m) at each elevation from a receiver at ``lat_rad`` and
    ellipsoidal height ``h_m`` (taken as above sea level: the geoid's tens of metres are
    millimetres here), hydrostatic and wet parts with 1 / cos(z) for both; 0 below the horizon
    or outside -100 m..10 km, where the standard atmosphere does not hold."""
    el = np.asarray(el_rad, dtype=float)
    valid = (-100.0 <= np.asarray(h_m)) & (np.asarray(h_m) <= 1e4)      # arrays of receivers too
    if not np.any(valid):
        return np.zeros_like(el)
    h = np.maximum(h_m, 0.0)
    pres = 1013.25 * (1.0 - 2.2557e-5 * h) ** 5.2568
    temp = 15.0 - 6.5e-3 * h + 273.16
    e = 6.108 * humidity * np.exp((17.15 * temp - 4684.0) / (temp - 38.45))
    z = np.pi / 2.0 - el
    dry = 0.0022768 * pres / (1.0 - 0.00266 * np.cos(2.0 * lat_rad) - 0.00028 * h / 1e3)
    wet = 0.002277 * (1255.0 / temp + 0.05) * e
    out: np.ndarray = np.where((el > 0) & valid, (dry + wet) / np.cos(z), 0.0)
    return out
