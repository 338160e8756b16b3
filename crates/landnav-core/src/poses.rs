//! The solution at any time between the covariance epochs (the IMU rate, a divisor of it, a
//! camera's triggers), from what the run returned: the epochs' forward posterior and smoothed
//! states, and the nominal trajectory at every IMU record and fix time as propagated (before
//! that time's updates). A row is lat, lon (rad), h (m), v_n (m/s), roll, pitch, yaw (rad).
//!
//! - Forward at t: the nominal propagated from the last epoch's posterior, linear between the
//!   two IMU-rate states around t (the posterior itself left of the first nominal after it).
//! - Smoothed at t in (t_k, t_k+1]: the forward value plus a correction linear in time from
//!   `smoothed_k - posterior_k` to `smoothed_k+1 - nominal_k+1`; exact at both ends.
//! - On an epoch: the epoch's own rows, bit for bit.

pub use crate::columns::Column;

/// Columns of a row.
pub const WIDTH: usize = 9;
const ANGLES: std::ops::Range<usize> = 6..9;
const ON: f64 = 1e-9; // a time this close to an epoch or a nominal time is that time

pub type Row = [f64; WIDTH];

/// Rows of WIDTH values in a table read in place (`Column::spanning(.., WIDTH)`).
pub type Rows<'a> = Column<'a>;

/// Both passes at each output time, with the epoch interval and the weight within it that the
/// stds and IMU errors are interpolated by (`x_k + (x_k+1 - x_k) weight`).
pub struct Poses {
    pub forward: Vec<Row>,
    pub smoothed: Vec<Row>,
    pub epoch: Vec<usize>,
    pub weight: Vec<f64>,
}

/// `a` in [-pi, pi): the angles here are within a turn of that range, and a comparison is a
/// fraction of `rem_euclid`'s cost (six per output time).
fn wrap(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if (-PI..PI).contains(&a) {
        a
    } else {
        (a + PI).rem_euclid(TAU) - PI
    }
}

/// `a - b`, the angles wrapped.
fn diff(a: &Row, b: &Row) -> Row {
    let mut d = [0.0; WIDTH];
    for c in 0..WIDTH {
        d[c] = a[c] - b[c];
    }
    for c in ANGLES {
        d[c] = wrap(d[c]);
    }
    d
}

/// The first index with `xs[i] >= x` (numpy's searchsorted, side left), from the answer for
/// the previous time: output times increase, and a walk forward touches memory in order where
/// a binary search over an hour's nominal misses the cache at every step. A time before the
/// previous one searches from scratch.
struct Cursor(usize);

impl Cursor {
    fn seek(&mut self, xs: Column, x: f64) -> usize {
        if self.0 > 0 && xs.get(self.0 - 1) >= x {
            let (mut lo, mut hi) = (0, self.0 - 1);
            while lo < hi {
                let mid = (lo + hi) / 2;
                if xs.get(mid) < x {
                    lo = mid + 1;
                } else {
                    hi = mid;
                }
            }
            self.0 = lo;
        } else {
            while self.0 < xs.len() && xs.get(self.0) < x {
                self.0 += 1;
            }
        }
        self.0
    }
}

