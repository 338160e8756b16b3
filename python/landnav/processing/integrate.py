"""GNSS/INS processing: checks, standstill detection, initialisation, the Rust filter and
smoother, and the results as landnav types."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from landnav import _core
from landnav.config import Config
from landnav.checks import check_finite
from landnav.errors import InputError
from landnav.processing.alignment import align_course, align_track
from landnav.processing.standstill import detect_stationary
from landnav.processing.states import ROW, STATE, UPDATE_KINDS, chi2_gates
from landnav.processing.updates import Updates
from landnav.trajectory import Passes
from landnav.types import GnssPositions, ImuErrors, ImuIncrements, Inclinometer, NavState, Odometer, StateStd, Trajectory
from landnav.units import DEG, DEG_PER_H, DEG_PER_SQRT_H

if TYPE_CHECKING:          # gnss.tight imports the single-point solution (scipy): a loose run needs neither
    from landnav.gnss.tight import Satellites


AIDED_WITHIN_INTERVALS = 1.5    # an epoch is GNSS-aided within this many fix intervals of an accepted fix
FIX_SATELLITES = 4              # tightly coupled: an epoch whose accepted pseudoranges could make a fix


def _gnss_epochs(updates: Updates, accepted: bool) -> np.ndarray:
    """The times of the GNSS position updates (accepted ones only if ``accepted``), and
    tightly coupled the epochs with pseudoranges (with ``accepted``: of at least
    ``FIX_SATELLITES`` satellites accepted, a fix's worth: fewer hold the solution only in part)."""
    pos = updates.kind == "gnss_position"
    t = np.asarray(updates.time_s[pos & updates.accepted if accepted else pos], dtype=float)
    if (updates.kind == "pseudorange").any():
        times, used, _rejected = updates.pseudoranges_per_epoch()
        t = np.concatenate([t, times[used >= FIX_SATELLITES] if accepted else times])
    return np.unique(t)


def fix_interval_s(updates: Updates) -> float:
    """The receiver's fix interval: the median spacing of the GNSS position updates, accepted
    or not, or tightly coupled of the epochs with pseudoranges (1 s where there are fewer than
    two)."""
    t = _gnss_epochs(updates, accepted=False)
    return float(np.median(np.diff(t))) if len(t) > 1 else 1.0


def gnss_gaps(updates: Updates, start_s: float, end_s: float) -> list[tuple[float, float]]:
    """Spans with no accepted GNSS position within 1.5 fix intervals: between accepted fixes
    further apart than 3 intervals (1.5 either side), and before the first or after the last
    (the processed span ``start_s``..``end_s``). A withheld or rejected fix is no fix; tightly
    coupled, an epoch with fewer than four satellites accepted is none either."""
    t = _gnss_epochs(updates, accepted=True)
    if not len(t):
        return [(float(start_s), float(end_s))]
    reach = AIDED_WITHIN_INTERVALS * fix_interval_s(updates)
    out = []
    if t[0] - start_s > reach:
        out.append((float(start_s), float(t[0])))
    d = np.diff(t)
    out += [(float(t[i]), float(t[i + 1])) for i in np.flatnonzero(d > 2 * reach)]
    if end_s - t[-1] > reach:
        out.append((float(t[-1]), float(end_s)))
    return out


def kinds_at(t: np.ndarray, updates: Updates, aided_within_s: float | None = None,
             fallback: list | None = None) -> np.ndarray:
    """Per epoch at ``t``: "gnss" (an accepted fix within ``aided_within_s``, default 1.5 fix
    intervals), "constrained" (only vehicle constraints, odometer or inclinometer accepted
    there), "free", or "forward_fallback" inside a ``fallback`` span (smoothed epochs given
    the forward state)."""
    if aided_within_s is None:
        aided_within_s = AIDED_WITHIN_INTERVALS * fix_interval_s(updates)
    u = updates[updates.accepted]
    t = np.asarray(t, dtype=float)

    def near(times, within):
        times = np.sort(np.asarray(times, dtype=float))
        if not len(times):
            return np.zeros(len(t), dtype=bool)
        i = np.clip(np.searchsorted(times, t), 1, len(times) - 1) if len(times) > 1 else np.zeros(len(t), int)
        d = np.minimum(np.abs(times[i] - t), np.abs(times[np.maximum(i - 1, 0)] - t))
        return d <= within
    is_gnss = np.isin(u.kind, ["gnss_position", "gnss_velocity", "pseudorange", "doppler"])
    gnss = near(np.concatenate([u.time_s[u.kind == "gnss_velocity"], _gnss_epochs(updates, accepted=True)]),
                aided_within_s)
    # at this very epoch (times as files keep them); a satellite or two hold it in part
    cons = near(u.time_s[~is_gnss | ~np.isin(u.kind, ["gnss_position", "gnss_velocity"])], 1e-4)
    kind = np.where(gnss, "gnss", np.where(cons, "constrained", "free")).astype(object)
    for a, b in fallback or ():
        kind[(t >= a - 1e-9) & (t <= b + 1e-9)] = "forward_fallback"
    return kind.astype(str)


@dataclass
class Solution(Passes):
    """Both passes at the covariance epochs, with the run's updates and what it found."""

    updates: Updates
    initial: NavState
    stationary_fraction: float
    timing_s: dict
    gnss_outside: tuple[int, int] = (0, 0)      # fixes not used: at/before the start, after the end
    nominal: np.ndarray | None = None           # (m, 10): time and nav states at IMU/fix times (poses.py)
    alignment: dict = field(default_factory=dict)   # how the initial state was found
    meta: dict = field(default_factory=dict)   # what the run was given (landnav.processing.pipeline)
    smoothed_fallback: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))   # per epoch: given the forward state
    # tightly coupled only: the clock states per forward epoch (time, 5 states, 5 stds: the
    # engine's CLOCK_COLS) and the clock resets seen
    clock: np.ndarray | None = None
    clock_resets: int = 0
    bias_slots: tuple[int, int] = (0, 0)

    def kind_of_epochs(self, aided_within_s: float | None = None) -> np.ndarray:
        """Per forward epoch: "gnss" (an accepted fix within ``aided_within_s``, default 1.5
        fix intervals), "constrained" (only vehicle constraints or odometer accepted there) or
        "free" (free-inertial)."""
        return kinds_at(self.forward.time_s, self.updates, aided_within_s)

    def solution_kinds(self, kind: np.ndarray | None = None) -> dict:
        k = self.kind_of_epochs() if kind is None else kind
        return {name: float(np.mean(k == name)) for name in ("gnss", "constrained", "free")}

    def fallback_spans(self) -> list[tuple[float, float]]:
        """The smoothed epochs given the forward state, as spans of consecutive epochs."""
        from landnav.processing.standstill import runs_of
        t = self.forward.time_s
        return [(float(t[a]), float(t[b - 1])) for a, b in runs_of(self.smoothed_fallback)]

    def gaps(self, kind: np.ndarray | None = None) -> list[dict]:
        """The GNSS gaps (:func:`gnss_gaps`) with what bridged each: the share of its epochs
        that had a vehicle constraint or odometer (``kind``: the epochs' kinds, if known), and
        the distance the forward pass covered."""
        import pymap3d
        p = self.forward
        t = p.time_s
        kind = self.kind_of_epochs() if kind is None else kind
        out = []
        for a, b in gnss_gaps(self.updates, float(t[0]), float(t[-1])):
            m = (t > a) & (t < b)
            path = 0.0
            if m.sum() > 1:
                n, e, _ = pymap3d.geodetic2ned(p.lat_rad[m], p.lon_rad[m], p.height_m[m], p.lat_rad[m][0],
                                               p.lon_rad[m][0], p.height_m[m][0], deg=False)
                path = float(np.hypot(np.diff(n), np.diff(e)).sum())
            out.append({"start_s": a, "end_s": b, "length_s": b - a, "path_m": path,
                        "constrained_share": float(np.mean(kind[m] == "constrained")) if m.any() else 0.0})
        return out

    def summary(self) -> dict:
        u = self.updates
        per = {k: {"accepted": int(((u.kind == k) & u.accepted).sum()), "rejected": int(((u.kind == k) & ~u.accepted).sum())}
               for k in UPDATE_KINDS if (u.kind == k).any()}
        t = self.forward.time_s
        kind = self.kind_of_epochs()
        return {"start_s": float(t[0]), "end_s": float(t[-1]), "span_s": float(t[-1] - t[0]), "epochs": int(len(t)),
                "output_rate_hz": float((len(t) - 1) / max(t[-1] - t[0], 1e-9)), "updates": per,
                "solution_kinds": self.solution_kinds(kind),
                "gnss_gaps": self.gaps(kind),
                "smoothed_fallback": {"epochs": int(self.smoothed_fallback.sum()), "spans_s": self.fallback_spans()},
                "stationary_fraction": self.stationary_fraction, "engine_timing_s": self.timing_s,
                "gnss_fixes_outside_span": {"before_start": self.gnss_outside[0], "after_end": self.gnss_outside[1]},
                "initial_state": {"time_s": self.initial.time_s, "lat_deg": self.initial.lat_rad / DEG,
                                  "lon_deg": self.initial.lon_rad / DEG, "height_m": self.initial.height_m,
                                  "rpy_deg": (self.initial.rpy_rad / DEG).tolist(), "alignment": self.alignment},
                **({"satellites": self.satellite_summary()} if u.satellite is not None else {})}

    def satellite_summary(self) -> dict:
        """Tightly coupled: satellites accepted per epoch (their pseudoranges), per satellite,
        and the receiver clock's resets."""
        u = self.updates
        pr = u.kind == "pseudorange"
        epochs, n, _rejected = u.pseudoranges_per_epoch()
        return {"epochs_with_pseudoranges": int(len(epochs)),
                "used_per_epoch": {"median": float(np.median(n)) if len(n) else 0.0, "min": int(n.min(initial=0)),
                                   "max": int(n.max(initial=0))},
                "epochs_by_satellites_used": {"0 (all rejected)": int((n == 0).sum()), "1-3": int(((n > 0) & (n < FIX_SATELLITES)).sum()),
                                              "4 or more": int((n >= FIX_SATELLITES).sum())},
                "pseudoranges": {"accepted": int((pr & u.accepted).sum()), "rejected": int((pr & ~u.accepted).sum())},
                "per_satellite": u.per_satellite(), "clock_resets": self.clock_resets,
                "satellite_bias_states": {"satellites_given_one": self.bias_slots[0],
                                          "pseudoranges_without_one": self.bias_slots[1]}}


