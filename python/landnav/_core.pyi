"""Type stub of the compiled landnav-core binding. Arrays are float64, SI units and radians."""

from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str

F64 = npt.NDArray[np.float64]

def mechanize(
    init: F64,
    dtheta_b: F64,
    dv_b: F64,
    dt_s: F64,
    prev_dtheta_b: F64 | None = None,
    prev_dv_b: F64 | None = None,
    prev_dt_s: float | None = None,
) -> F64:
    """Free-inertial mechanization of a whole run.

    init: shape (9,), lat, lon (rad), h (m), vn, ve, vd (m/s), roll, pitch, yaw (rad).
    dtheta_b, dv_b: shape (n, 3), C-contiguous increments (rad, m/s); dt_s: shape (n,).
    prev_*: the increment that ended at the initial time (two-sample corrections).
    Returns shape (n + 1, 9): the initial state, then the state after each increment.
    Raises ValueError naming the increment index on a non-finite value or interval <= 0.
    """

def normal_gravity(lat_rad: F64, height_m: F64) -> F64: ...
def radii(lat_rad: F64) -> tuple[F64, F64]:
    """Meridian and prime-vertical radii of curvature (m)."""

def dcm_from_euler(rpy: F64) -> F64:
    """(n, 3) roll, pitch, yaw -> (n, 9) row-major C_nb."""

def euler_from_dcm(c_nb: F64) -> F64: ...
def quat_from_dcm(c_nb: F64) -> F64:
    """(n, 9) -> (n, 4) q_nb as w, x, y, z."""

def dcm_from_quat(q_nb: F64) -> F64: ...
def quat_from_rotvec(phi: F64) -> F64: ...
def rotvec_from_quat(q: F64) -> F64: ...

def integrate(
    settings: dict[str, Any],
    init: dict[str, Any],
    imu_t: F64,
    dtheta_b: F64,
    dv_b: F64,
    stationary: npt.NDArray[np.bool_],
    gnss_t: F64,
    gnss_llh: F64,
    gnss_std: F64,
    gnss_vel: F64 | None = None,
    gnss_vel_std: F64 | None = None,
    odo_t: F64 | None = None,
    odo_speed: F64 | None = None,
    tilt_t: F64 | None = None,
    tilt_rp: F64 | None = None,
    tilt_std: F64 | None = None,
    prev: F64 | None = None,
) -> dict[str, Any]:
    """Forward EKF and RTS smoother over a whole run (see landnav.processing.integrate.process).

    settings: the engine settings in SI (landnav.config.Config.settings() plus "gate").
    init: {"time_s", "state" (9), "imu_errors" (12), "std" (21)}.
    Returns {"forward": (m, 43), "smoothed": (m, 43), "updates": (u, 9), "timing": dict}: rows of
    time, 9 states, 21 stds (attitude as roll, pitch, yaw), 12 IMU errors; updates as time,
    kind code, dimension, 3 innovation components, NIS, accepted, forced.
    Raises RuntimeError on divergence (naming the time) or a covariance that is not positive definite.
    """

class ForwardPass:
    """The forward pass of integrate(), fed chunk by chunk (a drive of days: landnav.processing.stream).
    Fed all records at once it gives integrate()'s forward rows, updates and records bit for bit."""

    def __init__(self, settings: dict[str, Any], init: dict[str, Any], prev: F64, gnss_t: F64, gnss_llh: F64,
                 gnss_std: F64, gnss_vel: F64 | None = None, gnss_vel_std: F64 | None = None,
                 odo_t: F64 | None = None, odo_speed: F64 | None = None, tilt_t: F64 | None = None,
                 tilt_rp: F64 | None = None, tilt_std: F64 | None = None) -> None: ...
    def feed(self, imu_t: F64, dtheta_b: F64, dv_b: F64, stationary: npt.NDArray[np.bool_]) -> None:
        """Runs the pass over the next IMU records (times after those fed before)."""
    def drain(self) -> dict[str, Any]:
        """{"records": (m, SMOOTHER_RECORD), "forward": (m, 43), "updates": (u, 9), "nominal": (k, 10)}
        produced since the last call."""
    def finish(self) -> dict[str, Any]:
        """{"timing": dict (no smoothing), "gnss_outside": (before, after)}."""

class SmootherCarry:
    """What the backward pass carries from one chunk to the chunk before it (opaque)."""

def smooth_chunk(records: F64, forward: F64, carry: SmootherCarry | None = None,
                 carried_time_s: float = ...) -> tuple[F64, SmootherCarry | None]:
    """Smoothed rows of a chunk of forward rows and their records (as drained), given the carry
    from the chunk after it (None for the run's last chunk), and the carry for the chunk before."""

SMOOTHER_RECORD: int

def overlapping_avar(theta: F64, tau0: float, ms: list[int]) -> F64:
    """Overlapping Allan variance of increments from their running sum (length n + 1)."""

def poses_at(t: F64, epoch_t: F64, posterior: F64, smoothed: F64,
             nominal: F64) -> tuple[F64, F64, npt.NDArray[np.uint64], F64]:
    """Forward and smoothed rows (lat, lon, h, v_n, roll, pitch, yaw) at the times t, the epoch
    interval of each and the weight in it (landnav_core::poses); nominal: (m, 10), time then
    the 9 states."""

def still_mask(dtheta_b: F64, dv_b: F64, dt: F64, w: int, accel_std_max: float,
               gyro_max: float) -> npt.NDArray[np.bool_]:
    """The IMU half of the standstill detector (landnav_core::standstill::still_mask)."""

def fix_veto(t: F64, fix_t: F64, moving: npt.NDArray[np.bool_], tol: float) -> npt.NDArray[np.bool_]:
    """Per time of t: its nearest fix (the earlier of two as near) within tol and moving
    (landnav_core::standstill::fix_veto)."""

def usable_cores() -> int:
    """The cores this process may use: its CPU affinity and cgroup quota (Rust's
    available_parallelism), what the text threads count."""

def text_thread_cap() -> int | None:
    """LANDNAV_THREADS as the core reads it (the cap on its text threads), or None."""

def ubx_frames(data: bytes) -> dict[str, Any]:
    """The UBX messages in ``data`` (landnav_core::ubx_frames): arrays ``start`` (of each frame),
    ``class``, ``id``, ``length`` (of its payload) and the counts ``other_bytes``,
    ``bad_checksum``, ``truncated``, ``damaged_at``."""

# the engine's layouts (see landnav.processing.states)
N_STATES: int
STATE_BLOCKS: list[tuple[str, int]]
OUTPUT_ROW: list[tuple[str, int, int]]
UPDATE_KINDS: list[str]
UPDATE_COLUMNS: list[str]
