//! Clusters of a node and the split an internal node keeps: its discriminant subspace (A.4)
//! and the discriminant functions l_i of its children (eq. 3.10, step 7).

use serde::{Deserialize, Serialize};

use crate::amnesic::Amnesic;
use crate::linalg::{cholesky, dist2, dot, forward_solve, gram_schmidt};

use super::leaf::Prototypes;
use super::params::IhdrParams;

/// A cluster in the augmented space X x Y: its x-centre c_i, y-centre y-bar_i and visits n,
/// and its centre in the parent's discriminant subspace (empty at the root).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Cluster {
    pub x: Vec<f64>,
    pub u: Vec<f64>,
    pub y: Vec<f64>,
    pub n: u64,
}

impl Cluster {
    pub fn new(x: &[f64], u: &[f64], y: &[f64]) -> Cluster {
        Cluster {
            x: x.to_vec(),
            u: u.to_vec(),
            y: y.to_vec(),
            n: 1,
        }
    }

    /// Eq. A.1: w_x |x - c_i| / sigma_x + w_y |y - y_i| / sigma_y, the input part measured
    /// in the parent's subspace below the root (a deviation: in the whole input space,
    /// inputs the output does not depend on would decide the clusters, and the subspace is
    /// where the parent found the inputs that matter).
    pub fn distance(&self, x: &[f64], u: &[f64], y: &[f64], s: Scales) -> f64 {
        let dx = if self.u.is_empty() || !s.in_subspace {
            dist2(x, &self.x)
        } else {
            dist2(u, &self.u)
        };
        let dy = dist2(y, &self.y).sqrt() / s.sigma_y;
        let dx = dx.sqrt() / s.sigma_x;
        s.w_x * dx + (1.0 - s.w_x) * dy
    }

    /// Eq. A.3: amnesic update of the centres.
    pub fn update(&mut self, x: &[f64], u: &[f64], y: &[f64], schedule: &Amnesic) {
        self.n += 1;
        let (a, b) = schedule.weights(self.n);
        for (c, v) in self.x.iter_mut().zip(x).chain(self.u.iter_mut().zip(u)) {
            *c = a * *c + b * v;
        }
        for (c, yi) in self.y.iter_mut().zip(y) {
            *c = a * *c + b * yi;
        }
    }
}

/// The scales of eq. A.1, sigma_x and sigma_y, floored away from zero.
#[derive(Clone, Copy, Debug)]
pub struct Scales {
    /// Measure the input part below the root in the parent's subspace (`IhdrParams::relevance`).
    pub in_subspace: bool,
    pub w_x: f64,
    pub sigma_x: f64,
    pub sigma_y: f64,
}

/// Index and distance of the cluster nearest to (x, y) by eq. A.1 (u: x in the parent's
/// subspace).
pub fn nearest_cluster(
    clusters: &[Cluster],
    x: &[f64],
    u: &[f64],
    y: &[f64],
    s: Scales,
) -> Option<(usize, f64)> {
    clusters
        .iter()
        .map(|c| c.distance(x, u, y, s))
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// The frozen decision rule of an internal node.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Split {
    /// c: the sample-weighted mean of the cluster centres (step 5).
    pub center: Vec<f64>,
    /// Everything the way down reads, in one allocation so that a level of a tree larger
    /// than the cache costs one fetch, not one per vector: M^T (k orthonormal rows of length
    /// dim_x, eq. A.4), M^T c (so that a projection costs k inner products), then per child
    /// its centre m_i in the subspace (k), the Cholesky factor of W_i (k x k, row-major) and
    /// ln |W_i|.
    pub rule: Vec<f64>,
    pub k: usize,
    /// The input coordinates taken as axes of the subspace (`subspace_directions`), inherited
    /// by the children's splits.
    pub axes: Vec<usize>,
    /// The root-mean-square distance of the node's prototypes from the centre in its subspace.
    pub spread: f64,
}

impl Split {
    /// The length of `rule` for k, dim_x and a number of children.
    pub fn rule_len(k: usize, dim_x: usize, children: usize) -> usize {
        k * dim_x + k + children * Self::child_len(k)
    }

    fn child_len(k: usize) -> usize {
        k + k * k + 1
    }

    fn child(&self, i: usize) -> &[f64] {
        let start = Self::rule_len(self.k, self.center.len(), i);
        &self.rule[start..start + Self::child_len(self.k)]
    }

    /// M^T, k rows of length dim_x.
    pub fn basis(&self) -> &[f64] {
        &self.rule[..self.k * self.center.len()]
    }

