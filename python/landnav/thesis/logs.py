"""Simulated RGA300CA Gyroview logs of the study's three experiments: the unit at rest, the
turntable, and the straight-run survey with its DGPS and truth."""

from __future__ import annotations

from pathlib import Path

from landnav import sim
from landnav.errors import InputError
from landnav.io import write_gnss, write_nav
from landnav.io.gyroview import GyroviewLog, write_gyroview
from landnav.sim.gyroview import gyroview_log
from landnav.sim.motion import stand, turn
from landnav.units import DEG

SURVEY_KW = {"rate_hz": 132.0, "gnss_std_ned_m": (0.5, 0.5, 1.0), "lever_arm_b_m": (0.3, 0.0, -0.3)}
MOUNTING_DEG = (0.5, -0.5, 3.0)      # the unit turned on the car: roll, pitch, yaw
TURNTABLE_ANGLES_DEG = (15, 30, 45, 60, 75, 90)
EXPERIMENTS = ("static", "turntable", "survey")


def turntable_log(seed: int, scale: float, bias_deg_s: float, arw_dpsh: float = 0.0, rest_s: float = 10.0) -> GyroviewLog:
    """15 deg/s rotations of the study's angles between ``rest_s`` standstills at 45 deg N, the yaw
    rate given a scale-factor error ``scale`` (ratio), a bias (deg/s) and white noise of
    ``arw_dpsh`` (deg/sqrt(h); 2.25 is the RGA300CA datasheet's). The gyro also senses the
    Earth's rate about the vertical (-10.6 deg/h on the down axis here): a turntable fit
    counts it into the bias."""
    segs = [stand(rest_s)]
    for a in TURNTABLE_ANGLES_DEG:
        segs += [turn(a / 15, a), stand(rest_s)]
    grade = sim.Grade("turntable", "white yaw-rate noise only", arw_dpsh=arw_dpsh) if arw_dpsh else "perfect"
    g = gyroview_log(sim.simulate(segs, grade, seed, rate_hz=132.0), seed=seed)
    return GyroviewLog(g.time_s, g.roll_rad, g.pitch_rad, g.yaw_rate_rad_s * (1 + scale) + bias_deg_s * DEG, g.f_b)


def static_log(seed: int, grade: str = "rga300ca-typical") -> GyroviewLog:
    """110 s at rest, 100 Hz."""
    return gyroview_log(sim.simulate("static", grade, seed, rate_hz=100.0, duration_s=110.0), seed=seed)


def survey(seed: int, grade: str = "rga300ca-typical"):
    """The straight-run survey: (Gyroview log of the unit as mounted, the simulated drive)."""
    s = sim.simulate("survey", grade, seed, **SURVEY_KW)
    return gyroview_log(s, zero_time=False, mounting_rpy_deg=MOUNTING_DEG, seed=seed), s


def write_experiment(out: str | Path, experiment: str, seed: int = 1, scale: float = 0.02, bias_deg_s: float = 0.05,
                     grade: str = "rga300ca-typical") -> dict[str, Path]:
    """One experiment's files in ``out``: gyroview.txt, and for the survey dgps.txt and truth.nav."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = {"gyroview": out / "gyroview.txt"}
    if experiment == "static":
        write_gyroview(paths["gyroview"], static_log(seed, grade))
    elif experiment == "turntable":
        write_gyroview(paths["gyroview"], turntable_log(seed, scale, bias_deg_s))
    elif experiment == "survey":
        log, s = survey(seed, grade)
        write_gyroview(paths["gyroview"], log)
        paths |= {"dgps": out / "dgps.txt", "truth": out / "truth.nav"}
        write_gnss(paths["dgps"], s.gnss)
        write_nav(paths["truth"], s.truth)
    else:
        raise InputError(f"unknown experiment {experiment!r}: static, turntable or survey")
    return paths
