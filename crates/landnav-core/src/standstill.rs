//! The standstill detector's two halves. The IMU half (`still_mask`): over a centred window
//! of `w` samples (shrinking at the ends) no specific-force axis may vary by more than
//! `accel_std_max` and the mean angular rate must stay below `gyro_max`; a sample is still only
//! where every window holding it is quiet (an erosion by the same window). The GNSS half
//! (`fix_veto`): the nearest fix, when near enough, vetoes where it moves.
//!
//! The window sums are differences of running sums, as `numpy.cumsum` forms them (one
//! sequential addition per sample), so the mask is the one the earlier numpy code gave, bit for
//! bit. All nine running sums (per axis: the specific force, its square, the rate) advance
//! together in one pass over the drive, and only the last `w + 1` of them are kept: the window
//! needs no older ones. (Before, the sums were formed one at a time, each a pass over the drive
//! and an array of its length: five passes per axis.)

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
    // the running sums up to sample j (exclusive) at ring[j % (w + 1)]: per axis k, of f_k at
    // 3k, of f_k^2 at 3k + 1 and of the rate at 3k + 2
    let mut ring = vec![[0.0_f64; 9]; w + 1];
    let mut acc = [0.0_f64; 9];
    let mut summed = 0; // the samples in acc

    // quiet samples counted up to each sample: exact in integers
    let mut quiet = Vec::with_capacity(n + 1);
    quiet.push(0_usize);
    for i in 0..n {
        let (lo, hi) = window(i, n, w);
        while summed < hi {
            let j = summed;
            for k in 0..3 {
                let f = dv_b[3 * j + k] / dt[j];
                acc[3 * k] += f;
                acc[3 * k + 1] += f * f;
                acc[3 * k + 2] += dtheta_b[3 * j + k] / dt[j];
            }
            summed += 1;
            ring[summed % (w + 1)] = acc;
        }
        let (a, b) = (&ring[lo % (w + 1)], &ring[hi % (w + 1)]);
        let cnt = (hi - lo) as f64;
        // the largest spread of the specific force over the axes: sqrt(max(E[f^2] - E[f]^2, 0));
        // the mean angular rate's square summed over the axes in order
        let (mut f_std, mut rate_sq) = (0.0_f64, 0.0_f64);
        for k in 0..3 {
            let mean = (b[3 * k] - a[3 * k]) / cnt;
            let var = ((b[3 * k + 1] - a[3 * k + 1]) / cnt - mean * mean).max(0.0);
            f_std = f_std.max(var.sqrt());
            let rate = (b[3 * k + 2] - a[3 * k + 2]) / cnt;
            rate_sq += rate * rate;
        }
        let q = f_std < accel_std_max && rate_sq.sqrt() < gyro_max;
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

/// The GNSS half: per IMU time of `t`, whether the fix of `fix_t` nearest to it (of two equally
/// near, the earlier) is within `tol` of it and `moving`. The fix is found as
/// `numpy.searchsorted` would find it, clipped to `1..m - 1`, and then compared with the one
/// before: the same choice as the numpy code this replaces, but walking both time lines at once
/// instead of a binary search and five arrays a sample. `fix_t` ascending, at least two fixes.
pub fn fix_veto(t: &[f64], fix_t: &[f64], moving: &[bool], tol: f64) -> Vec<bool> {
    let m = fix_t.len();
    let mut i = 0; // the fixes before x: fix_t[..i] < x <= fix_t[i..]
    t.iter()
        .map(|&x| {
            // IMU times ascend, so i only moves on; the walk back keeps it right for any order
            while i > 0 && fix_t[i - 1] >= x {
                i -= 1;
            }
            while i < m && fix_t[i] < x {
                i += 1;
            }
            let j = i.clamp(1, m - 1);
            let near = if (fix_t[j] - x).abs() < (fix_t[j - 1] - x).abs() {
                j
            } else {
                j - 1
            };
            (fix_t[near] - x).abs() <= tol && moving[near]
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
    fn a_fix_vetoes_the_samples_nearest_to_it_within_the_tolerance() {
        let fix_t = [1.0, 2.0, 3.0, 10.0];
        let moving = [false, true, false, true];
        let t = [0.0, 1.4, 1.5, 1.6, 2.5, 2.6, 6.5, 6.6, 8.4, 8.6, 12.0];
        // 1.5, 2.5 and 6.5 are as near to either fix: the earlier; 6.6 is nearer 10 but 3.4
        // from it, beyond the tolerance; past the last fix the last one counts
        let want = [
            false, false, false, true, true, false, false, false, true, true, true,
        ];
        assert_eq!(fix_veto(&t, &fix_t, &moving, 3.4 - 1e-9), want);
        // in any order, the same per time
        let rev: Vec<f64> = t.iter().rev().copied().collect();
        let got: Vec<bool> = fix_veto(&rev, &fix_t, &moving, 3.4 - 1e-9)
            .into_iter()
            .rev()
            .collect();
        assert_eq!(got, want);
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
