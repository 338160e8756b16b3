//! Kalman update in Joseph form with innovation gating.

use crate::measurements::Measurement;
use nalgebra::{SMatrix, SVector};

/// The result of one update: the normalised innovation squared `z^T S^-1 z` and whether it
/// passed the gate. `dx` is the estimated error (zero when rejected).
pub struct Outcome<const S: usize> {
    pub nis: f64,
    pub accepted: bool,
    pub dx: SVector<f64, S>,
}

/// Updates `p` with `m` unless its NIS exceeds `gate` (a chi-square quantile for `M` degrees
/// of freedom; infinity disables gating). The prior error estimate is zero (closed loop).
/// Returns `None` when the innovation covariance is not positive definite.
pub fn update<const S: usize, const M: usize>(
    p: &mut SMatrix<f64, S, S>,
    h: &SMatrix<f64, M, S>,
    z: &SVector<f64, M>,
    r: &SMatrix<f64, M, M>,
    gate: f64,
) -> Option<Outcome<S>> {
    let ph_t = *p * h.transpose();
    let s = h * ph_t + r;
    let chol = s.cholesky()?;
    let nis = z.dot(&chol.solve(z));
    // a NaN NIS fails the gate (NaN > gate alone is false and would let it through)
    if nis.is_nan() || nis > gate {
        return Some(Outcome {
            nis,
            accepted: false,
            dx: SVector::zeros(),
        });
    }
    // K = P H^T S^-1, from S K^T = H P
    let k = chol.solve(&ph_t.transpose()).transpose();
    let dx = k * z;
    // Joseph form (I - KH) P (I - KH)^T + K R K^T, multiplied out as rank-M corrections:
    // A = (I - KH) P = P - K (H P), then A (I - KH)^T = A - (A H^T) K^T. Same products in
    // another order: O(S^2 M) instead of O(S^3).
    let a = *p - k * ph_t.transpose();
    let joseph = a - (a * h.transpose()) * k.transpose() + k * r * k.transpose();
    *p = 0.5 * (joseph + joseph.transpose());
    Some(Outcome {
        nis,
        accepted: true,
        dx,
    })
}

/// [`update`] for one scalar measurement (a satellite's pseudorange or Doppler: the tightly
/// coupled filter makes 20 an epoch): `P - (P h^T)(P h^T)^T / s`, which for the optimal gain is
/// the Joseph form multiplied out, at a seventh of its cost.
pub fn update_scalar<const S: usize>(
    p: &mut SMatrix<f64, S, S>,
    h: &SMatrix<f64, 1, S>,
    z: f64,
    r: f64,
    gate: f64,
) -> Option<Outcome<S>> {
    let ph: SVector<f64, S> = *p * h.transpose();
    let s = h.dot(&ph.transpose()) + r;
    if s.is_nan() || s <= 0.0 {
        return None;
    }
    let nis = z * z / s;
    if nis.is_nan() || nis > gate {
        return Some(Outcome {
            nis,
            accepted: false,
            dx: SVector::zeros(),
        });
    }
    let dx = ph * (z / s);
    // P h^T / sqrt(s) times itself: q_i q_j and q_j q_i are the same product, so P stays
    // exactly symmetric (a factor 1/s inside the outer product would be rounded unevenly)
    let q = ph / s.sqrt();
    p.ger(-1.0, &q, &q, 1.0);
    Some(Outcome {
        nis,
        accepted: true,
        dx,
    })
}