def check_finite_inputs(gnss: GnssPositions, odometer: Odometer | None, inclinometer: Inclinometer | None) -> None:
    """Every sample the engine gets is finite (IMU and GNSS positions check themselves on
    construction; an inclinometer std may be infinite: that sample is not used)."""
    if gnss.v_n is not None:
        check_finite("GNSS velocity", gnss.v_n, gnss.source, gnss.lines, gnss.time_s)
        if gnss.v_std_ned is not None:
            check_finite("GNSS velocity std", gnss.v_std_ned, gnss.source, gnss.lines, gnss.time_s)
    if odometer is not None:
        check_finite("odometer speed", odometer.speed_m_s, odometer.source, None, odometer.time_s)
    if inclinometer is not None:
        i = inclinometer
        check_finite("inclinometer roll/pitch", i.roll_pitch_rad, i.source, None, i.time_s)
        check_finite("inclinometer std", i.std_rad, i.source, None, i.time_s, allow_inf=True)


def _check_inputs(imu: ImuIncrements, gnss: GnssPositions, cfg: Config) -> None:
    if gnss.time_s[-1] < imu.time_s[0] or gnss.time_s[0] > imu.time_s[-1]:
        raise InputError(f"GNSS ({gnss.time_s[0]:.3f}..{gnss.time_s[-1]:.3f} s) and IMU ({imu.time_s[0]:.3f}.."
                         f"{imu.time_s[-1]:.3f} s) do not overlap in time", source=gnss.source)
    check_rate(imu, cfg)


