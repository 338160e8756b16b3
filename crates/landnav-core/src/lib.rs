//! # landnav-core
//!
//! The numerical core of landnav: pure Rust, no Python, no file I/O.
//!
//! ## Conventions
//!
//! | thing | convention |
//! | --- | --- |
//! | navigation frame `n` | local-level North-East-Down (NED) |
//! | body frame `b` | forward-right-down |
//! | earth frame `e` | ECEF, WGS84; geodetic latitude, longitude, ellipsoidal height |
//! | attitude | quaternion `q_nb` (rotates body vectors into `n`); Euler ZYX at the edges, `C_nb = Rz(yaw) Ry(pitch) Rx(roll)` |
//! | units | SI and radians everywhere in this crate |
//! | IMU input | increments over each interval: `dtheta_b` (rad), `dv_b` (m/s), interval length `dt` (s) |
//!
//! Names carry frames: `v_n` is a velocity resolved in `n`; a rotation `x_ab` (quaternion
//! `q_ab`, matrix `c_ab`) maps vectors from frame `b` into frame `a` (`v_a = c_ab v_b`), so
//! `q_nb` and `c_nb` take body vectors into `n` and `c_vb` takes them into the vehicle frame;
//! `omega_ie_n` is the rotation rate of `e` relative to `i`, resolved in `n`.
//!
//! The error state's layout is `error_state::BLOCKS` (position, velocity, attitude, gyro and
//! accelerometer biases and scale factors, three each) and the update kinds are
//! `measurements::Kind::ALL`; the Python package reads both from the binding instead of
//! repeating them.
//!
//! What the types do **not** guarantee: frames are documented in names, not checked by the
//! compiler; a `Vector3` called `v_n` is only as right as the code that filled it.
//!
//! ## References
//!
//! - P. G. Savage, "Strapdown inertial navigation integration algorithm design",
//!   J. Guidance, Control, and Dynamics 21(1) and 21(2), 1998.
//! - E.-H. Shin, "Estimation techniques for low-cost inertial navigation", UCGE report 20219, 2005.
//! - P. D. Groves, *Principles of GNSS, Inertial, and Multisensor Integrated Navigation
//!   Systems*, 2nd ed., Artech House, 2013.
//! - NIMA TR8350.2, *Department of Defense World Geodetic System 1984*, 3rd ed., 2000.

pub mod allan;
pub mod attitude;
pub mod columns;
pub mod earth;
pub mod error_state;
pub mod filter;
pub mod integration;
pub mod measurements;
pub mod mechanization;
pub mod poses;
pub mod smoother;
pub mod standstill;
pub mod text;
pub mod tight;
pub mod ubx_frames;

pub use mechanization::{mechanize_run, step, ImuIncrement, MechanizationError, NavState};