    /// M^T c.
    pub fn offset(&self) -> &[f64] {
        let d = self.center.len();
        &self.rule[self.k * d..self.k * d + self.k]
    }

    /// The number of children the split chooses between.
    pub fn children(&self) -> usize {
        (self.rule.len() - Self::rule_len(self.k, self.center.len(), 0)) / Self::child_len(self.k)
    }

    /// m_i: child i's centre in the subspace.
    pub fn mean(&self, i: usize) -> &[f64] {
        &self.child(i)[..self.k]
    }

    /// The lower Cholesky factor of child i's W_i, k x k row-major.
    pub fn chol(&self, i: usize) -> &[f64] {
        &self.child(i)[self.k..self.k + self.k * self.k]
    }

    /// ln |W_i|.
    pub fn log_det(&self, i: usize) -> f64 {
        self.child(i)[self.k + self.k * self.k]
    }

    /// u = M^T (x - c).
    pub fn project(&self, x: &[f64], u: &mut Vec<f64>) {
        let d = self.center.len();
        let (basis, offset) = self.rule[..self.k * d + self.k].split_at(self.k * d);
        u.clear();
        u.extend(
            basis
                .chunks_exact(d.max(1))
                .zip(offset)
                .map(|(row, o)| dot(row, x) - o),
        );
    }

    /// Eq. 3.10: l_i(u) = 1/2 (u - m_i)^T W_i^-1 (u - m_i) + 1/2 ln |W_i|.
    pub fn discriminant(&self, i: usize, u: &[f64], scratch: &mut Vec<f64>) -> f64 {
        scratch.clear();
        scratch.extend(u.iter().zip(self.mean(i)).map(|(a, b)| a - b));
        forward_solve(self.chol(i), self.k, scratch);
        0.5 * dot(scratch, scratch) + 0.5 * self.log_det(i)
    }

    /// argmin_i l_i(u) (Procedure 3, step 3).
    pub fn choose(&self, u: &[f64], scratch: &mut Vec<f64>) -> usize {
        let mut best = (0, f64::INFINITY);
        for i in 0..self.children() {
            let l = self.discriminant(i, u, scratch);
            if l < best.1 {
                best = (i, l);
            }
        }
        best.0
    }

    /// Steps 5-7 and the discriminants of step 9, computed once when a leaf spawns;
    /// `inherited` are the input axes of the parent's split (see `subspace_directions`).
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
        inherited: &[usize],
    ) -> Option<Split> {
        let total: f64 = clusters.iter().map(|c| c.n as f64).sum();
        let d = protos.dim_x;
        let q = clusters.len();
        let mut center = vec![0.0; d];
        for c in clusters {
            for (m, xi) in center.iter_mut().zip(&c.x) {
                *m += c.n as f64 * xi / total;
            }
        }
        let assigned: Vec<usize> = (0..protos.len())
            .map(|i| {
                nearest_cluster(clusters, protos.x(i), protos.u(i), protos.y(i), s).map(|(m, _)| m)
            })
            .collect::<Option<_>>()?;
        let (diffs, axes) = if p.relevance {
            subspace_directions(clusters, &center, protos, &assigned, p, inherited)
        } else {
            let diffs = denoised_differences(clusters, &center, protos, &assigned, p).0;
            (diffs, Vec::new())
        };
        let rows = gram_schmidt(&diffs, 1e-8);
        let k = rows.len();
        if k == 0 {
            return None;
        }
        let offset: Vec<f64> = rows.iter().map(|r| dot(r, &center)).collect();
        let mut rule = rows.concat();
        rule.extend(offset);
        let mut split = Split {
            axes,
            center,
            rule,
            k,
            spread: 0.0,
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
        split.spread = (total_scatter / n_all).sqrt();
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
        let mut children = Vec::with_capacity(q * Self::child_len(k));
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
            children.extend(&means[i]);
            children.extend(l);
            children.push(log_det);
        }
        split.rule.extend(children);
        Some(split)
    }

    /// Forgets child i (it received no prototype at spawn time).
    pub fn remove_child(&mut self, i: usize) {
        let start = Self::rule_len(self.k, self.center.len(), i);
        self.rule.drain(start..start + Self::child_len(self.k));
    }
}