def check_rate(imu: ImuIncrements, cfg: Config) -> None:
    """The IMU's rate is the configuration's, within 1 %."""
    rate = 1.0 / imu.nominal_dt_s
    want = cfg.get("input", "imu_rate_hz")
    if abs(rate - want) > 0.01 * want:
        raise InputError(f"the IMU data rate is {rate:.4g} Hz, the configuration says {want:g} Hz "
                         f"(imudatarate / input.imu_rate_hz): more than 1 % apart", source=imu.source)


def _slice_time(imu: ImuIncrements, cfg: Config) -> tuple[ImuIncrements, np.ndarray | None]:
    """The records between input.start_s and input.end_s, and which were kept (None: all)."""
    start, end = cfg.get("input", "start_s"), cfg.get("input", "end_s")
    keep = np.ones(len(imu), dtype=bool)
    if start > 0:
        keep &= imu.time_s >= start - 1e-9
    if end > 0:
        keep &= imu.time_s <= end + 1e-9
    if not keep.any():
        raise InputError(f"no IMU records between start {start} s and end {end} s", source=imu.source)
    if keep.all():
        return imu, None
    return ImuIncrements(imu.time_s[keep], imu.dtheta_b[keep], imu.dv_b[keep], imu.source,
                         imu.lines[keep] if imu.lines is not None else None, imu.nominal_dt_s), keep