/// The poses at `t` (any order; each inside `epoch_t[0]..=epoch_t[last]`). `epoch_t`
/// increasing with at least two epochs; `nominal_t` increasing with at least two rows.
pub fn at_times(
    t: &[f64],
    epoch_t: &[f64],
    posterior: Rows,
    smoothed: Rows,
    nominal_t: Column,
    nominal: Rows,
) -> Result<Poses, String> {
    let epochs = Column::new(epoch_t, 1, 0).expect("a slice is a column");
    let (ne, nn) = (epoch_t.len(), nominal_t.len());
    if ne < 2 || nn < 2 || posterior.len() != ne || smoothed.len() != ne || nominal.len() != nn {
        return Err(format!(
            "poses need two epochs and two nominal rows, each with its states: {ne} epochs, \
             {} posterior, {} smoothed, {nn} nominal times, {} nominal rows",
            posterior.len(),
            smoothed.len(),
            nominal.len()
        ));
    }
    let n = t.len();
    let mut out = Poses {
        forward: Vec::with_capacity(n),
        smoothed: Vec::with_capacity(n),
        epoch: Vec::with_capacity(n),
        weight: Vec::with_capacity(n),
    };
    let (mut at_epoch, mut at_nominal, mut at_next) = (Cursor(0), Cursor(0), Cursor(0));
    for &ti in t {
        // the epoch interval (t_k, t_k+1] holding ti
        let k = at_epoch.seek(epochs, ti).saturating_sub(1).min(ne - 2);
        let (t0, t1) = (epoch_t[k], epoch_t[k + 1]);
        if (ti - t1).abs() <= ON || (ti - epoch_t[0]).abs() <= ON {
            let e = if (ti - epoch_t[0]).abs() <= ON {
                0
            } else {
                k + 1
            };
            out.forward.push(posterior.row::<WIDTH>(e));
            out.smoothed.push(smoothed.row::<WIDTH>(e));
            out.epoch.push(k);
            out.weight.push(if e == 0 { 0.0 } else { 1.0 });
            continue;
        }
        // forward: between the nominal states around ti, the left one the epoch's posterior
        // when no nominal lies after the epoch yet
        let i = at_nominal.seek(nominal_t, ti - ON).clamp(1, nn - 1);
        let (t_left, x_left) = if nominal_t.get(i - 1) <= t0 + ON {
            (t0, posterior.row::<WIDTH>(k))
        } else {
            (nominal_t.get(i - 1), nominal.row::<WIDTH>(i - 1))
        };
        let w = if nominal_t.get(i) > t_left {
            ((ti - t_left) / (nominal_t.get(i) - t_left).max(1e-12)).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let x_right = nominal.row::<WIDTH>(i);
        let mut fwd = [0.0; WIDTH];
        for c in 0..WIDTH {
            fwd[c] = x_left[c] + (x_right[c] - x_left[c]) * w;
        }
        for c in ANGLES {
            fwd[c] = wrap(x_left[c] + wrap(x_right[c] - x_left[c]) * w);
        }
        // smoothed: the forward value plus the correction across the epoch interval; the
        // nominal at t_k+1 is the one before its updates
        let j = at_next.seek(nominal_t, t1 - ON).min(nn - 1);
        let c_plus = diff(&smoothed.row::<WIDTH>(k), &posterior.row::<WIDTH>(k));
        let c_minus = diff(&smoothed.row::<WIDTH>(k + 1), &nominal.row::<WIDTH>(j));
        let wk = (ti - t0) / (t1 - t0);
        let mut sm = [0.0; WIDTH];
        for c in 0..WIDTH {
            sm[c] = fwd[c] + c_plus[c] + (c_minus[c] - c_plus[c]) * wk;
        }
        for c in ANGLES {
            sm[c] = wrap(sm[c]);
        }
        out.forward.push(fwd);
        out.smoothed.push(sm);
        out.epoch.push(k);
        out.weight.push(wk);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(x: f64, yaw: f64) -> Row {
        [x, 2.0 * x, 3.0 * x, x, 0.0, 0.0, 0.0, 0.0, yaw]
    }

    #[test]
    fn epochs_are_exact_and_between_is_linear_across_the_yaw_wrap() {
        let ep = [0.0, 1.0, 2.0];
        let post = [row(0.0, 3.1), row(1.0, -3.1), row(2.0, -3.0)];
        let smo = [row(0.5, 3.1), row(1.5, -3.1), row(2.5, -3.0)];
        // nominal every 0.25 s: the posterior propagated (here: the posterior plus 0.1 drift
        // per step), before the update at each epoch
        let nt: Vec<f64> = (0..=8).map(|i| i as f64 * 0.25).collect();
        let nx: Vec<Row> = nt.iter().map(|&t| row(t + 0.1, 3.1)).collect();
        let (post_f, smo_f, nx_f) = (post.concat(), smo.concat(), nx.concat());
        let rows = |f| Rows::spanning(f, WIDTH, 0, WIDTH).unwrap();
        let (post_r, smo_r, nx_r) = (rows(&post_f), rows(&smo_f), rows(&nx_f));
        let times = [0.0, 0.125, 1.0, 1.25, 1.5, 2.0];
        let nt = Column::new(&nt, 1, 0).unwrap();
        let p = at_times(&times, &ep, post_r, smo_r, nt, nx_r).unwrap();
        // any order gives the same rows
        let back: Vec<f64> = times.iter().rev().copied().collect();
        let q = at_times(&back, &ep, post_r, smo_r, nt, nx_r).unwrap();
        for (a, b) in p.smoothed.iter().zip(q.smoothed.iter().rev()) {
            assert_eq!(a, b);
        }
        assert_eq!(p.forward[0], post[0]);
        assert_eq!(p.smoothed[2], smo[1]);
        assert_eq!(p.smoothed[5], smo[2]);
        // 0.125: halfway from the posterior at 0 to the nominal at 0.25
        assert!((p.forward[1][0] - 0.5 * 0.35).abs() < 1e-15);
        // the correction at 0 is +0.5, at 1 the smoothed 1.5 less the nominal 1.1: 0.4
        let c = 0.5 + (0.4 - 0.5) * 0.125;
        assert!((p.smoothed[1][0] - (p.forward[1][0] + c)).abs() < 1e-15);
        // 1.5 lies on a nominal row: forward is that row
        assert!((p.forward[4][0] - 1.6).abs() < 1e-15);
        assert_eq!((p.epoch[4], p.weight[4]), (1, 0.5));
        // yaw between 3.1 and -3.1 through pi, not through zero, and every yaw in [-pi, pi)
        assert!(p.smoothed[4][8].abs() > 3.0);
        // 1.25: from the posterior's -3.1 a whole step on to the nominal's 3.1, past -pi
        assert!((p.forward[3][8] - 3.1).abs() < 1e-12);
        let pi = std::f64::consts::PI;
        let yaws = p.forward.iter().chain(&p.smoothed).map(|r| r[8]);
        assert!(
            yaws.clone().all(|y| (-pi..pi).contains(&y)),
            "{:?}",
            yaws.collect::<Vec<_>>()
        );
        assert!(at_times(&[0.5], &ep[..1], post_r, smo_r, nt, nx_r).is_err());
        assert!(Rows::spanning(&[0.0; 10], WIDTH, 0, WIDTH).is_none());
    }
}