/// The vectors that span a node's discriminant subspace (step 6), and the input axes among
/// them: the centre differences of its clusters, cleaned of inputs that do not matter, and the
/// axes of the inputs the output depends on.
///
/// Deviation from appendix A, for inputs that do not matter (issue 17): the centre
/// differences alone span a subspace of noise when many inputs are irrelevant and as wide as
/// the relevant ones, and miss an even function's inputs altogether (the cross's y-clusters
/// share their x-centres). So:
///
/// * an input is *relevant* when the leaf's prototypes, sliced by their outputs, differ in
///   its mean or its spread (`SliceMoments`), or when an ancestor found it so (`inherited`);
///   each relevant input whose spread differs joins the subspace as an axis, up to q - 1
///   new ones a node, and a node's axes are inherited by its children's splits;
/// * a centre difference is kept only if most of it lies in inputs whose centres really
///   differ (`denoised_differences`) and, at the root, where the clusters were formed in the
///   whole input space and so differ in any input by construction, that are also relevant
///   when such inputs outnumber the relevant ones;
/// * when the inputs neither relevant nor really different, and spread at least a tenth as
///   widely as the widest that are, outnumber those that are, they are cut from the kept
///   differences: each is floored, not zeroed, by the denoising, and many floored noises
///   would outweigh the signal. With few inputs, or irrelevant ones of small spread, the
///   differences stay as the denoising left them;
/// * with no evidence at all (no difference kept, no relevant input, none inherited), the
///   differences of appendix A stand, so that a leaf of a stream without structure still
///   splits and retrieval stays logarithmic.
fn subspace_directions(
    clusters: &[Cluster],
    center: &[f64],
    protos: &Prototypes,
    assigned: &[usize],
    p: &IhdrParams,
    inherited: &[usize],
) -> (Vec<Vec<f64>>, Vec<usize>) {
    let d = center.len();
    let slices = SliceMoments::new(clusters, protos);
    let spreads = slices.differing_spreads();
    let mut relevant = slices.differing_means();
    spreads
        .iter()
        .chain(inherited)
        .for_each(|&j| relevant[j] = true);
    let (mut diffs, real, spread) = denoised_differences(clusters, center, protos, assigned, p);
    // At the root the clusters were formed in the whole input space, so their centres differ
    // in any input by construction: there, when such inputs outnumber the relevant ones, a
    // difference must also lie in relevant inputs.
    let count = |f: &dyn Fn(usize) -> bool| (0..d).filter(|&j| f(j)).count();
    let suspect =
        protos.dim_u == 0 && count(&|j| real[j] && !relevant[j]) > count(&|j| relevant[j]);
    diffs.retain(|df| {
        let signal: f64 = (0..d)
            .filter(|&j| real[j] && (relevant[j] || !suspect))
            .map(|j| df[j] * df[j])
            .sum();
        signal >= 0.5 * dot(df, df)
    });
    let keep: Vec<bool> = (0..d).map(|j| real[j] || relevant[j]).collect();
    let widest = (0..d)
        .filter(|&j| keep[j])
        .map(|j| spread[j])
        .fold(0.0, f64::max);
    let loud: Vec<usize> = (0..d)
        .filter(|&j| !keep[j] && spread[j] > 0.1 * widest)
        .collect();
    if loud.len() > keep.iter().filter(|&&k| k).count() {
        for df in diffs.iter_mut() {
            loud.iter().for_each(|&j| df[j] = 0.0);
        }
    }
    if diffs.is_empty() && spreads.is_empty() && inherited.is_empty() {
        // no evidence of what matters: appendix A's differences, so that the leaf still
        // splits and retrieval stays logarithmic
        return (
            denoised_differences(clusters, center, protos, assigned, p).0,
            Vec::new(),
        );
    }
    let mut axes = inherited.to_vec();
    let room = inherited.len() + clusters.len() - 1;
    for j in spreads {
        if axes.len() >= room {
            break;
        }
        if !axes.contains(&j) {
            axes.push(j);
        }
    }
    diffs.extend(axes.iter().map(|&j| {
        let mut e = vec![0.0; d];
        e[j] = 1.0;
        e
    }));
    (diffs, axes)
}

/// The least factor a coordinate is shrunk by (see `denoised_differences`).
const FLOOR: f64 = 0.05;

