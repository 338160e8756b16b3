"""Vehicle motion from segments: speed, heading and pitch as smooth functions of time.

Every segment shapes its change with a raised cosine, so speed, heading and pitch are
continuous with continuous first derivatives (acceleration, yaw rate, pitch rate start and
end at zero). Segment durations are rounded to whole IMU intervals so that no IMU interval
straddles two segments and the quadrature of the increments stays exact to its order.
Roll stays zero: the body x axis points along the velocity (no side-slip, no lean).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

KMH = 1 / 3.6


@dataclass(frozen=True)
class Segment:
    """One piece of a drive.

    ``kind`` is one of ``stand``, ``accelerate`` (to ``speed_m_s``, also used to slow down),
    ``cruise``, ``turn`` (by ``angle_deg``, positive to the right, at constant speed; at zero
    speed it is a rotation on the spot, as on a turntable), ``hill`` (pitch rises by
    ``grade_deg`` and returns: a climb for a positive grade, a descent for a negative) and
    ``slope`` (pitch changes to ``grade_deg`` and stays: the road's grade changes).
    """

    kind: str
    duration_s: float
    speed_m_s: float = 0.0
    angle_deg: float = 0.0
    grade_deg: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in ("stand", "accelerate", "cruise", "turn", "hill", "slope"):
            raise ValueError(f"unknown segment kind {self.kind!r}")
        if not self.duration_s > 0:
            raise ValueError(f"{self.kind}: duration {self.duration_s} s must be positive")
        if abs(self.grade_deg) >= 45:
            raise ValueError(f"hill: grade {self.grade_deg} deg is not a road")


def stand(duration_s: float) -> Segment:
    return Segment("stand", duration_s)


def accelerate(duration_s: float, to_kmh: float) -> Segment:
    return Segment("accelerate", duration_s, speed_m_s=to_kmh * KMH)


def decelerate(duration_s: float, to_kmh: float = 0.0) -> Segment:
    return Segment("accelerate", duration_s, speed_m_s=to_kmh * KMH)


def cruise(duration_s: float) -> Segment:
    return Segment("cruise", duration_s)


def turn(duration_s: float, angle_deg: float) -> Segment:
    return Segment("turn", duration_s, angle_deg=angle_deg)


def hill(duration_s: float, grade_deg: float) -> Segment:
    return Segment("hill", duration_s, grade_deg=grade_deg)


def slope(duration_s: float, to_grade_deg: float) -> Segment:
    return Segment("slope", duration_s, grade_deg=to_grade_deg)


class Profile:
    """Segments laid end to end, evaluated at any times (vectorised)."""

    def __init__(self, segments: list[Segment], dt_s: float, heading_deg: float = 0.0):
        if not segments:
            raise ValueError("a profile needs at least one segment")
        self.dt_s = dt_s
        self.segments = [Segment(s.kind, max(1, round(s.duration_s / dt_s)) * dt_s, s.speed_m_s,
                                 s.angle_deg, s.grade_deg) for s in segments]
        n = len(self.segments)
        self.steps = np.array([round(s.duration_s / dt_s) for s in self.segments])
        self.t_start = np.concatenate(([0], np.cumsum(self.steps)[:-1])) * dt_s
        self.duration = np.array([s.duration_s for s in self.segments])
        self.v0 = np.zeros(n)
        self.dv = np.zeros(n)
        self.psi0 = np.zeros(n)
        self.dpsi = np.zeros(n)
        self.grade = np.zeros(n)
        self.theta0 = np.zeros(n)
        self.dtheta = np.zeros(n)
        v, psi, theta = 0.0, math.radians(heading_deg), 0.0
        for i, s in enumerate(self.segments):
            self.v0[i], self.psi0[i], self.theta0[i] = v, psi, theta
            if s.kind == "accelerate":
                if s.speed_m_s < 0:
                    raise ValueError("accelerate: target speed must be >= 0")
                self.dv[i] = s.speed_m_s - v
            elif s.kind == "turn":
                self.dpsi[i] = math.radians(s.angle_deg)
            elif s.kind == "hill":
                self.grade[i] = math.radians(s.grade_deg)
            elif s.kind == "slope":
                self.dtheta[i] = math.radians(s.grade_deg) - theta
            elif s.kind == "stand" and v != 0:
                raise ValueError(f"segment {i} (stand) follows a moving segment: decelerate first")
            v += self.dv[i]
            psi += self.dpsi[i]
            theta += self.dtheta[i]
        self.kind = np.array([s.kind for s in self.segments])
        self.total_steps = int(self.steps.sum())

    @property
    def total_s(self) -> float:
        return self.total_steps * self.dt_s

    def describe(self) -> list[dict]:
        return [asdict(s) | {"start_s": float(t)} for s, t in zip(self.segments, self.t_start)]

    def evaluate(self, t: np.ndarray) -> dict[str, np.ndarray]:
        """Speed (m/s), its rate, heading (rad), yaw rate, pitch (rad), pitch rate at ``t``."""
        t = np.asarray(t, dtype=np.float64)
        i = np.clip(np.searchsorted(self.t_start, t, side="right") - 1, 0, len(self.segments) - 1)
        T = self.duration[i]
        tau = np.clip(t - self.t_start[i], 0.0, T)
        w = 2 * np.pi / T
        ramp = tau / T - np.sin(w * tau) / (2 * np.pi)   # 0 -> 1, flat at both ends
        ramp_rate = (1 - np.cos(w * tau)) / T
        bump = 0.5 * (1 - np.cos(w * tau))               # 0 -> 1 -> 0
        bump_rate = 0.5 * w * np.sin(w * tau)
        return {
            "v": self.v0[i] + self.dv[i] * ramp,
            "v_dot": self.dv[i] * ramp_rate,
            "psi": self.psi0[i] + self.dpsi[i] * ramp,
            "psi_dot": self.dpsi[i] * ramp_rate,
            "theta": self.theta0[i] + self.dtheta[i] * ramp + self.grade[i] * bump,
            "theta_dot": self.dtheta[i] * ramp_rate + self.grade[i] * bump_rate,
        }
