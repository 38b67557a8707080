//! A leaf's prototype set P_c and its estimators (Procedure 2, eqs. A.5, A.6).

use serde::{Deserialize, Serialize};

use crate::amnesic::Amnesic;
use crate::linalg::{backward_solve, cholesky, dist2, forward_solve};

/// Calls f(i, |rows[i] - q|^2) for each row of the flat row-major `rows` (rows of len q.len()),
/// with the common small dimensions unrolled.
#[inline]
fn for_each_dist2(rows: &[f64], q: &[f64], mut f: impl FnMut(usize, f64)) {
    fn run<const K: usize>(rows: &[f64], q: &[f64], f: &mut impl FnMut(usize, f64)) {
        let q: [f64; K] = q.try_into().expect("query of dimension K");
        for (i, r) in rows.chunks_exact(K).enumerate() {
            let mut s = 0.0;
            for j in 0..K {
                let d = r[j] - q[j];
                s += d * d;
            }
            f(i, s);
        }
    }
    match q.len() {
        1 => run::<1>(rows, q, &mut f),
        2 => run::<2>(rows, q, &mut f),
        3 => run::<3>(rows, q, &mut f),
        4 => run::<4>(rows, q, &mut f),
        5 => run::<5>(rows, q, &mut f),
        k => {
            for (i, r) in rows.chunks_exact(k.max(1)).enumerate() {
                f(i, dist2(r, q));
            }
        }
    }
}

/// Prefetches every cache line of v (a hint: no effect on the result, none off x86-64).
fn prefetch<T>(v: &[T]) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        let bytes = std::mem::size_of_val(v);
        let base = v.as_ptr() as *const i8;
        let mut off = 0;
        while off < bytes {
            // SAFETY: prefetch never faults; the address lies inside v.
            unsafe { _mm_prefetch(base.add(off), _MM_HINT_T0) };
            off += 64;
        }
    }
}

/// (index, squared distance) of the row of `rows` nearest to q.
fn nearest_row(rows: &[f64], q: &[f64]) -> Option<(usize, f64)> {
    let mut best: Option<(usize, f64)> = None;
    for_each_dist2(rows, q, |i, d2| {
        if best.is_none_or(|b| d2 < b.1) {
            best = Some((i, d2));
        }
    });
    best
}

/// The settings of the local regression (see `IhdrParams`).
#[derive(Clone, Copy, Debug)]
pub struct LwrFit {
    pub neighbours: usize,
    pub h_t: f64,
    pub ridge: f64,
}

/// Prototypes stored flat: x (dim_x each), y (dim_y each), u = their projection on the parent's
/// discriminant subspace (dim_u each; empty at the root, which has no parent), the number of
/// samples each one averages (incremental vector quantisation), and a stable identity that
/// survives merges and spawns (the value system attaches its q values to it, thesis 3.5.5).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Prototypes {
    pub dim_x: usize,
    pub dim_y: usize,
    pub dim_u: usize,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub u: Vec<f64>,
    pub count: Vec<u64>,
    pub id: Vec<u64>,
}

impl Prototypes {
    pub fn new(dim_x: usize, dim_y: usize, dim_u: usize) -> Self {
        Prototypes {
            dim_x,
            dim_y,
            dim_u,
            ..Default::default()
        }
    }

    pub fn len(&self) -> usize {
        self.count.len()
    }

    pub fn is_empty(&self) -> bool {
        self.count.is_empty()
    }

    pub fn x(&self, i: usize) -> &[f64] {
        &self.x[i * self.dim_x..(i + 1) * self.dim_x]
    }

    pub fn y(&self, i: usize) -> &[f64] {
        &self.y[i * self.dim_y..(i + 1) * self.dim_y]
    }

    pub fn u(&self, i: usize) -> &[f64] {
        &self.u[i * self.dim_u..(i + 1) * self.dim_u]
    }

    pub fn push(&mut self, x: &[f64], y: &[f64], u: &[f64], count: u64, id: u64) {
        self.x.extend_from_slice(x);
        self.y.extend_from_slice(y);
        self.u.extend_from_slice(u);
        self.count.push(count);
        self.id.push(id);
    }

    /// Asks the cache for what matching and regression read (the rows measured, outputs,
    /// counts) before reading it: in a tree larger than the cache, a leaf's arrays are far
    /// from the last one's, and fetching them at once overlaps their latencies.
    pub fn prefetch(&self) {
        prefetch(if self.dim_u > 0 { &self.u } else { &self.x });
        prefetch(&self.y);
        prefetch(&self.count);
    }

    /// Squared distance of prototype i to a query, in the input space (eq. A.5).
    #[inline]
    pub fn dist2_to(&self, i: usize, x: &[f64]) -> f64 {
        dist2(self.x(i), x)
    }