def initial_state(imu: ImuIncrements, gnss: GnssPositions, cfg: Config,
                  stationary: np.ndarray) -> tuple[NavState, np.ndarray, dict]:
    """The initial state, the 21 initial stds and how the state was found, from the
    configuration or the data (processing/alignment.py)."""
    std = cfg.initial_std()
    i = cfg.values["init"]
    if i["mode"] == "config":
        lat, lon, h = i["position_deg_deg_m"]
        t0 = cfg.get("input", "start_s") or float(imu.time_s[0])
        k = int(np.argmin(np.abs(imu.time_s - t0)))
        state = NavState.from_degrees(float(imu.time_s[k]), [lat, lon, h, *i["velocity_ned_m_s"], *i["attitude_rpy_deg"]],
                                      source=cfg.source)
        return state, std, {"from": "configuration"}
    lever = np.array(cfg.get("gnss", "lever_arm_frd_m"))
    mount = [a * DEG for a in cfg.get("vehicle", "mounting_rpy_deg")]
    if i["heading_from"] == "course":
        state, att_std, found = align_course(imu, gnss, stationary, i["auto_speed_m_s"], lever, mount)
    else:
        bg = float(np.max(std[STATE["gyro_bias"]]))
        state, att_std, found = align_track(imu, gnss, stationary, i["track_min_m"], lever, mount, bg)
    std[STATE["position"]] = np.maximum(gnss.std_ned_m[int(np.argmin(np.abs(gnss.time_s - state.time_s)))], 0.05) * 2
    std[STATE["velocity"]] = 0.5
    std[STATE["attitude"]] = att_std
    if found.get("at_rest"):
        std[STATE["velocity"]] = 0.05
    return state, std, found


def _trajectory(rows: np.ndarray, week, source) -> tuple[Trajectory, StateStd, ImuErrors]:
    t = rows[:, ROW["time_s"]][:, 0]
    traj = Trajectory.from_rows(t, np.ascontiguousarray(rows[:, ROW["state"]]), week=week, source=source)
    s = rows[:, ROW["std"]]
    std = StateStd(t, *(s[:, STATE[b]] for b in ("position", "velocity", "attitude", "gyro_bias", "accel_bias",
                                                 "gyro_scale", "accel_scale")), source=source)
    e = rows[:, ROW["imu_errors"]]   # the estimates of the IMU error blocks, in the state's order
    first = STATE["gyro_bias"].start
    errs = ImuErrors(t, *(e[:, STATE[b].start - first:STATE[b].stop - first]
                          for b in ("gyro_bias", "accel_bias", "gyro_scale", "accel_scale")), source=source)
    return traj, std, errs


