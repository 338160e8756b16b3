//! Classic coning motion (Savage 1998, part 1, sec. 7): the body's rotation vector of fixed
//! half-angle `beta` precesses about x at `Omega`,
//! `q(t) = [cos(beta/2), 0, sin(beta/2) cos(Omega t), sin(beta/2) sin(Omega t)]`, with rate
//! `omega_b = [-2 Omega sin^2(beta/2), -Omega sin(beta) sin(Omega t), Omega sin(beta) cos(Omega t)]`.
//!
//! The true attitude is periodic; an algorithm drifts about x. Per interval `h`, with
//! `x = Omega h`, the exact rotation exceeds the sum of increments about x by
//! `2 sin^2(beta/2) (x - sin x)` and the two-sample term `dtheta_prev x dtheta / 12` supplies
//! `(1/3) sin^2(beta) sin^2(x/2) sin x` of it. To leading order in beta the drift rates are
//!
//! - single sample (no correction): `beta^2 / (2h) (x - sin x)`, about `beta^2 Omega x^2 / 12`;
//! - two-sample (previous epoch): `beta^2 / (2h) (x - sin x - (2/3) sin^2(x/2) sin x)`, about
//!   `beta^2 Omega x^4 / 60`
//!
//! (the x^4 / 60 law is Ignagni's for this algorithm, J. Guidance 13(2), 1990).

use landnav_core::attitude::{quat_from_rotvec, rotvec_from_quat};
use landnav_core::mechanization::{coning_rotation_vector, two_sample_weight};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

fn true_q(beta: f64, omega: f64, t: f64) -> UnitQuaternion<f64> {
    let (s, c) = (0.5 * beta).sin_cos();
    UnitQuaternion::new_unchecked(Quaternion::new(
        c,
        0.0,
        s * (omega * t).cos(),
        s * (omega * t).sin(),
    ))
}

fn increment(beta: f64, omega: f64, t0: f64, t1: f64) -> Vector3<f64> {
    let sb = beta.sin();
    Vector3::new(
        -2.0 * omega * (0.5 * beta).sin().powi(2) * (t1 - t0),
        sb * ((omega * t1).cos() - (omega * t0).cos()),
        sb * ((omega * t1).sin() - (omega * t0).sin()),
    )
}

/// Drift rate about x (rad/s) of the attitude integrated over `cycles` coning periods.
fn drift_rate(beta: f64, omega: f64, h: f64, cycles: usize, two_sample: bool) -> f64 {
    let steps_per_cycle = (2.0 * std::f64::consts::PI / omega / h).round() as usize;
    let n = steps_per_cycle * cycles;
    let mut q = true_q(beta, omega, 0.0);
    let mut prev = increment(beta, omega, -h, 0.0);
    for k in 1..=n {
        let cur = increment(beta, omega, (k - 1) as f64 * h, k as f64 * h);
        let phi = if two_sample {
            coning_rotation_vector(&prev, &cur, two_sample_weight(h, h))
        } else {
            cur
        };
        q = UnitQuaternion::new_normalize((q * quat_from_rotvec(&phi)).into_inner());
        prev = cur;
    }
    let t = n as f64 * h;
    let err = rotvec_from_quat(&(true_q(beta, omega, t).inverse() * q));
    -err.x / t
}

#[test]
fn coning_drift_matches_the_analytic_errors() {
    let beta = 0.5_f64.to_radians();
    let omega = 2.0 * std::f64::consts::PI * 5.0; // 5 Hz coning
    let h = 0.01; // 100 Hz increments: x = 0.314
    let x = omega * h;
    let single = beta * beta / (2.0 * h) * (x - x.sin());
    let two =
        beta * beta / (2.0 * h) * (x - x.sin() - 2.0 / 3.0 * (0.5 * x).sin().powi(2) * x.sin());
    let d1 = drift_rate(beta, omega, h, 200, false);
    let d2 = drift_rate(beta, omega, h, 200, true);
    println!("coning drift: single {d1:.4e} (analytic {single:.4e}), two-sample {d2:.4e} (analytic {two:.4e}) rad/s");
    assert!(
        (d1 / single - 1.0).abs() < 0.01,
        "single sample {d1} vs analytic {single}"
    );
    assert!(
        (d2 / two - 1.0).abs() < 0.01,
        "two-sample {d2} vs analytic {two}"
    );
    // Ignagni's leading-order law, and the gain of the correction
    assert!((two / (beta * beta * omega * x.powi(4) / 60.0) - 1.0).abs() < 0.03);
    assert!(
        d1 / d2 > 40.0,
        "two-sample should be ~5/x^2 = 51 times better, got {}",
        d1 / d2
    );
}
