//! Rauch-Tung-Striebel smoother over a closed-loop (error-state) forward pass.
//!
//! At record `k` the forward pass stored the transition `Phi_k` from record `k-1`, the prior
//! and posterior covariances, and the correction `dx_k` it fed back into the nominal state.
//! Relative to the forward posterior, the smoothed correction is
//! `ds_k = C_k (ds_{k+1} + dx_{k+1})` with `C_k = P+_k Phi_{k+1}^T (P-_{k+1})^-1`, because the
//! prior of record `k+1` is the posterior nominal minus the correction fed back there; the
//! smoothed covariance is `Ps_k = P+_k + C_k (Ps_{k+1} - P-_{k+1}) C_k^T` (Rauch, Tung and
//! Striebel 1965; Groves 2013, sec. 3.4.2).
//!
//! The records are packed into one flat buffer: covariances as upper triangles, and `Phi` as
//! its first `dense` rows and `tail` rows before the last `after` plus the diagonal of the
//! rest (the Gauss-Markov states' rows are diagonal; the tightly coupled filter's clock
//! states, after the 21, are not; its satellites' bias states, after those, are again). For
//! the 21-state filter that is 684 values (5.5 kB) a record.

use nalgebra::{SMatrix, SVector};

pub struct Store<const S: usize> {
    dense: usize,
    tail: usize,
    after: usize,
    stride: usize,
    data: Vec<f64>,
}

fn stride(s: usize, dense: usize, tail: usize) -> usize {
    let tri = s * (s + 1) / 2;
    (dense + tail) * s + (s - dense - tail) + 2 * tri + s
}

/// Whether row `i` of Phi is stored whole.
#[inline]
fn full_row<const S: usize>(i: usize, dense: usize, tail: usize, after: usize) -> bool {
    i < dense || (i + after + tail >= S && i + after < S)
}

impl<const S: usize> Store<S> {
    /// `dense`: how many leading rows of Phi are full; the others must be diagonal.
    pub fn new(dense: usize, capacity: usize) -> Self {
        Self::with_tail(dense, 0, capacity)
    }

    /// As [`Store::new`], with the last `tail` rows full too.
    pub fn with_tail(dense: usize, tail: usize, capacity: usize) -> Self {
        Self::with_rows(dense, tail, 0, capacity)
    }

    /// As [`Store::with_tail`], the `tail` full rows followed by `after` diagonal ones.
    pub fn with_rows(dense: usize, tail: usize, after: usize, capacity: usize) -> Self {
        assert!(dense + tail + after <= S, "more rows than states");
        let stride = stride(S, dense, tail);
        Store {
            dense,
            tail,
            after,
            stride,
            data: Vec::with_capacity(stride * capacity),
        }
    }

    pub fn len(&self) -> usize {
        self.data.len() / self.stride
    }

    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    pub fn push(
        &mut self,
        phi: &SMatrix<f64, S, S>,
        p_prior: &SMatrix<f64, S, S>,
        p_post: &SMatrix<f64, S, S>,
        dx: &SVector<f64, S>,
    ) {
        let (dense, tail, after) = (self.dense, self.tail, self.after);
        for i in (0..S).filter(|&i| full_row::<S>(i, dense, tail, after)) {
            for j in 0..S {
                self.data.push(phi[(i, j)]);
            }
        }
        for i in (dense..S).filter(|&i| !full_row::<S>(i, dense, tail, after)) {
            // checked in release builds too: a full row stored as its diagonal would silently
            // change the smoother (252 comparisons an epoch for the 21-state filter)
            assert!(
                (0..S).all(|j| j == i || phi[(i, j)] == 0.0),
                "Phi row {i} is not diagonal"
            );
            self.data.push(phi[(i, i)]);
        }
        for p in [p_prior, p_post] {
            for i in 0..S {
                for j in i..S {
                    self.data.push(p[(i, j)]);
                }
            }
        }
        self.data.extend_from_slice(dx.as_slice());
    }

    /// The records as a borrowed view (the smoother reads them so, from memory or from a
    /// chunk read back from disk).
    pub fn records(&self) -> Records<'_, S> {
        Records {
            dense: self.dense,
            tail: self.tail,
            after: self.after,
            stride: self.stride,
            data: &self.data,
        }
    }

    /// Room for `records` more records.
    pub fn reserve(&mut self, records: usize) {
        self.data.reserve(records * self.stride);
    }

    /// Values per record.
    pub fn stride(&self) -> usize {
        self.stride
    }

    /// The packed records so far, leaving the store empty (a long run writes them to disk
    /// chunk by chunk).
    pub fn take(&mut self) -> Vec<f64> {
        std::mem::take(&mut self.data)
    }
}

/// Packed records (see [`Store`]), borrowed.
#[derive(Clone, Copy)]
pub struct Records<'a, const S: usize> {
    dense: usize,
    tail: usize,
    after: usize,
    stride: usize,
    data: &'a [f64],
}

