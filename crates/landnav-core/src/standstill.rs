//! The IMU half of the standstill detector: over a centred window of `w` samples (shrinking
//! at the ends) no specific-force axis may vary by more than `accel_std_max` and the mean
//! angular rate must stay below `gyro_max`; a sample is still only where every window holding
//! it is quiet (an erosion by the same window).
//!
//! The window sums are differences of running sums, as `numpy.cumsum` forms them (one
//! sequential addition per sample), so the mask is the one the earlier numpy code gave, bit for
//! bit; here it takes one running sum at a time instead of nine arrays of the drive's length.

/// Running sums of `x(i)` for `i < n`, starting with 0 (length `n + 1`), into `c`.
fn running_sum(n: usize, x: impl Fn(usize) -> f64, c: &mut Vec<f64>) {
    c.clear();
    c.push(0.0);
    let mut acc = 0.0;
    for i in 0..n {
        acc += x(i);
        c.push(acc);
    }
}

/// The window `[lo, hi)` around sample `i` of `n`.
fn window(i: usize, n: usize, w: usize) -> (usize, usize) {
    (i.saturating_sub(w / 2), (i + (w - w / 2)).min(n))
}

/// Per sample: quiet and inside only quiet windows. `dtheta_b` and `dv_b` are the (n, 3)
/// increments row by row, `dt` the interval of each, `w` >= 2 the window in samples.
pub fn still_mask(
    dtheta_b: &[f64],
    dv_b: &[f64],
    dt: &[f64],
    w: usize,
    accel_std_max: f64,
    gyro_max: f64,
) -> Vec<bool> {
    let n = dt.len();
    let mut c1 = Vec::with_capacity(n + 1);
    let mut c2 = Vec::with_capacity(n + 1);
    let mut f_std = vec![0.0_f64; n];
    let mut rate_sq = vec![0.0_f64; n];
    for k in 0..3 {
        // the spread of the specific force on axis k: sqrt(max(E[f^2] - E[f]^2, 0))
        running_sum(n, |i| dv_b[3 * i + k] / dt[i], &mut c1);
        running_sum(
            n,
            |i| {
                let f = dv_b[3 * i + k] / dt[i];
                f * f
            },
            &mut c2,
        );
        for (i, s) in f_std.iter_mut().enumerate() {
            let (lo, hi) = window(i, n, w);
            let cnt = (hi - lo) as f64;
            let mean = (c1[hi] - c1[lo]) / cnt;
            let var = ((c2[hi] - c2[lo]) / cnt - mean * mean).max(0.0);
            *s = s.max(var.sqrt());
        }
        // the mean angular rate on axis k, its square summed over the axes in order
        running_sum(n, |i| dtheta_b[3 * i + k] / dt[i], &mut c1);
        for (i, r) in rate_sq.iter_mut().enumerate() {
            let (lo, hi) = window(i, n, w);
            let mean = (c1[hi] - c1[lo]) / (hi - lo) as f64;
            *r += mean * mean;
        }
    }
    // quiet samples counted over each window: exact in integers
    let mut quiet = Vec::with_capacity(n + 1);
    quiet.push(0_usize);
    for i in 0..n {
        let q = f_std[i] < accel_std_max && rate_sq[i].sqrt() < gyro_max;
        quiet.push(quiet[i] + q as usize);
    }
    let need = 1.0 - 0.5 / w as f64;
    (0..n)
        .map(|i| {
            let (lo, hi) = window(i, n, w);
            (quiet[hi] - quiet[lo]) as f64 / (hi - lo) as f64 > need
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 100 Hz: 2 s at rest, 2 s of a swinging specific force, 2 s at rest.
    fn log() -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let n = 600;
        let dt = vec![0.01; n];
        let mut dth = vec![0.0; 3 * n];
        let mut dv = vec![0.0; 3 * n];
        for i in 0..n {
            let moving = (200..400).contains(&i);
            let a = if moving {
                (i as f64 * 0.7).sin()
            } else {
                1e-3 * ((i * 7919) % 13) as f64 / 13.0
            };
            dv[3 * i] = a * 0.01;
            dv[3 * i + 2] = -9.81 * 0.01;
            dth[3 * i + 2] = if moving { 5.0 * 0.01 } else { 0.0 }; // one sample of it moves a window
        }
        (dth, dv, dt)
    }

    #[test]
    fn rest_is_still_and_motion_and_its_edges_are_not() {
        let (dth, dv, dt) = log();
        let w = 50; // 0.5 s
        let m = still_mask(&dth, &dv, &dt, w, 0.05, 0.02);
        // a window touching the motion is not quiet (half a window either side); the erosion
        // takes a further half window: still exactly up to 200 - w + 1 and from 400 + w
        assert!(
            m[..200 - w + 2].iter().all(|&s| s),
            "rest before the motion"
        );
        assert!(
            m[200 - w + 2..400 + w].iter().all(|&s| !s),
            "motion and its edges"
        );
        assert!(m[400 + w..].iter().all(|&s| s), "rest after the motion");
    }

    #[test]
    fn a_rate_alone_makes_motion() {
        let (mut dth, dv, dt) = log();
        for i in 450..500 {
            dth[3 * i + 1] = 0.03 * 0.01; // 0.03 rad/s about y: above the 0.02 rad/s limit
        }
        let m = still_mask(&dth, &dv, &dt, 20, 0.05, 0.02);
        assert!(m[460..490].iter().all(|&s| !s) && m[530..].iter().all(|&s| s));
    }
}
