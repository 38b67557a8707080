//! Clusters of a node and the split an internal node keeps: its discriminant subspace (A.4)
//! and the discriminant functions l_i of its children (eq. 3.10, step 7).

use serde::{Deserialize, Serialize};

use crate::amnesic::Amnesic;
use crate::linalg::{cholesky, dist2, dot, forward_solve, gram_schmidt};

use super::leaf::Prototypes;
use super::params::IhdrParams;

/// A cluster in the augmented space X x Y: its x-centre c_i, y-centre y-bar_i and visits n.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Cluster {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub n: u64,
}

impl Cluster {
    /// Eq. A.1: w_x |x - c_i| / sigma_x + w_y |y - y_i| / sigma_y.
    pub fn distance(&self, x: &[f64], y: &[f64], w_x: f64, sigma_x: f64, sigma_y: f64) -> f64 {
        let dx = dist2(x, &self.x).sqrt() / sigma_x;
        let dy = dist2(y, &self.y).sqrt() / sigma_y;
        w_x * dx + (1.0 - w_x) * dy
    }

    /// Eq. A.3: amnesic update of both centres.
    pub fn update(&mut self, x: &[f64], y: &[f64], schedule: &Amnesic) {
        self.n += 1;
        let (a, b) = schedule.weights(self.n);
        for (c, xi) in self.x.iter_mut().zip(x) {
            *c = a * *c + b * xi;
        }
        for (c, yi) in self.y.iter_mut().zip(y) {
            *c = a * *c + b * yi;
        }
    }
}

/// The scales of eq. A.1, sigma_x and sigma_y, floored away from zero.
#[derive(Clone, Copy, Debug)]
pub struct Scales {
    pub w_x: f64,
    pub sigma_x: f64,
    pub sigma_y: f64,
}

/// Index and distance of the cluster nearest to (x, y) by eq. A.1.
pub fn nearest_cluster(
    clusters: &[Cluster],
    x: &[f64],
    y: &[f64],
    s: Scales,
) -> Option<(usize, f64)> {
    clusters
        .iter()
        .map(|c| c.distance(x, y, s.w_x, s.sigma_x, s.sigma_y))
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// The frozen decision rule of an internal node.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Split {
    /// c: the sample-weighted mean of the cluster centres (step 5).
    pub center: Vec<f64>,
    /// M^T: k orthonormal rows of length dim_x (eq. A.4), k <= q - 1.
    pub basis: Vec<f64>,
    /// M^T c, so that a projection costs k inner products.
    pub offset: Vec<f64>,
    pub k: usize,
    /// Per child: projected centre, Cholesky factor of W_i (k x k), ln |W_i|.
    pub means: Vec<Vec<f64>>,
    pub chol: Vec<Vec<f64>>,
    pub log_det: Vec<f64>,
}

impl Split {
    /// u = M^T (x - c).
    pub fn project(&self, x: &[f64], u: &mut Vec<f64>) {
        let d = self.center.len();
        u.clear();
        for r in 0..self.k {
            u.push(dot(&self.basis[r * d..(r + 1) * d], x) - self.offset[r]);
        }
    }

    /// Eq. 3.10: l_i(u) = 1/2 (u - m_i)^T W_i^-1 (u - m_i) + 1/2 ln |W_i|.
    pub fn discriminant(&self, i: usize, u: &[f64], scratch: &mut Vec<f64>) -> f64 {
        scratch.clear();
        scratch.extend(u.iter().zip(&self.means[i]).map(|(a, b)| a - b));
        forward_solve(&self.chol[i], self.k, scratch);
        0.5 * dot(scratch, scratch) + 0.5 * self.log_det[i]
    }

    /// argmin_i l_i(u) (Procedure 3, step 3).
    pub fn choose(&self, u: &[f64], scratch: &mut Vec<f64>) -> usize {
        let mut best = (0, f64::INFINITY);
        for i in 0..self.means.len() {
            let l = self.discriminant(i, u, scratch);
            if l < best.1 {
                best = (i, l);
            }
        }
        best.0
    }