impl<'a, const S: usize> Records<'a, S> {
    /// Records packed by a [`Store`] with `dense` full rows of Phi; `None` when `data` is not a
    /// whole number of records.
    pub fn new(dense: usize, data: &'a [f64]) -> Option<Self> {
        Self::with_tail(dense, 0, data)
    }

    /// As [`Records::new`], for a [`Store::with_tail`].
    pub fn with_tail(dense: usize, tail: usize, data: &'a [f64]) -> Option<Self> {
        Self::with_rows(dense, tail, 0, data)
    }

    /// As [`Records::new`], for a [`Store::with_rows`].
    pub fn with_rows(dense: usize, tail: usize, after: usize, data: &'a [f64]) -> Option<Self> {
        if dense + tail + after > S {
            return None;
        }
        let stride = stride(S, dense, tail);
        (data.len() % stride == 0).then_some(Records {
            dense,
            tail,
            after,
            stride,
            data,
        })
    }

    pub fn len(&self) -> usize {
        self.data.len() / self.stride
    }

    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Record `k` unpacked into `phi` (only its dense rows and diagonal are written: the rest
    /// of `phi` must be zero), the two covariances and the fed-back correction.
    fn get_into(
        &self,
        k: usize,
        phi: &mut SMatrix<f64, S, S>,
        p_prior: &mut SMatrix<f64, S, S>,
        p_post: &mut SMatrix<f64, S, S>,
        dx: &mut SVector<f64, S>,
    ) {
        let mut it = self.data[k * self.stride..(k + 1) * self.stride]
            .iter()
            .copied();
        let (dense, tail, after) = (self.dense, self.tail, self.after);
        for i in (0..S).filter(|&i| full_row::<S>(i, dense, tail, after)) {
            for j in 0..S {
                phi[(i, j)] = it.next().unwrap();
            }
        }
        for i in (dense..S).filter(|&i| !full_row::<S>(i, dense, tail, after)) {
            phi[(i, i)] = it.next().unwrap();
        }
        for p in [p_prior, p_post] {
            for i in 0..S {
                for j in i..S {
                    let v = it.next().unwrap();
                    p[(i, j)] = v;
                    p[(j, i)] = v;
                }
            }
        }
        for (d, v) in dx.iter_mut().zip(it) {
            *d = v;
        }
    }
}

/// Per record: the smoothed correction and the smoothed variances.
pub type Smoothed<const S: usize> = Vec<(SVector<f64, S>, SVector<f64, S>)>;

/// What the backward pass carries from the first record of a later chunk into the chunk
/// before it: that record's smoothed correction and covariance, its transition, prior and
/// fed-back correction.
#[derive(Clone, Debug)]
pub struct Carry<const S: usize> {
    pub ds: SVector<f64, S>,
    pub ps: SMatrix<f64, S, S>,
    pub phi_next: SMatrix<f64, S, S>,
    pub prior_next: SMatrix<f64, S, S>,
    pub dx_next: SVector<f64, S>,
}

impl<const S: usize> Carry<S> {
    fn zeros() -> Self {
        Carry {
            ds: SVector::zeros(),
            ps: SMatrix::zeros(),
            phi_next: SMatrix::zeros(),
            prior_next: SMatrix::zeros(),
            dx_next: SVector::zeros(),
        }
    }
}

/// Smoothed corrections (to remove from the forward posterior states, as the forward pass
/// removes its own) and the smoothed variances. `Err(k)` if the prior covariance of record
/// `k` is not positive definite.
pub fn rts<const S: usize>(store: &Store<S>) -> Result<Smoothed<S>, usize> {
    rts_chunk(store.records(), None).map(|(out, _)| out)
}

/// [`rts`] over a chunk of the records: `carry` from the chunk after it (`None` for the
/// last chunk of the run); returns the carry for the chunk before. Chunk by chunk, from the
/// last to the first, it gives the same numbers as one pass over all records. `Err(k)` as
/// for [`rts`], with `k == records.len()` for the carried record.
pub fn rts_chunk<const S: usize>(
    records: Records<'_, S>,
    carry: Option<Carry<S>>,
) -> Result<(Smoothed<S>, Option<Carry<S>>), usize> {
    let n = records.len();
    let mut out = vec![(SVector::zeros(), SVector::zeros()); n];
    let (mut c, below) = match carry {
        Some(c) => (c, n),
        None => {
            // the last record of the run: smoothed = filtered
            let Some(k) = n.checked_sub(1) else {
                return Ok((out, None));
            };
            let mut c = Carry::zeros();
            let mut post = SMatrix::zeros();
            records.get_into(
                k,
                &mut c.phi_next,
                &mut c.prior_next,
                &mut post,
                &mut c.dx_next,
            );
            out[k] = (SVector::zeros(), post.diagonal());
            c.ps = post;
            (c, k)
        }
    };
    // work matrices kept across records: a product written into one costs no 3.5 kB move
    let mut phi = SMatrix::<f64, S, S>::zeros();
    let (mut prior, mut post) = (SMatrix::zeros(), SMatrix::zeros());
    let mut dx = SVector::zeros();
    let mut gain = SMatrix::<f64, S, S>::zeros();
    let (mut gain_t, mut m, mut d) = (gain, gain, gain);
    for k in (0..below).rev() {
        records.get_into(k, &mut phi, &mut prior, &mut post, &mut dx);
        // C_k = P+_k Phi^T (P-)^-1, solved with the Cholesky factor of P- rather than formed
        // from its inverse; P+_k Phi^T uses Phi's diagonal rows
        let l = c.prior_next.cholesky().ok_or(k + 1)?.unpack();
        let rows = (records.dense, records.tail, records.after);
        post_phi_t(&post, &c.phi_next, rows, &mut gain);
        right_solve_spd(&l, &mut gain);
        let ds = gain * (c.ds + c.dx_next);
        // Ps_k = P+_k + C (Ps - P-) C^T
        d.copy_from(&c.ps);
        d -= &c.prior_next;
        gain.mul_to(&d, &mut m);
        gain.transpose_to(&mut gain_t);
        m.mul_to(&gain_t, &mut d);
        // exactly symmetric, as the forward pass keeps its covariance
        d.transpose_to(&mut m);
        c.ps = post + (d + m) * 0.5;
        c.ds = ds;
        out[k] = (ds, c.ps.diagonal());
        std::mem::swap(&mut c.phi_next, &mut phi);
        std::mem::swap(&mut c.prior_next, &mut prior);
        c.dx_next = dx;
    }
    Ok((out, Some(c)))
}

/// `b = P Phi^T` for a `Phi` whose rows from `dense` on, but for the `tail` before the last
/// `after`, are diagonal (its other entries there zero): column `j` of `b` is `P` times row
/// `j` of `Phi`.
fn post_phi_t<const S: usize>(
    p: &SMatrix<f64, S, S>,
    phi: &SMatrix<f64, S, S>,
    (dense, tail, after): (usize, usize, usize),
    b: &mut SMatrix<f64, S, S>,
) {
    for j in 0..S {
        if full_row::<S>(j, dense, tail, after) {
            b.set_column(j, &(p * phi.row(j).transpose()));
        } else {
            b.set_column(j, &(p.column(j) * phi[(j, j)]));
        }
    }
}

/// `b <- b (L L^T)^-1` in place, `l` lower triangular: `Z L^T = B` column by column from the
/// first, then `W L = Z` from the last. Each step updates a whole column by whole columns,
/// which vectorises; nalgebra's solves go element by element down a column.
fn right_solve_spd<const S: usize>(l: &SMatrix<f64, S, S>, b: &mut SMatrix<f64, S, S>) {
    for i in 0..S {
        let mut c: SVector<f64, S> = b.column(i).into_owned();
        for k in 0..i {
            c.axpy(-l[(i, k)], &b.column(k), 1.0);
        }
        b.set_column(i, &(c / l[(i, i)]));
    }
    for i in (0..S).rev() {
        let mut c: SVector<f64, S> = b.column(i).into_owned();
        for k in i + 1..S {
            c.axpy(-l[(k, i)], &b.column(k), 1.0);
        }
        b.set_column(i, &(c / l[(i, i)]));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn right_solve_spd_divides_by_the_matrix() {
        let f = SMatrix::<f64, 21, 21>::from_fn(|i, j| ((i * 7 + j * 3) % 11) as f64 * 0.1 - 0.5);
        let p = f * f.transpose() + SMatrix::<f64, 21, 21>::identity() * 0.01;
        let b = SMatrix::<f64, 21, 21>::from_fn(|i, j| ((i * 5 + j * 13) % 17) as f64 - 8.0);
        let l = p.cholesky().unwrap().unpack();
        let mut w = b;
        right_solve_spd(&l, &mut w);
        assert!((w * p - b).abs().max() < 1e-9 * b.abs().max());
    }

    #[test]
    fn post_phi_t_is_the_product() {
        let p = SMatrix::<f64, 21, 21>::from_fn(|i, j| ((i * 3 + j * 3) % 7) as f64 - 3.0);
        let mut phi = SMatrix::<f64, 21, 21>::from_fn(|i, j| ((i * 7 + j) % 5) as f64 - 2.0);
        for i in 9..21 {
            for j in 0..21 {
                if i != j {
                    phi[(i, j)] = 0.0;
                }
            }
        }
        let mut b = SMatrix::zeros();
        post_phi_t(&p, &phi, (9, 0, 0), &mut b);
        assert_eq!(b, p * phi.transpose());
        // the last rows full as well
        for j in 0..21 {
            phi[(19, j)] = (j as f64) * 0.1 - 1.0;
        }
        post_phi_t(&p, &phi, (9, 2, 0), &mut b);
        assert_eq!(b, p * phi.transpose());
        // full rows before diagonal ones at the end
        for j in 0..21 {
            if j != 19 {
                phi[(19, j)] = 0.0;
            }
            phi[(16, j)] = (j as f64) * 0.2 - 1.5;
            phi[(17, j)] = (j as f64) * 0.3 - 2.0;
        }
        post_phi_t(&p, &phi, (9, 2, 3), &mut b);
        assert_eq!(b, p * phi.transpose());
    }
}