def stationary_mask(imu: ImuIncrements, gnss: GnssPositions | None, cfg: Config) -> np.ndarray:
    """Where the vehicle stands still, by the configuration's ``zupt`` detector settings."""
    z = cfg.values["zupt"]
    return detect_stationary(imu, gnss, z["window_s"], z["accel_std_max_m_s2"], z["gyro_max_deg_s"] * DEG,
                             z["gnss_speed_max_m_s"], z["delay_s"])


def process(imu: ImuIncrements, gnss: GnssPositions, cfg: Config, odometer: Odometer | None = None,
            week: int | None = None, inclinometer: Inclinometer | None = None,
            stationary: np.ndarray | None = None, nominal: bool = False,
            satellites: Satellites | None = None) -> Solution:
    """Forward filter and RTS smoother over the data (docs/processing.md).
    With ``inclinometer``, its roll and pitch are measurements too, and the unsensed tilt rate
    noise of the ``inclinometer`` section is added (a unit without roll and pitch gyros).
    ``stationary``: the standstill mask of ``imu`` (before slicing) when the caller has it.
    ``nominal``: keep the IMU-rate nominal trajectory, for the solution at any time
    (:mod:`landnav.processing.poses`). With ``satellites`` the filter is tightly coupled: it
    takes each satellite's pseudorange and Doppler at their epochs instead of the fixes
    ``gnss``, which then only find the start and the standstills."""
    imu, kept = _slice_time(imu, cfg)
    _check_inputs(imu, gnss, cfg)
    check_finite_inputs(gnss, odometer, inclinometer)
    if stationary is None:
        stationary = stationary_mask(imu, gnss, cfg)
    elif kept is not None:
        stationary = stationary[kept]
    init, std0, alignment = initial_state(imu, gnss, cfg, stationary)
    k = int(np.searchsorted(imu.time_s, init.time_s - 1e-6))
    if k >= len(imu) - 1:
        raise InputError(f"no IMU data after the initial time {init.time_s:.3f} s", source=imu.source)
    dt = imu.dt_s
    prev = np.concatenate([imu.dtheta_b[k], imu.dv_b[k], [dt[k]]])
    sl = slice(k + 1, None)
    c = np.ascontiguousarray
    gz = np.stack([gnss.lat_rad, gnss.lon_rad, gnss.height_m], -1)
    settings, init_d, aid = engine_arguments(cfg, init, std0, gnss, odometer, inclinometer, nominal)
    gnss_t, gnss_std = gnss.time_s, gnss.std_ned_m
    if satellites is not None:
        # the satellites' epochs take the fixes' place (their positions are not used)
        gnss_t = satellites.time_s
        gz, gnss_std = np.full((len(gnss_t), 3), np.nan), np.ones((len(gnss_t), 3))
        aid = {k: v for k, v in aid.items() if not k.startswith("gnss_vel")}
        aid |= {"satellite_offsets": c(satellites.offsets, dtype=np.int64), "satellites": c(satellites.table)}
        settings |= cfg.clock_settings()
    try:
        out = _core.integrate(settings, init_d, c(imu.time_s[sl]), c(imu.dtheta_b[sl]), c(imu.dv_b[sl]),
                              c(stationary[sl]), c(gnss_t), c(gz), c(gnss_std), prev=prev, **aid)
    except RuntimeError as e:
        raise InputError(str(e), source=f"{imu.source} + {gnss.source}") from None
    if not nominal:
        out["nominal"] = None
    return solution_of(out, init, float(stationary[sl].mean()), alignment, week,
                       None if satellites is None else satellites.names)