    /// (index, squared distance) of the prototype nearest to x in the input space (eq. A.5:
    /// m = argmin |x_i - x|).
    pub fn nearest(&self, x: &[f64]) -> Option<(usize, f64)> {
        nearest_row(&self.x, x)
    }

    /// (index, squared distance) of the prototype whose projection on the parent's subspace
    /// is nearest to u (the input space at the root, which has no parent): where incremental
    /// vector quantisation decides whether a sample repeats a stored context.
    pub fn nearest_projected(&self, x: &[f64], u: &[f64]) -> Option<(usize, f64)> {
        if self.dim_u > 0 {
            nearest_row(&self.u, u)
        } else {
            nearest_row(&self.x, x)
        }
    }

    /// Amnesic update of prototype i towards (x, y, u) (eq. A.3 applied to a prototype); with
    /// `replace_y` the new output replaces the stored one instead (thesis 4.3.1: an imposed
    /// action overrides the action stored for a similar context).
    pub fn merge(
        &mut self,
        i: usize,
        x: &[f64],
        y: &[f64],
        u: &[f64],
        schedule: &Amnesic,
        replace_y: bool,
    ) {
        self.count[i] += 1;
        let (a, b) = schedule.weights(self.count[i]);
        let blend = |dst: &mut [f64], src: &[f64]| {
            for (d, s) in dst.iter_mut().zip(src) {
                *d = a * *d + b * s;
            }
        };
        let (dx, dy, du) = (self.dim_x, self.dim_y, self.dim_u);
        blend(&mut self.x[i * dx..(i + 1) * dx], x);
        if replace_y {
            self.y[i * dy..(i + 1) * dy].copy_from_slice(y);
        } else {
            blend(&mut self.y[i * dy..(i + 1) * dy], y);
        }
        blend(&mut self.u[i * du..(i + 1) * du], u);
    }

    /// Eq. A.5: the output of the nearest prototype.
    pub fn predict_nearest(&self, x: &[f64], out: &mut [f64]) {
        if let Some((m, _)) = self.nearest(x) {
            out.copy_from_slice(self.y(m));
        }
    }

    /// Eq. A.6, made affine and ridge-regularised, over the `fit.neighbours` prototypes of
    /// `sets` (a leaf and its sibling leaves: they share the parent's subspace) nearest to the
    /// query: minimise
    /// sum_j w_j |y_j - b0 - B (u_j - u)|^2 + lambda |B|^2 with w_j = n_j exp(-d_j / h),
    /// h = h_t * mean_j d_j, lambda = ridge * sum_j w_j * h^2; the estimate is b0.
    ///
    /// Each output is then clipped to the range of the neighbours' outputs: far from the
    /// prototypes (a robot arm's trajectory it has not seen) the affine fit extrapolates with
    /// slopes estimated on a patch much smaller than the distance, and a local method has no
    /// evidence for an output beyond those it stored (`bench/ihdr_robot.py`).
    ///
    /// Centring the regressors at the query makes the estimate the intercept, keeps the normal
    /// equations well scaled, and leaves the intercept unpenalised. The plain form of A.6 has
    /// no intercept (a leaf's data rarely passes through the parent's centre) and is singular
    /// whenever the leaf's prototypes do not span the subspace, hence both changes.
    /// Returns false (out untouched) when the system is singular.
    pub fn predict_lwr(sets: &[&Prototypes], u: &[f64], fit: &LwrFit, out: &mut [f64]) -> bool {
        let k = u.len();
        let dim_y = out.len();
        let p = k + 1;
        let total_len: usize = sets.iter().map(|s| s.len()).sum();
        sets.iter().for_each(|s| s.prefetch());
        let mut items: Vec<(u32, u32, f64)> = Vec::with_capacity(total_len);
        for (si, s) in sets.iter().enumerate() {
            for_each_dist2(&s.u, u, |i, d2| items.push((si as u32, i as u32, d2)));
        }
        if items.len() > fit.neighbours {
            items.select_nth_unstable_by(fit.neighbours - 1, |a, b| a.2.total_cmp(&b.2));
            items.truncate(fit.neighbours);
        }
        items.iter_mut().for_each(|t| t.2 = t.2.sqrt());
        let mean_d = items.iter().map(|t| t.2).sum::<f64>() / items.len() as f64;
        if mean_d == 0.0 {
            // Every prototype sits at the query: the leaf's mean output is the estimate.
            return sets[0].weighted_mean(&vec![1.0; sets[0].len()], out);
        }
        let h = fit.h_t * mean_d;
        let mut zz = vec![0.0; p * p];
        let mut zy = vec![0.0; p * dim_y];
        let mut z = vec![0.0; p];
        let mut total = 0.0;
        // The range of the neighbours' outputs, which the estimate may not leave.
        let (mut lo, mut hi) = (vec![f64::INFINITY; dim_y], vec![f64::NEG_INFINITY; dim_y]);
        for &(si, i, d) in &items {
            let (s, i) = (sets[si as usize], i as usize);
            let wi = s.count[i] as f64 * (-d / h).exp();
            total += wi;
            for (o, &yo) in s.y(i).iter().enumerate() {
                lo[o] = lo[o].min(yo);
                hi[o] = hi[o].max(yo);
            }
            for (j, zj) in z.iter_mut().take(k).enumerate() {
                *zj = s.u(i)[j] - u[j];
            }
            z[k] = 1.0;
            for r in 0..p {
                let wz = wi * z[r];
                for c in 0..=r {
                    zz[r * p + c] += wz * z[c];
                }
                for (o, yo) in s.y(i).iter().enumerate() {
                    zy[r * dim_y + o] += wz * yo;
                }
            }
        }
        let lambda = fit.ridge * total * h * h;
        for r in 0..p {
            for c in 0..r {
                zz[c * p + r] = zz[r * p + c];
            }
        }
        for r in 0..k {
            zz[r * p + r] += lambda;
        }
        let Some(l) = cholesky(&zz, p) else {
            return false;
        };
        let mut col = vec![0.0; p];
        for o in 0..dim_y {
            for r in 0..p {
                col[r] = zy[r * dim_y + o];
            }
            forward_solve(&l, p, &mut col);
            backward_solve(&l, p, &mut col);
            out[o] = col[k].clamp(lo[o], hi[o]);
        }
        out.iter().all(|v| v.is_finite())
    }