/// The centre differences c_i - c that span the discriminant subspace (step 6), each input
/// coordinate j shrunk by f_j = max(FLOOR, 1 - s (q - 1) W_j / (N B_j)), where B_j is the
/// between-cluster and W_j the pooled within-cluster variance of coordinate j, N the samples
/// and s the `denoise` parameter.
///
/// This is a deviation from appendix A, which orthogonalises the raw differences: a centre
/// estimated from n samples carries noise of variance W_j / n in every coordinate, and with
/// many irrelevant inputs that noise, not the signal, spans the subspaces of deep nodes. Under
/// no real difference (N B_j) / ((q - 1) W_j) is about 1, so f_j removes such coordinates and
/// leaves the ones whose centres really differ almost untouched. The floor keeps every
/// coordinate in play, so that a weak but real direction still enters the subspace (the
/// subspace is also where the leaves regress, and dropping a relevant input there costs more
/// than keeping a noisy one). `denoise = 0` turns the shrinkage off.
///
/// Also returns, per coordinate, whether its centres really differ (F_j beyond `chi2_upper`,
/// Bonferroni over the coordinates) and W_j.
fn denoised_differences(
    clusters: &[Cluster],
    center: &[f64],
    protos: &Prototypes,
    assigned: &[usize],
    p: &IhdrParams,
) -> (Vec<Vec<f64>>, Vec<bool>, Vec<f64>) {
    let strength = p.denoise;
    let mut diffs: Vec<Vec<f64>> = clusters
        .iter()
        .map(|c| c.x.iter().zip(center).map(|(a, b)| a - b).collect())
        .collect();
    if strength == 0.0 || protos.is_empty() {
        return (diffs, vec![true; center.len()], vec![0.0; center.len()]);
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
    // A prototype of c merged samples deviates by about 1 / sqrt(c) of a sample's deviation,
    // so c (x - c_m)^2 averaged over prototypes estimates a sample's variance W_j (with
    // `relevance`; appendix A's subspaces keep the average over samples, which merging
    // shrinks).
    let per_sample = if p.relevance {
        assigned.len() as f64
    } else {
        n
    };
    let q1 = (clusters.len() - 1) as f64;
    // F_j = N B_j / ((q - 1) W_j) is about chi^2(q - 1) / (q - 1) under no real difference
    let significant = chi2_upper(q1, d) / q1;
    let mut real = vec![false; d];
    for j in 0..d {
        let between: f64 = diffs
            .iter()
            .zip(&weight)
            .map(|(df, w)| w * df[j] * df[j])
            .sum::<f64>()
            / n;
        let noise = strength * q1 * (within[j] / per_sample) / n;
        real[j] = between * strength > significant * noise;
        let f = if between > 0.0 {
            (1.0 - noise / between).max(FLOOR)
        } else {
            FLOOR
        };
        diffs.iter_mut().for_each(|df| df[j] *= f);
    }
    let spread = within.iter().map(|w| w / per_sample).collect();
    (diffs, real, spread)
}

/// The chance that any of a node's coordinates shows a difference between the output slices
/// (of their means or of their spreads) where there is none.
const FALSE_ALARM: f64 = 0.01;

/// The value a chi^2 variable of `dof` degrees of freedom exceeds with probability
/// FALSE_ALARM / `tests` (Bonferroni over a node's coordinates): Wilson and Hilferty's cube
/// with the normal quantile bounded by sqrt(2 ln(tests / FALSE_ALARM)), a little high.
fn chi2_upper(dof: f64, tests: usize) -> f64 {
    let z = (2.0 * (tests as f64 / FALSE_ALARM).ln()).sqrt();
    let h = 2.0 / (9.0 * dof);
    dof * (1.0 - h + z * h.sqrt()).powi(3)
}

/// Which input coordinates the output depends on, from the leaf's prototypes sliced by their
/// outputs: each prototype goes to the cluster whose y-centre is nearest its output, so that
/// the slices, unlike the clusters of eq. A.1, owe nothing to the inputs. An input the output
/// does not depend on has the same distribution in every slice; a relevant one differs in its
/// mean (sliced inverse regression) or in its spread (sliced average variance estimation),
/// and the spread is what an even function such as the cross changes: the slice of high
/// outputs is narrow in x_1 where the slice of low ones is wide.
///
/// A prototype is the mean of the `c` samples merged into it, so its deviation from its
/// slice's mean is counted as sqrt(c) times itself: under no dependence its variance is then
/// that of one sample whatever c, and slices where merging is frequent (flat outputs) do not
/// look narrow in inputs that do not matter.
struct SliceMoments {
    d: usize,
    live: Vec<usize>,
    /// samples and prototypes per slice
    n: Vec<f64>,
    p: Vec<f64>,
    mean: Vec<f64>,
    var: Vec<f64>,
    fourth: Vec<f64>,
}

impl SliceMoments {
    fn new(clusters: &[Cluster], protos: &Prototypes) -> SliceMoments {
        let (q, d) = (clusters.len(), protos.dim_x);
        let slice: Vec<usize> = (0..protos.len())
            .map(|i| {
                let y = protos.y(i);
                (0..q)
                    .min_by(|&a, &b| dist2(y, &clusters[a].y).total_cmp(&dist2(y, &clusters[b].y)))
                    .unwrap_or(0)
            })
            .collect();
        let (mut n, mut p) = (vec![0.0; q], vec![0.0; q]);
        let mut mean = vec![0.0; q * d];
        for (i, &m) in slice.iter().enumerate() {
            let c = protos.count[i] as f64;
            n[m] += c;
            p[m] += 1.0;
            for (acc, xi) in mean[m * d..(m + 1) * d].iter_mut().zip(protos.x(i)) {
                *acc += c * xi;
            }
        }
        let live: Vec<usize> = (0..q).filter(|&m| p[m] > 1.0).collect();
        for &m in &live {
            mean[m * d..(m + 1) * d].iter_mut().for_each(|v| *v /= n[m]);
        }
        let (mut var, mut fourth) = (vec![0.0; q * d], vec![0.0; d]);
        for (i, &m) in slice.iter().enumerate() {
            let c = protos.count[i] as f64;
            for (j, xi) in protos.x(i).iter().enumerate() {
                let e2 = c * (xi - mean[m * d + j]).powi(2);
                var[m * d + j] += e2;
                fourth[j] += e2 * e2;
            }
        }
        for &m in &live {
            var[m * d..(m + 1) * d].iter_mut().for_each(|v| *v /= p[m]);
        }
        let total: f64 = live.iter().map(|&m| p[m]).sum();
        fourth.iter_mut().for_each(|v| *v /= total.max(1.0));
        SliceMoments {
            d,
            live,
            n,
            p,
            mean,
            var,
            fourth,
        }
    }

    /// The pooled within-slice variance of one sample in coordinate j.
    fn pooled(&self, j: usize) -> f64 {
        let d = self.d;
        let total: f64 = self.live.iter().map(|&m| self.p[m]).sum();
        self.live
            .iter()
            .map(|&m| self.p[m] * self.var[m * d + j])
            .sum::<f64>()
            / total
    }

    /// Per coordinate: do the slices' means differ? F_j = (between / (L - 1)) / within, about
    /// chi^2(L - 1) / (L - 1) where they do not.
    fn differing_means(&self) -> Vec<bool> {
        let d = self.d;
        if self.live.len() < 2 {
            return vec![false; d];
        }
        let total: f64 = self.live.iter().map(|&m| self.n[m]).sum();
        let dof = (self.live.len() - 1) as f64;
        let threshold = chi2_upper(dof, d) / dof;
        (0..d)
            .map(|j| {
                let at = |m: usize| self.mean[m * d + j];
                let grand: f64 = self.live.iter().map(|&m| self.n[m] * at(m)).sum::<f64>() / total;
                let between: f64 = self
                    .live
                    .iter()
                    .map(|&m| self.n[m] * (at(m) - grand).powi(2))
                    .sum();
                let within = self.pooled(j);
                within > 0.0 && between / dof > threshold * within
            })
            .collect()
    }

    /// The coordinates whose spread differs between the slices, the most different first:
    /// z_j = sum_m n_m (v_mj - v_j)^2 / (k_j - v_j^2), v_mj the variance in slice m, v_j and
    /// k_j the pooled second and fourth central moments ((k_j - v_j^2) / n is the sampling
    /// variance of a variance of n samples), about chi^2(L - 1) where the spreads are equal.
    fn differing_spreads(&self) -> Vec<usize> {
        let d = self.d;
        if self.live.len() < 2 {
            return Vec::new();
        }
        let threshold = chi2_upper((self.live.len() - 1) as f64, d);
        let mut scored: Vec<(f64, usize)> = (0..d)
            .filter_map(|j| {
                let pooled = self.pooled(j);
                let noise = self.fourth[j] - pooled * pooled;
                if pooled <= 0.0 || noise <= 0.0 {
                    return None;
                }
                let z: f64 = self
                    .live
                    .iter()
                    .map(|&m| self.p[m] * (self.var[m * d + j] - pooled).powi(2))
                    .sum::<f64>()
                    / noise;
                (z > threshold).then_some((z, j))
            })
            .collect();
        scored.sort_by(|a, b| b.0.total_cmp(&a.0));
        scored.into_iter().map(|(_, j)| j).collect()
    }
}