def engine_arguments(cfg: Config, init: NavState, std0: np.ndarray, gnss: GnssPositions,
                     odometer: Odometer | None, inclinometer: Inclinometer | None,
                     nominal: bool) -> tuple[dict, dict, dict]:
    """The engine's settings, initial state and optional aiding arrays (``_core.integrate``,
    ``_core.ForwardPass``)."""
    settings = cfg.settings() | {"gate": chi2_gates(cfg.get("filter", "gate_probability")), "nominal_output": bool(nominal)}
    c = np.ascontiguousarray
    aid = {}
    if inclinometer is not None:
        settings["tilt_arw"] = cfg.get("inclinometer", "tilt_rate_noise_deg_sqrt_h") * DEG_PER_SQRT_H
        # the roll and pitch channels are exact zeros, not noisy gyros: at a standstill they
        # pin their "bias" states to the Earth rate the zeros leave out (10 deg/h at 45 deg)
        settings["zaru_std"] = [cfg.get("inclinometer", "unsensed_zaru_std_deg_h") * DEG_PER_H] * 2 + settings["zaru_std"][2:]
        aid |= {"tilt_t": c(inclinometer.time_s, dtype=float), "tilt_rp": c(inclinometer.roll_pitch_rad, dtype=float),
                "tilt_std": c(inclinometer.std_rad, dtype=float)}
    init_d = {"time_s": init.time_s, "state": init.as_array().tolist(), "imu_errors": cfg.initial_imu_errors().tolist(),
              "std": std0.tolist()}
    if gnss.v_n is not None and gnss.v_std_ned is not None:
        aid |= {"gnss_vel": c(gnss.v_n), "gnss_vel_std": c(gnss.v_std_ned)}
    if odometer is not None:
        aid |= {"odo_t": c(odometer.time_s, dtype=float), "odo_speed": c(odometer.speed_m_s, dtype=float)}
    return settings, init_d, aid


def smoothed_fallbacks(forward: np.ndarray, smoothed: np.ndarray) -> np.ndarray:
    """Where the smoother gave no finite state (the engine's NaN rows): those rows of
    ``smoothed`` become the forward epoch's (state, stds and IMU errors), in place; returns
    the mask. They are the forward solution, and said so: their own solution kind
    ("forward_fallback"), counted in the summary and warned about."""
    bad = ~np.isfinite(smoothed[:, ROW["state"]]).all(axis=1)
    if bad.any():
        smoothed[bad] = forward[bad]
        from landnav.errors import warn_counted
        warn_counted("smoothed epochs without a finite smoothed state, given the forward solution (kind "
                     "\"forward_fallback\")", [f"{t:.3f} s" for t in forward[bad, ROW["time_s"].start]],
                     source="the RTS smoother")
    return bad


def solution_of(out: dict, init: NavState, stationary_fraction: float, alignment: dict, week: int | None,
                satellite_names: list[str] | None = None) -> Solution:
    """The engine's output (``_core.integrate``'s dict) as a :class:`Solution`; tightly coupled,
    ``satellite_names[i - 1]`` names satellite number ``i``."""
    fallback = smoothed_fallbacks(out["forward"], out["smoothed"])
    fwd, fstd, ferr = _trajectory(out["forward"], week, "forward")
    smo, sstd, serr = _trajectory(out["smoothed"], week, "smoothed")
    names = None
    if satellite_names is not None and "update_satellites" in out:
        names = np.array(["", *satellite_names])[out["update_satellites"].astype(np.int64)]
    updates = Updates.from_engine(out["updates"], names)
    # fixes before an automatic start are expected (they found the start): counted, not warned
    before, after = out["gnss_outside"]
    sol = Solution(fwd, smo, fstd, sstd, ferr, serr, updates, init, stationary_fraction, dict(out["timing"]),
                   (int(before), int(after)), out["nominal"], alignment, smoothed_fallback=fallback)
    if "clock" in out:
        sol.clock = out["clock"]
        sol.clock_resets = int(out["clock_resets"])
        sol.bias_slots = (int(out["bias_slots"][0]), int(out["bias_slots"][1]))
    return sol