    /// Steps 5-7 and the discriminants of step 9, computed once when a leaf spawns.
    ///
    /// Deviation from the incremental step 7, documented in `ihdr`: the subspace and the
    /// covariances Gamma_i are computed at spawn time from the leaf's clusters and prototypes
    /// (each prototype assigned to its nearest cluster by eq. A.1, weighted by the samples it
    /// holds). Appendix A updates them on every sample, rotating Gamma_m by A = M'^T M, but
    /// only the values at spawn time are ever used, and the batch values in the final
    /// subspace are exact where the rotated running ones are approximate.
    pub fn from_leaf(
        clusters: &[Cluster],
        protos: &Prototypes,
        s: Scales,
        p: &IhdrParams,
    ) -> Option<Split> {
        let total: f64 = clusters.iter().map(|c| c.n as f64).sum();
        let d = protos.dim_x;
        let mut center = vec![0.0; d];
        for c in clusters {
            for (m, xi) in center.iter_mut().zip(&c.x) {
                *m += c.n as f64 * xi / total;
            }
        }
        let q = clusters.len();
        let assigned: Vec<usize> = (0..protos.len())
            .map(|i| nearest_cluster(clusters, protos.x(i), protos.y(i), s).map(|(m, _)| m))
            .collect::<Option<_>>()?;
        let diffs = denoised_differences(clusters, &center, protos, &assigned, p.denoise);
        let rows = gram_schmidt(&diffs, 1e-8);
        let k = rows.len();
        if k == 0 {
            return None;
        }
        let offset = rows.iter().map(|r| dot(r, &center)).collect();
        let mut split = Split {
            center,
            basis: rows.concat(),
            offset,
            k,
            means: Vec::new(),
            chol: Vec::new(),
            log_det: Vec::new(),
        };
        let mut u = Vec::with_capacity(k);
        let mut gamma = vec![vec![0.0; k * k]; q];
        let mut weight = vec![0.0; q];
        let mut total_scatter = 0.0;
        let means: Vec<Vec<f64>> = clusters
            .iter()
            .map(|c| {
                split.project(&c.x, &mut u);
                u.clone()
            })
            .collect();
        for (i, &m) in assigned.iter().enumerate() {
            split.project(protos.x(i), &mut u);
            let w = protos.count[i] as f64;
            weight[m] += w;
            total_scatter += w * dot(&u, &u);
            let dev: Vec<f64> = u.iter().zip(&means[m]).map(|(a, b)| a - b).collect();
            for r in 0..k {
                for c in 0..k {
                    gamma[m][r * k + c] += w * dev[r] * dev[c];
                }
            }
        }
        let n_all: f64 = weight.iter().sum();
        for (g, &w) in gamma.iter_mut().zip(&weight) {
            if w > 0.0 {
                g.iter_mut().for_each(|e| *e /= w);
            }
        }
        let mut pooled = vec![0.0; k * k];
        for (g, &w) in gamma.iter().zip(&weight) {
            for (a, b) in pooled.iter_mut().zip(g) {
                *a += w * b / n_all;
            }
        }
        let rho2 = p
            .rho2
            .unwrap_or(total_scatter / n_all / k as f64)
            .max(1e-300);
        let qf = q as f64;
        for i in 0..q {
            let n = weight[i];
            let b_e = (n - 1.0).clamp(0.0, p.n_s);
            let b_m = (2.0 * (n - qf) / qf).clamp(0.0, p.n_s);
            let b_g = (2.0 * (n - qf) / (qf * qf)).max(0.0);
            let b = b_e + b_m + b_g;
            let (w_e, w_m, w_g) = if b > 0.0 {
                (b_e / b, b_m / b, b_g / b)
            } else {
                (1.0, 0.0, 0.0)
            };
            let mut w_mat: Vec<f64> = pooled
                .iter()
                .zip(&gamma[i])
                .map(|(s_, g)| w_m * s_ + w_g * g)
                .collect();
            for r in 0..k {
                w_mat[r * k + r] += w_e * rho2;
            }
            let l = cholesky(&w_mat, k).or_else(|| {
                for r in 0..k {
                    w_mat[r * k + r] += rho2;
                }
                cholesky(&w_mat, k)
            })?;
            let log_det = 2.0 * (0..k).map(|r| l[r * k + r].ln()).sum::<f64>();
            split.chol.push(l);
            split.log_det.push(log_det);
        }
        split.means = means;
        Some(split)
    }

    /// Forgets child i (it received no prototype at spawn time).
    pub fn remove_child(&mut self, i: usize) {
        self.means.remove(i);
        self.chol.remove(i);
        self.log_det.remove(i);
    }
}

/// The least factor a coordinate is shrunk by (see `denoised_differences`).
const FLOOR: f64 = 0.05;

/// The centre differences c_i - c that span the discriminant subspace (step 6), each input
/// coordinate j shrunk by f_j = max(FLOOR, 1 - s (q - 1) W_j / (N B_j)), where B_j is the
/// between-cluster and W_j the pooled within-cluster variance of coordinate j, N the samples
/// and s the `strength`.
///
/// This is a deviation from appendix A, which orthogonalises the raw differences: a centre
/// estimated from n samples carries noise of variance W_j / n in every coordinate, and with
/// many irrelevant inputs that noise, not the signal, spans the subspaces of deep nodes. Under
/// no real difference (N B_j) / ((q - 1) W_j) is about 1, so f_j removes such coordinates and
/// leaves the ones whose centres really differ almost untouched. The floor keeps every
/// coordinate in play, so that a weak but real direction still enters the subspace (the
/// subspace is also where the leaves regress, and dropping a relevant input there costs more
/// than keeping a noisy one). `strength = 0` turns the shrinkage off.
fn denoised_differences(
    clusters: &[Cluster],
    center: &[f64],
    protos: &Prototypes,
    assigned: &[usize],
    strength: f64,
) -> Vec<Vec<f64>> {
    let mut diffs: Vec<Vec<f64>> = clusters
        .iter()
        .map(|c| c.x.iter().zip(center).map(|(a, b)| a - b).collect())
        .collect();
    if strength == 0.0 || protos.is_empty() {
        return diffs;
    }
    let d = center.len();
    let mut within = vec![0.0; d];
    let mut weight = vec![0.0; clusters.len()];
    for (i, &m) in assigned.iter().enumerate() {
        let w = protos.count[i] as f64;
        weight[m] += w;
        for ((acc, xi), ci) in within.iter_mut().zip(protos.x(i)).zip(&clusters[m].x) {
            *acc += w * (xi - ci) * (xi - ci);
        }
    }
    let n: f64 = weight.iter().sum();
    let q1 = (clusters.len() - 1) as f64;
    for j in 0..d {
        let between: f64 = diffs
            .iter()
            .zip(&weight)
            .map(|(df, w)| w * df[j] * df[j])
            .sum::<f64>()
            / n;
        let noise = strength * q1 * (within[j] / n) / n;
        let f = if between > 0.0 {
            (1.0 - noise / between).max(FLOOR)
        } else {
            FLOOR
        };
        diffs.iter_mut().for_each(|df| df[j] *= f);
    }
    diffs
}