    fn weighted_mean(&self, w: &[f64], out: &mut [f64]) -> bool {
        out.iter_mut().for_each(|o| *o = 0.0);
        let mut total = 0.0;
        for (i, wi) in w.iter().enumerate() {
            let wi = wi * self.count[i] as f64;
            total += wi;
            for (o, yo) in out.iter_mut().zip(self.y(i)) {
                *o += wi * yo;
            }
        }
        out.iter_mut().for_each(|o| *o /= total);
        total > 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lwr_reproduces_an_affine_function_exactly() {
        // y = 3 + 2 u0 - u1: an affine fit must return it at any query, whatever the weights.
        let mut p = Prototypes::new(2, 1, 2);
        for i in 0..12 {
            let u = [(i as f64 * 0.37).sin(), (i as f64 * 0.91).cos()];
            p.push(&u, &[3.0 + 2.0 * u[0] - u[1]], &u, 1 + i % 3, i);
        }
        let q = [0.2, -0.4];
        let mut out = [0.0];
        let fit = LwrFit {
            neighbours: 8,
            h_t: 0.5,
            ridge: 0.0,
        };
        assert!(Prototypes::predict_lwr(&[&p], &q, &fit, &mut out));
        assert!((out[0] - (3.0 + 0.4 + 0.4)).abs() < 1e-10, "{out:?}");
    }

    #[test]
    fn lwr_does_not_extrapolate_beyond_the_outputs_it_saw() {
        // y = u on [0, 1]: the affine fit at u = 5 would say 5; the estimate stops at the
        // largest output of the neighbours, 1.
        let mut p = Prototypes::new(1, 1, 1);
        for i in 0..11 {
            let u = i as f64 / 10.0;
            p.push(&[u], &[u], &[u], 1, i);
        }
        let fit = LwrFit {
            neighbours: 8,
            h_t: 0.5,
            ridge: 0.0,
        };
        let mut out = [0.0];
        assert!(Prototypes::predict_lwr(&[&p], &[5.0], &fit, &mut out));
        assert_eq!(out[0], 1.0);
        assert!(Prototypes::predict_lwr(&[&p], &[0.55], &fit, &mut out));
        assert!(
            (out[0] - 0.55).abs() < 1e-10,
            "inside the data the fit is exact: {out:?}"
        );
    }

    #[test]
    fn merge_is_a_running_mean_for_the_first_samples() {
        let mut p = Prototypes::new(1, 1, 1);
        p.push(&[1.0], &[10.0], &[1.0], 1, 0);
        p.merge(0, &[3.0], &[20.0], &[3.0], &Amnesic::default(), false);
        assert_eq!((p.x(0)[0], p.y(0)[0], p.count[0]), (2.0, 15.0, 2));
    }

    #[test]
    fn nearest_is_measured_in_the_input_space_not_the_subspace() {
        // Eq. A.5: the second prototype is nearer in the subspace, the first in the input.
        let mut p = Prototypes::new(2, 1, 1);
        p.push(&[0.0, 0.0], &[1.0], &[5.0], 1, 0);
        p.push(&[9.0, 9.0], &[2.0], &[0.0], 1, 1);
        let mut out = [0.0];
        p.predict_nearest(&[0.5, 0.0], &mut out);
        assert_eq!(out[0], 1.0);
    }
}
