//! CCIPCA: candid covariance-free incremental PCA (thesis 3.5.2, Fig. 3.11, eq. 3.9).

use serde::{Deserialize, Serialize};

use crate::amnesic::{Amnesic, AmnesicMean};
use crate::linalg::{axpy, dot};
use crate::Error;

/// Incremental estimate of the k dominant eigenvectors of a stream's covariance.
///
/// The thesis assumes zero-mean data; here the stream is centred by an amnesic mean updated
/// before each sample, and the eigenvector estimates start with the second sample (the first
/// one's deviation from its own mean is zero). v_i(n) tends to lambda_i e_i.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Ccipca {
    pub dim: usize,
    pub k: usize,
    pub schedule: Amnesic,
    pub mean: AmnesicMean,
    /// k rows of length dim: the unnormalised v_i of eq. 3.9.
    pub v: Vec<f64>,
    /// |v_i|^2, kept from each update so that the next one need not recompute it.
    pub norm2: Vec<f64>,
    /// Number of samples that updated the eigenvector estimates.
    pub n: u64,
}

impl Ccipca {
    /// An estimator of `k` components of `dim`-vectors; 1 <= k <= dim.
    pub fn try_new(dim: usize, k: usize, schedule: Amnesic) -> Result<Self, Error> {
        if dim == 0 || k == 0 || k > dim {
            return Err(Error::InvalidParameter(format!(
                "CCIPCA needs 1 <= k <= dim, got k = {k}, dim = {dim}"
            )));
        }
        Ok(Ccipca::new(dim, k, schedule))
    }

    /// Checks that the arrays have the sizes `dim` and `k` say (a decoded state may not).
    pub fn check(&self) -> Result<(), Error> {
        let ok = self.dim > 0
            && (1..=self.dim).contains(&self.k)
            && self.mean.mean.len() == self.dim
            && self.v.len() == self.k * self.dim
            && self.norm2.len() == self.k;
        if ok {
            Ok(())
        } else {
            Err(Error::Format(format!(
                "inconsistent CCIPCA state (dim {}, k {})",
                self.dim, self.k
            )))
        }
    }

    pub fn new(dim: usize, k: usize, schedule: Amnesic) -> Self {
        Ccipca {
            dim,
            k,
            schedule,
            mean: AmnesicMean::new(dim),
            v: vec![0.0; k * dim],
            norm2: vec![0.0; k],
            n: 0,
        }
    }

    /// One sample through Fig. 3.11 (eq. 3.9 for v_i, eq. 3.7 for the residual u_{i+1}).
    pub fn update(&mut self, x: &[f64], scratch: &mut Vec<f64>) {
        self.mean.update(x, &self.schedule);
        if self.mean.n == 1 {
            return;
        }
        scratch.clear();
        scratch.extend(x.iter().zip(&self.mean.mean).map(|(a, m)| a - m));
        let u = scratch;
        self.n += 1;
        let n = self.n;
        let (w_old, w_new) = self.schedule.weights(n);
        let active = self.k.min(n as usize);
        for i in 0..active {
            let vi = &mut self.v[i * self.dim..(i + 1) * self.dim];
            if i + 1 == n as usize || self.norm2[i] == 0.0 {
                // Step 2.1: v_i(n-1) = u_i(n), then step 2.2 updates it like any other.
                vi.copy_from_slice(u);
                self.norm2[i] = dot(vi, vi);
                if self.norm2[i] == 0.0 {
                    continue;
                }
            }
            let norm = self.norm2[i].sqrt();
            // Eq. 3.9: v_i(n) = w_old v_i(n-1) + w_new (u_i . v_i / |v_i|) u_i, fused with the
            // sums |v_i(n)|^2 and u_i . v_i(n) that the residual of eq. 3.7 needs.
            let gain = w_new * dot(u, vi) / norm;
            let (vv, uv) = scale_add_and_dots(vi, w_old, gain, u);
            self.norm2[i] = vv;
            // Eq. 3.7: u_{i+1} = u_i - (u_i . v_i/|v_i|) v_i/|v_i|.
            if vv > 0.0 && i + 1 < active {
                axpy(-uv / vv, vi, u);
            }
        }
    }
}

/// v <- a v + g u, returning (|v|^2, u . v) of the new v, in one pass with four lanes.
fn scale_add_and_dots(v: &mut [f64], a: f64, g: f64, u: &[f64]) -> (f64, f64) {
    let mut vv = [0.0f64; 4];
    let mut uv = [0.0f64; 4];
    let mut vc = v.chunks_exact_mut(4);
    let mut uc = u.chunks_exact(4);
    for (vs, us) in (&mut vc).zip(&mut uc) {
        for l in 0..4 {
            let nv = a * vs[l] + g * us[l];
            vs[l] = nv;
            vv[l] += nv * nv;
            uv[l] += us[l] * nv;
        }
    }
    let (mut svv, mut suv) = (vv.iter().sum::<f64>(), uv.iter().sum::<f64>());
    for (e, &ui) in vc.into_remainder().iter_mut().zip(uc.remainder()) {
        let nv = a * *e + g * ui;
        *e = nv;
        svv += nv * nv;
        suv += ui * nv;
    }
    (svv, suv)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};

    #[test]
    fn finds_the_axes_of_an_axis_aligned_gaussian() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let sd = [3.0, 2.0, 1.0, 0.3, 0.2];
        let normal = Normal::new(0.0, 1.0).unwrap();
        let mut pca = Ccipca::new(5, 3, Amnesic::default());
        let mut scratch = Vec::new();
        for _ in 0..20_000 {
            let x: Vec<f64> = sd
                .iter()
                .enumerate()
                .map(|(j, s)| 5.0 + j as f64 + s * normal.sample(&mut rng))
                .collect();
            pca.update(&x, &mut scratch);
        }
        for i in 0..3 {
            let v = &pca.v[i * 5..(i + 1) * 5];
            let norm = dot(v, v).sqrt();
            assert!((v[i].abs() / norm) > 0.99, "component {i}: {v:?}");
            let lambda = sd[i] * sd[i];
            assert!(
                (norm - lambda).abs() < 0.1 * lambda,
                "eigenvalue {i}: {norm} vs {lambda}"
            );
        }
    }
}
