//! The RTS smoother over a closed-loop forward pass equals the batch weighted least-squares
//! solution of the same linear-Gaussian problem (which is the exact smoothing posterior):
//! minimise |x0 - m0|^2_{P0^-1} + sum |x_{k+1} - Phi x_k|^2_{Q^-1} + sum |z_k - H x_k|^2_{R^-1}.

use landnav_core::filter::update;
use landnav_core::smoother::{rts, Store};
use nalgebra::{DMatrix, DVector, SMatrix, SVector};

const S: usize = 4;
type M = SMatrix<f64, S, S>;
type V = SVector<f64, S>;

struct Lcg(u64);
impl Lcg {
    fn normal(&mut self) -> f64 {
        // Box-Muller on a 64-bit LCG: deterministic, enough for a test
        let mut u = || {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        let (a, b) = (u(), u());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }
}

#[test]
#[allow(clippy::needless_range_loop)]
fn rts_equals_batch_least_squares() {
    let dt = 0.5;
    // a constant-velocity pair of axes with a little damping in the velocities
    let phi = M::new(
        1.0, 0.0, dt, 0.0, 0.0, 1.0, 0.0, dt, 0.0, 0.0, 0.98, 0.0, 0.0, 0.0, 0.0, 0.97,
    );
    let q = M::from_diagonal(&V::new(0.01, 0.02, 0.05, 0.04));
    let h = SMatrix::<f64, 2, S>::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0);
    let r = SMatrix::<f64, 2, 2>::new(0.3, 0.05, 0.05, 0.2);
    let m0 = V::new(1.0, -2.0, 0.5, 0.3);
    let p0 = M::from_diagonal(&V::new(4.0, 4.0, 1.0, 1.0));
    let k_n = 40;
    let mut rng = Lcg(7);
    // truth and measurements (measurements at every epoch except a gap)
    let mut x = m0;
    let mut zs = Vec::new();
    for k in 0..=k_n {
        if k > 0 {
            x = phi * x + V::from_fn(|i, _| q[(i, i)].sqrt() * rng.normal());
        }
        let z = h * x + SVector::<f64, 2>::from_fn(|i, _| r[(i, i)].sqrt() * rng.normal());
        zs.push(if (15..22).contains(&k) { None } else { Some(z) });
    }
    // forward pass, closed loop: the nominal carries the estimate, the error state is reset
    // packed as the filter packs it: the damped velocity rows of Phi are diagonal
    let mut store = Store::<S>::new(2, k_n + 1);
    let mut nominal = Vec::new();
    let mut xh = m0;
    let mut p = p0;
    for k in 0..=k_n {
        let (ph, prior) = if k == 0 {
            (M::identity(), p)
        } else {
            xh = phi * xh;
            p = phi * p * phi.transpose() + q;
            (phi, p)
        };
        let mut dx = V::zeros();
        if let Some(z) = zs[k] {
            let innov = h * xh - z; // computed minus measured
            let out = update(&mut p, &h, &innov, &r, f64::INFINITY).unwrap();
            xh -= out.dx;
            dx = out.dx;
        }
        store.push(&ph, &prior, &p, &dx);
        nominal.push(xh);
    }
    let smoothed = rts(&store).unwrap();

    // batch least squares over all states
    let n = S * (k_n + 1);
    let mut info = DMatrix::<f64>::zeros(n, n);
    let mut rhs = DVector::<f64>::zeros(n);
    let add = |info: &mut DMatrix<f64>,
               rhs: &mut DVector<f64>,
               a: &DMatrix<f64>,
               w: &DMatrix<f64>,
               b: &DVector<f64>| {
        *info += a.transpose() * w * a;
        *rhs += a.transpose() * w * b;
    };
    let dyn_ = |m: &M| DMatrix::from_iterator(S, S, m.iter().copied());
    let mut a = DMatrix::zeros(S, n);
    a.view_mut((0, 0), (S, S))
        .copy_from(&DMatrix::identity(S, S));
    add(
        &mut info,
        &mut rhs,
        &a,
        &dyn_(&p0.try_inverse().unwrap()),
        &DVector::from_iterator(S, m0.iter().copied()),
    );
    let qi = dyn_(&q.try_inverse().unwrap());
    for k in 0..k_n {
        let mut a = DMatrix::zeros(S, n);
        a.view_mut((0, S * (k + 1)), (S, S))
            .copy_from(&DMatrix::identity(S, S));
        a.view_mut((0, S * k), (S, S)).copy_from(&(-dyn_(&phi)));
        add(&mut info, &mut rhs, &a, &qi, &DVector::zeros(S));
    }
    let ri = DMatrix::from_iterator(2, 2, r.try_inverse().unwrap().iter().copied());
    for (k, z) in zs.iter().enumerate() {
        if let Some(z) = z {
            let mut a = DMatrix::zeros(2, n);
            a.view_mut((0, S * k), (2, S))
                .copy_from(&DMatrix::from_iterator(2, S, h.iter().copied()));
            add(
                &mut info,
                &mut rhs,
                &a,
                &ri,
                &DVector::from_iterator(2, z.iter().copied()),
            );
        }
    }
    let cov = info.clone().try_inverse().unwrap();
    let batch = &cov * rhs;
    let mut worst: f64 = 0.0;
    let mut worst_var: f64 = 0.0;
    for k in 0..=k_n {
        let xs = nominal[k] - smoothed[k].0;
        for i in 0..S {
            worst = worst.max((xs[i] - batch[S * k + i]).abs());
            worst_var = worst_var.max((smoothed[k].1[i] - cov[(S * k + i, S * k + i)]).abs());
        }
    }
    assert!(
        worst < 1e-9,
        "state differs from batch least squares by {worst}"
    );
    assert!(worst_var < 1e-9, "variance differs by {worst_var}");
    // and the smoother did something: the forward and smoothed estimates differ in the gap
    assert!((nominal[18] - (nominal[18] - smoothed[18].0)).norm() > 1e-3);
}