/// [`update`] for a [`Measurement`] of the 21 navigation and IMU states, in a filter of `S`
/// states (the tightly coupled filter's clock states after them, which it does not see).
pub fn apply<const M: usize, const S: usize>(
    p: &mut SMatrix<f64, S, S>,
    m: &Measurement<M>,
    gate: f64,
) -> Option<Outcome<S>> {
    let mut h = SMatrix::<f64, M, S>::zeros();
    h.fixed_view_mut::<M, 21>(0, 0).copy_from(&m.h);
    update(p, &h, &m.z, &m.r, gate)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix1, Matrix2, Vector1, Vector2};

    #[test]
    fn scalar_update_matches_the_closed_form() {
        // prior variance 4, measurement variance 1: posterior 0.8, gain 0.8
        let mut p = Matrix2::new(4.0, 0.0, 0.0, 9.0);
        let h = nalgebra::SMatrix::<f64, 1, 2>::new(1.0, 0.0);
        let o = update(
            &mut p,
            &h,
            &Vector1::new(2.0),
            &Matrix1::new(1.0),
            f64::INFINITY,
        )
        .unwrap();
        assert!((p[(0, 0)] - 0.8).abs() < 1e-15 && (p[(1, 1)] - 9.0).abs() < 1e-15);
        assert!((o.dx - Vector2::new(1.6, 0.0)).norm() < 1e-15 && (o.nis - 0.8).abs() < 1e-15);
    }

    #[test]
    fn joseph_update_equals_the_textbook_products() {
        let mut p = nalgebra::Matrix3::new(4.0, 1.0, 0.5, 1.0, 3.0, -0.2, 0.5, -0.2, 2.0);
        let h = nalgebra::SMatrix::<f64, 2, 3>::new(1.0, 0.0, 0.5, 0.0, 1.0, -1.0);
        let r = Matrix2::new(0.5, 0.1, 0.1, 0.7);
        let p0 = p;
        let s = h * p0 * h.transpose() + r;
        let k = p0 * h.transpose() * s.try_inverse().unwrap();
        let ikh = nalgebra::Matrix3::identity() - k * h;
        let expect = ikh * p0 * ikh.transpose() + k * r * k.transpose();
        update(&mut p, &h, &Vector2::new(0.3, -0.1), &r, f64::INFINITY).unwrap();
        assert!((p - expect).abs().max() < 1e-14);
    }

    #[test]
    fn scalar_update_equals_the_joseph_form() {
        let f = SMatrix::<f64, 5, 5>::from_fn(|i, j| ((i * 7 + j * 3) % 11) as f64 * 0.1 - 0.5);
        let p0 = f * f.transpose() + SMatrix::<f64, 5, 5>::identity() * 0.01;
        let h = SMatrix::<f64, 1, 5>::new(0.3, -1.0, 0.0, 0.7, 1.0);
        let (mut a, mut b) = (p0, p0);
        let oa = update(
            &mut a,
            &h,
            &Vector1::new(0.4),
            &Matrix1::new(0.2),
            f64::INFINITY,
        )
        .unwrap();
        let ob = update_scalar(&mut b, &h, 0.4, 0.2, f64::INFINITY).unwrap();
        assert!((a - b).abs().max() < 1e-14 && (oa.dx - ob.dx).norm() < 1e-15);
        assert!((oa.nis - ob.nis).abs() < 1e-15 && b == b.transpose());
        let mut c = p0;
        let oc = update_scalar(&mut c, &h, 40.0, 0.2, 10.83).unwrap();
        assert!(!oc.accepted && c == p0);
    }

    #[test]
    fn a_nan_innovation_fails_the_gate() {
        let mut p = Matrix2::identity();
        let h = Matrix2::identity();
        let o = update(
            &mut p,
            &h,
            &Vector2::new(f64::NAN, 0.0),
            &Matrix2::identity(),
            9.0,
        )
        .unwrap();
        assert!(!o.accepted && o.dx == Vector2::zeros() && p == Matrix2::identity());
        let o = update(
            &mut p,
            &h,
            &Vector2::new(f64::NAN, 0.0),
            &Matrix2::identity(),
            f64::INFINITY,
        )
        .unwrap();
        assert!(
            !o.accepted,
            "even with the gate disabled a NaN is not fed back"
        );
    }

    #[test]
    fn gate_rejects_and_leaves_the_covariance() {
        let mut p = Matrix2::identity();
        let h = nalgebra::SMatrix::<f64, 1, 2>::new(1.0, 0.0);
        let o = update(&mut p, &h, &Vector1::new(10.0), &Matrix1::new(1.0), 10.83).unwrap();
        assert!(!o.accepted && (o.nis - 50.0).abs() < 1e-12 && p == Matrix2::identity());
    }
}
