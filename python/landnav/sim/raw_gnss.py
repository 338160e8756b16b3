"""Raw GNSS for a simulated drive: every satellite's code pseudorange, Doppler and C/N0 at the
antenna's true position, as a receiver would record them (``Observations``), with what made
each one (clock, atmosphere, multipath, noise, reflection) kept apart as truth.

The range is solved exactly (no first-order Sagnac term): the transmission time is iterated
until the distance from the satellite, at transmission and turned with the Earth through the
travel time, to the antenna at reception is c times the travel time; the range rate is that
range's central difference over 10 ms (the antenna moving with its velocity). On it:

- the receiver clock: a two-state random walk with a TCXO's Allan coefficients (Brown and
  Hwang 2012, table 9.2: h0 = 2e-19, h-2 = 2e-20), starting within 1 ms and 1e-7 s/s;
- the satellite clock and group delay, as broadcast (the solution removes them);
- the atmosphere: the Klobuchar model's delay times (1 + 0.5 xi) per satellite (the model takes
  out about half of the real delay) and Saastamoinen's times (1 + 0.05 xi) per drive;
- multipath on line-of-sight signals: a first-order Gauss-Markov error per satellite, 15 s
  correlation, std 0.2 m + 1.0 m exp(-elevation / 10 deg);
- noise by C/N0 (SIGMA-epsilon: sigma^2 = 1.61e4 m^2 Hz 10^(-C/N0 / 10)); C/N0 = 32 + 16 sin(el)
  dB-Hz on line of sight, 8 dB less reflected; Doppler noise 0.03 m/s at 45 dB-Hz, growing as
  the code's;
- with ``carrier``, the carrier phase (cycles) on the same path: the ionosphere advances it as much as it delays
  the code, its multipath is the code's a hundredth as large, its noise 2 mm at 45 dB-Hz
  (growing as the code's), and each track has its own whole number of cycles: a satellite
  taken up again (after a mask or a block), or switching between its direct and its reflected
  path, starts a new one with the loss-of-lock flag set (``lli`` bit 0). Its draws are its
  own (the code's and Doppler's are the same without it); off by default, so that the files
  written stay as they were;
- masking by scene (``Scene``): a street or a row between two walls of a height, a width apart
  along the vehicle's heading; a signal whose line of sight meets a wall is blocked, or, with
  the scene's probability per satellite and scene, received by reflection off the opposite wall
  (extra path: the width times cos(el) times |sin(azimuth - heading)|), as in a city's canyon;
  a tunnel's roof blocks all. Satellites below ``MASK_DEG`` are not tracked.

Everything random is drawn from the ``seed``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pymap3d

from landnav.ephemeris import Ephemerides, Klobuchar
from landnav.geometry import antenna_positions
from landnav.gnss import atmosphere, orbits
from landnav.gnss.geometry import C_M_S, OMEGA_E, azimuth_elevation
from landnav.gnss.spp import SIGMA_EPSILON_M2HZ, SIGNALS
from landnav.gpstime import WEEK_S
from landnav.observations import Observations
from landnav.types import Trajectory

MASK_DEG = 5.0
# GPS subframe 4 page 18 of 2020-11-21 (the phone log in tests/data/nex): a real parameter set
KLOBUCHAR = Klobuchar((1.1175870895385742e-08, -1.4901161193847656e-08, -5.960464477539063e-08, 1.1920928955078125e-07),
                      (98304.0, -114688.0, -196608.0, 720896.0))
H0, H_2 = 2e-19, 2e-20                 # TCXO Allan coefficients (s^2 / s, 1 / s)
MULTIPATH_TAU_S = 15.0
DOPPLER_NOISE_M_S = 0.03
PHASE_NOISE_M = 0.002
PHASE_MULTIPATH_SHARE = 0.01


@dataclass(frozen=True)
class Scene:
    """Between ``start_s`` and ``end_s`` (s from the drive's start): walls ``height_m`` high,
    ``width_m`` apart along the heading, or a ``roof`` (a tunnel), and the probability that a
    blocked satellite is received by reflection."""

    start_s: float
    end_s: float
    height_m: float
    width_m: float
    nlos_probability: float = 0.0
    roof: bool = False


def orchard(start_s: float, end_s: float) -> Scene:
    """An alley between rows of trees 5 m high, 3 m apart: satellites along the row or near
    overhead remain (how many depends on the row's direction: 2 to 8 of the three
    constellations' 24 on the simulated city drive)."""
    return Scene(start_s, end_s, 5.0, 3.0, 0.0)


def city_canyon(start_s: float, end_s: float) -> Scene:
    """A street 20 m wide between 30 m buildings; half the blocked satellites come in reflected."""
    return Scene(start_s, end_s, 30.0, 20.0, 0.5)


def tunnel(start_s: float, end_s: float) -> Scene:
    return Scene(start_s, end_s, 0.0, 0.0, 0.0, roof=True)


@dataclass(frozen=True)
class RawErrors:
    """Which errors to put on the measurements, and their sizes (see the module docstring):
    the share of the Klobuchar and Saastamoinen delays the models miss (1 sigma), multipath's
    std at the zenith and at the horizon, the receiver noise (on or off) and the clock (a random
    walk, or exactly zero)."""

    iono_miss: float = 0.5
    trop_miss: float = 0.05
    multipath_m: tuple[float, float] = (0.2, 1.0)
    noise: bool = True
    clock: bool = True


EXACT = RawErrors(0.0, 0.0, (0.0, 0.0), False, False)


@dataclass
class RawSimulation:
    """The observations and their truth: per epoch the antenna's ECEF position and velocity, the
    true GPS time, the receiver clock (m; the epoch's tag is the true time plus it over c) and drift
    (m/s); per row whether it was reflected and its pseudorange error
    beyond the clocks (m: atmosphere residual, multipath, noise, reflection)."""

    observations: Observations
    antenna_ecef_m: np.ndarray
    antenna_velocity_ecef_m_s: np.ndarray
    epoch_gps_s: np.ndarray
    clock_m: np.ndarray
    drift_m_s: np.ndarray
    reflected: np.ndarray
    error_m: np.ndarray
    info: dict = field(default_factory=dict)


def _range(eph: Ephemerides, t_rx: np.ndarray, rx: np.ndarray, shift_s: float = 0.0
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per row at reception ``t_rx + shift_s`` by an antenna at ``rx``: the range (m), the
    satellite at transmission turned into the ECEF frame of reception, and its clock (s); the
    travel time solved to 1e-12 s."""
    tau = np.full(len(t_rx), 0.075)
    for _ in range(12):
        p, clk = orbits.positions(eph, t_rx, shift_s - tau)
        ang = OMEGA_E * tau
        c, s = np.cos(ang), np.sin(ang)
        pr = np.column_stack([c * p[:, 0] + s * p[:, 1], -s * p[:, 0] + c * p[:, 1], p[:, 2]])
        r = np.linalg.norm(pr - rx, axis=1)
        done = np.max(np.abs(r / C_M_S - tau)) < 1e-12
        tau = r / C_M_S
        if done:
            break
    return r, pr, clk


RATE_STEP_S = 0.01      # the range rate by central differences of the exact range


def simulate_raw(truth: Trajectory, eph: Ephemerides, *, seed: int = 1, rate_hz: float = 1.0,
                 lever_b: tuple[float, float, float] = (0.0, 0.0, -1.0), scenes: list[Scene] | tuple[Scene, ...] = (),
                 systems: str = "GEC", klobuchar: Klobuchar = KLOBUCHAR, errors: RawErrors = RawErrors(),
                 carrier: bool = False) -> RawSimulation:
    """The raw observations of the drive ``truth`` (see the module docstring)."""
    rng = np.random.default_rng(seed)
    week = int(truth.week) if truth.week is not None else 0
    t_sow = np.arange(np.ceil(truth.time_s[0] * rate_hz) / rate_hz, truth.time_s[-1] + 1e-9, 1.0 / rate_hz)
    tr = truth.at(t_sow)
    lat, lon, h = antenna_positions(tr.lat_rad, tr.lon_rad, tr.height_m, tr.rpy_rad, np.asarray(lever_b, dtype=float))
    rx = _ecef(lat, lon, h)
    # the antenna's velocity (the IMU's plus the lever arm's turning): its positions differenced
    step = 0.005
    up, dn = truth.at(np.minimum(t_sow + step, truth.time_s[-1])), truth.at(np.maximum(t_sow - step, truth.time_s[0]))
    span = np.minimum(t_sow + step, truth.time_s[-1]) - np.maximum(t_sow - step, truth.time_s[0])
    lever = np.asarray(lever_b, dtype=float)
    v_ecef = (_ecef(*antenna_positions(up.lat_rad, up.lon_rad, up.height_m, up.rpy_rad, lever))
              - _ecef(*antenna_positions(dn.lat_rad, dn.lon_rad, dn.height_m, dn.rpy_rad, lever))) / span[:, None]
    t_gps = week * WEEK_S + t_sow
    n_ep = len(t_sow)
    dt = 1.0 / rate_hz
    # receiver clock: bias (m) and drift (m/s), a random walk each
    qb, qd = C_M_S ** 2 * H0 / 2, C_M_S ** 2 * 2 * np.pi ** 2 * H_2
    on = 1.0 if errors.clock else 0.0
    drift = on * (C_M_S * rng.uniform(-1e-7, 1e-7) + np.cumsum(rng.standard_normal(n_ep) * np.sqrt(qd * dt)))
    bias = on * (C_M_S * rng.uniform(-1e-3, 1e-3) + np.cumsum(drift * dt + rng.standard_normal(n_ep) * np.sqrt(qb * dt)))
    sats = sorted({str(s) for s in eph.sat if str(s)[0] in systems})
    iono_scale = {s: 1.0 + errors.iono_miss * rng.standard_normal() for s in sats}
    trop_scale = 1.0 + errors.trop_miss * rng.standard_normal()
    noise_on = 1.0 if errors.noise else 0.0
    mp_state = {s: 0.0 for s in sats}
    reflects = {(k, s): rng.uniform() < sc.nlos_probability for k, sc in enumerate(scenes) for s in sats}
    rel_t = t_sow - truth.time_s[0]
    rows: dict[str, list] = {k: [] for k in ("t", "sat", "pr", "dop", "cn0", "refl", "err", "cp", "lli")}
    # the carrier's own draws come from a stream of their own, so that the code and Doppler
    # draws are those of a seed without it
    rng_cp = np.random.default_rng([seed, 1])
    track: dict[str, tuple[int, bool, int]] = {}      # satellite: (last epoch, reflected, whole cycles)
    phi = np.exp(-dt / MULTIPATH_TAU_S)
    for i in range(n_ep):
        idx = [(s, orbits.usable(eph, s, t_gps[i])) for s in sats]
        idx = [(s, k) for s, k in idx if k is not None]
        if not idx:
            continue
        names = np.array([s for s, _ in idx])
        e = eph.select(np.array([k for _, k in idx]))
        t_rx = np.full(len(names), t_gps[i])
        rng_m, ps, clk = _range(e, t_rx, rx[i])
        r_up, _p, c_up = _range(e, t_rx, rx[i] + v_ecef[i] * RATE_STEP_S, RATE_STEP_S)
        r_dn, _p, c_dn = _range(e, t_rx, rx[i] - v_ecef[i] * RATE_STEP_S, -RATE_STEP_S)
        los = (ps - rx[i]) / rng_m[:, None]
        az, el = azimuth_elevation(lat[i], lon[i], los)
        seen = el > np.radians(MASK_DEG)
        extra = np.zeros(len(names))
        refl = np.zeros(len(names), dtype=bool)
        yaw = tr.rpy_rad[i, 2]
        for k, sc in enumerate(scenes):
            if not sc.start_s <= rel_t[i] < sc.end_s:
                continue
            cross = np.abs(np.sin(az - yaw))
            # the wall on the satellite's side is width/2 away along the line of sight's horizontal
            blocked = np.ones(len(names), dtype=bool) if sc.roof else (
                np.tan(el) * (sc.width_m / 2) < sc.height_m * np.maximum(cross, 1e-9))
            come = blocked & np.array([reflects[(k, str(s))] for s in names])
            refl |= come & seen
            extra = np.where(come, sc.width_m * np.cos(el) * cross, extra)
            seen &= ~blocked | come
        if not seen.any():
            continue
        cn0 = 32.0 + 16.0 * np.sin(el) - 8.0 * refl
        sigma = np.sqrt(SIGMA_EPSILON_M2HZ * 10.0 ** (-cn0 / 10.0))
        freq = np.array([SIGNALS[s[0]][3] for s in names])
        # the models' delays (what a solution removes) and the true ones: the models miss a share
        iono = atmosphere.klobuchar_m(klobuchar, lat[i], lon[i], az, el, t_gps[i] % WEEK_S) * (1575.42e6 / freq) ** 2
        trop = atmosphere.saastamoinen_m(lat[i], h[i], el)
        missed = iono * (np.array([iono_scale[str(s)] for s in names]) - 1.0) + trop * (trop_scale - 1.0)
        sig_mp = errors.multipath_m[0] + errors.multipath_m[1] * np.exp(-np.degrees(el) / 10.0)
        mp = np.empty(len(names))
        for j, s in enumerate(names):
            m = phi * mp_state[str(s)] + np.sqrt(1 - phi ** 2) * sig_mp[j] * rng.standard_normal()
            mp_state[str(s)] = m
            mp[j] = 0.0 if refl[j] else m
        err = missed + mp + extra + noise_on * sigma * rng.standard_normal(len(names))
        pr = rng_m + bias[i] - C_M_S * (clk - e.tgd_s) + iono + trop + err
        rate = (r_up - r_dn - C_M_S * (c_up - c_dn)) / (2 * RATE_STEP_S) + drift[i]
        rate += noise_on * DOPPLER_NOISE_M_S * sigma / np.sqrt(SIGMA_EPSILON_M2HZ * 10.0 ** (-4.5)) * rng.standard_normal(len(names))
        dop = -rate * freq / C_M_S
        phase_err = -iono * (np.array([iono_scale[str(s)] for s in names]) - 1.0) + trop * (trop_scale - 1.0) \
            + PHASE_MULTIPATH_SHARE * mp + extra \
            + noise_on * PHASE_NOISE_M * sigma / np.sqrt(SIGMA_EPSILON_M2HZ * 10.0 ** (-4.5)) \
            * rng_cp.standard_normal(len(names))
        carrier_m = rng_m + bias[i] - C_M_S * clk - iono + trop + phase_err
        for j in np.flatnonzero(seen):
            s_j = str(names[j])
            last = track.get(s_j)
            slip = last is None or last[0] != i - 1 or last[1] != bool(refl[j])
            cycles = int(rng_cp.integers(-2 ** 20, 2 ** 20)) if slip else last[2]      # type: ignore[index]
            track[s_j] = (i, bool(refl[j]), cycles)
            rows["cp"].append(carrier_m[j] * freq[j] / C_M_S + cycles)
            rows["lli"].append(1 if slip else 0)
            rows["t"].append(t_gps[i] + bias[i] / C_M_S)      # the receiver's clock stamps the epoch
            rows["sat"].append(str(names[j]))
            rows["pr"].append(pr[j])
            rows["dop"].append(dop[j])
            rows["cn0"].append(cn0[j])
            rows["refl"].append(bool(refl[j]))
            rows["err"].append(err[j])
    sat = np.array(rows["sat"], dtype=str)
    m = len(sat)
    values: dict[str, np.ndarray] = {}
    lli: dict[str, np.ndarray] = {}
    for sysl, (code, dcode, scode, _f) in SIGNALS.items():
        mine = np.char.startswith(sat, sysl) if m else np.zeros(0, dtype=bool)
        if not mine.any():
            continue
        for c, col in ((code, "pr"), (dcode, "dop"), (scode, "cn0")) + ((("L" + code[1:], "cp"),) if carrier else ()):
            a = values.setdefault(c, np.full(m, np.nan))
            a[mine] = np.asarray(rows[col])[mine]
        if carrier:
            flags = lli.setdefault("L" + code[1:], np.zeros(m, dtype=np.int8))
            flags[mine] = np.asarray(rows["lli"], dtype=np.int8)[mine]
    obs = Observations(np.asarray(rows["t"], dtype=float), sat, values, lli, np.zeros(m, dtype=np.int8),
                       "simulated raw GNSS")
    return RawSimulation(obs, rx, v_ecef, t_gps, bias, drift, np.asarray(rows["refl"], dtype=bool), np.asarray(rows["err"]),
                         {"seed": seed, "rate_hz": rate_hz, "systems": systems, "scenes": [sc.__dict__ for sc in scenes]})


def _ecef(lat: np.ndarray, lon: np.ndarray, h: np.ndarray) -> np.ndarray:
    x, y, z = pymap3d.geodetic2ecef(lat, lon, h, deg=False)
    return np.column_stack([x, y, z])


SCENE_KINDS = {"orchard": orchard, "city": city_canyon, "tunnel": tunnel}


def scenes_from(text: list[str] | None) -> list[Scene]:
    """``KIND:START:END`` items (orchard, city, tunnel; s from the drive's start)."""
    out = []
    for item in text or []:
        parts = item.split(":")
        if len(parts) != 3 or parts[0] not in SCENE_KINDS:
            raise ValueError(f"--scene {item!r}: expected KIND:START:END with KIND one of {', '.join(SCENE_KINDS)}")
        try:
            a, b = float(parts[1]), float(parts[2])
        except ValueError:
            raise ValueError(f"--scene {item!r}: START and END are seconds") from None
        if not b > a:
            raise ValueError(f"--scene {item!r}: END must be after START")
        out.append(SCENE_KINDS[parts[0]](a, b))
    return out


def satellites_seen(raw: RawSimulation) -> np.ndarray:
    """Per epoch of ``raw.epoch_gps_s``: how many satellites were received."""
    tags = raw.epoch_gps_s + raw.clock_m / C_M_S
    counts: np.ndarray = np.searchsorted(raw.observations.time_s, tags + 1e-3) - np.searchsorted(
        raw.observations.time_s, tags - 1e-3)
    return counts
