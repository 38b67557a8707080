//! Amnesic averages: the mean and scatter of thesis eqs. 3.11-3.13 (appendix A.2, A.3).
//!
//! One implementation, used by CCIPCA, by every IHDR cluster and by the Python layer.

use serde::{Deserialize, Serialize};

use crate::Error;

/// The amnesic function mu(n) of eq. 3.13 / A.2.
///
/// mu(n) = 0 for n <= n1, rises linearly to b at n2, then grows as b + (n - n2) / d, so the
/// weight (1 + mu(n)) / n of the n-th sample tends to 1/d: old samples fade, new ones always
/// count. The defaults n1 = 20, n2 = 500, b = 2, d = 10000 are those of Weng, Zhang & Hwang,
/// "Candid covariance-free incremental PCA" (IEEE PAMI 2003) and of the later IHDR papers.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Amnesic {
    pub n1: f64,
    pub n2: f64,
    pub b: f64,
    pub d: f64,
}

impl Default for Amnesic {
    fn default() -> Self {
        Amnesic {
            n1: 20.0,
            n2: 500.0,
            b: 2.0,
            d: 10000.0,
        }
    }
}

impl Amnesic {
    /// A validated schedule: 0 <= b, 1 <= n1 < n2, d > 0, all finite.
    pub fn new(n1: f64, n2: f64, b: f64, d: f64) -> Result<Self, Error> {
        let finite = [n1, n2, b, d].iter().all(|v| v.is_finite());
        if !finite || n1 < 1.0 || n2 <= n1 || b < 0.0 || d <= 0.0 {
            return Err(Error::InvalidParameter(format!(
                "amnesic schedule needs finite 1 <= n1 < n2, b >= 0, d > 0; got n1={n1}, n2={n2}, b={b}, d={d}"
            )));
        }
        Ok(Amnesic { n1, n2, b, d })
    }

    /// The plain running mean: mu(n) = 0 for every n.
    pub fn none() -> Self {
        Amnesic {
            n1: f64::INFINITY,
            n2: f64::INFINITY,
            b: 0.0,
            d: 1.0,
        }
    }

    /// mu(n) of eq. 3.13, clamped to n - 1 so that no weight turns negative.
    pub fn mu(&self, n: f64) -> f64 {
        let mu = if n <= self.n1 {
            0.0
        } else if n <= self.n2 {
            self.b * (n - self.n1) / (self.n2 - self.n1)
        } else {
            self.b + (n - self.n2) / self.d
        };
        mu.min(n - 1.0).max(0.0)
    }

    /// (old weight, new weight) = ((n - 1 - mu) / n, (1 + mu) / n) for the n-th sample (n >= 1).
    pub fn weights(&self, n: u64) -> (f64, f64) {
        let nf = n as f64;
        let mu = self.mu(nf);
        ((nf - 1.0 - mu) / nf, (1.0 + mu) / nf)
    }
}

/// An amnesic mean vector (eq. 3.11) with its sample count.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AmnesicMean {
    pub mean: Vec<f64>,
    pub n: u64,
}

impl AmnesicMean {
    pub fn new(dim: usize) -> Self {
        AmnesicMean {
            mean: vec![0.0; dim],
            n: 0,
        }
    }

    /// Eq. 3.11: mean(n) = (n-1-mu)/n mean(n-1) + (1+mu)/n x.
    pub fn update(&mut self, x: &[f64], schedule: &Amnesic) {
        self.n += 1;
        let (a, b) = schedule.weights(self.n);
        for (m, &xi) in self.mean.iter_mut().zip(x) {
            *m = a * *m + b * xi;
        }
    }
}

/// An amnesic scalar average, e.g. of squared vector lengths (the sigma_x of eq. 3.14).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct AmnesicScalar {
    pub value: f64,
    pub n: u64,
}

impl AmnesicScalar {
    pub fn update(&mut self, x: f64, schedule: &Amnesic) {
        self.n += 1;
        let (a, b) = schedule.weights(self.n);
        self.value = a * self.value + b * x;
    }
}

/// An amnesic mean with its scatter matrix (eqs. 3.11, 3.12), dense and row-major.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AmnesicScatter {
    pub mean: AmnesicMean,
    pub scatter: Vec<f64>,
}

impl AmnesicScatter {
    pub fn new(dim: usize) -> Self {
        AmnesicScatter {
            mean: AmnesicMean::new(dim),
            scatter: vec![0.0; dim * dim],
        }
    }

    /// Eq. 3.12 with the deviation taken from the updated mean, as printed.
    pub fn update(&mut self, x: &[f64], schedule: &Amnesic) {
        self.mean.update(x, schedule);
        let (a, b) = schedule.weights(self.mean.n);
        let dim = x.len();
        let dev: Vec<f64> = x
            .iter()
            .zip(&self.mean.mean)
            .map(|(xi, m)| xi - m)
            .collect();
        for i in 0..dim {
            let row = &mut self.scatter[i * dim..(i + 1) * dim];
            for (s, dj) in row.iter_mut().zip(&dev) {
                *s = a * *s + b * dev[i] * dj;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_amnesia_is_the_running_mean() {
        let mut m = AmnesicMean::new(2);
        let xs = [[1.0, -2.0], [3.0, 5.0], [-4.0, 0.5], [10.0, 1.0]];
        for (i, x) in xs.iter().enumerate() {
            m.update(x, &Amnesic::none());
            let k = (i + 1) as f64;
            let want0: f64 = xs[..=i].iter().map(|v| v[0]).sum::<f64>() / k;
            assert!((m.mean[0] - want0).abs() < 1e-12);
        }
    }

    #[test]
    fn weights_of_all_past_samples_sum_to_one() {
        let s = Amnesic::default();
        // weight of sample j after n updates = w_new(j) * prod_{k>j} w_old(k)
        let n = 3000u64;
        let mut total = 0.0;
        for j in 1..=n {
            let mut w = s.weights(j).1;
            for k in (j + 1)..=n {
                w *= s.weights(k).0;
            }
            total += w;
        }
        assert!((total - 1.0).abs() < 1e-9, "sum = {total}");
    }

    #[test]
    fn new_sample_weight_tends_to_one_over_d() {
        let s = Amnesic::default();
        let w = s.weights(100_000_000).1;
        assert!((w - 1.0 / s.d).abs() < 2e-6, "w = {w}");
    }

    #[test]
    fn schedule_is_validated() {
        assert!(Amnesic::new(20.0, 10.0, 2.0, 1e4).is_err());
        assert!(Amnesic::new(f64::NAN, 500.0, 2.0, 1e4).is_err());
        assert!(Amnesic::new(20.0, 500.0, 2.0, 1e4).is_ok());
    }

    #[test]
    fn scatter_without_amnesia_approaches_the_batch_covariance() {
        // Deterministic correlated data: x = (t, 0.5 t + s) with t, s from a Weyl sequence.
        let n = 20_000;
        let data: Vec<[f64; 2]> = (0..n)
            .map(|i| {
                let t = ((i as f64) * 0.618_033_988_75).fract() - 0.5;
                let s = ((i as f64) * 0.414_213_562_37).fract() - 0.5;
                [t, 0.5 * t + s]
            })
            .collect();
        let mut sc = AmnesicScatter::new(2);
        for x in &data {
            sc.update(x, &Amnesic::none());
        }
        let mean = [0, 1].map(|k| data.iter().map(|x| x[k]).sum::<f64>() / n as f64);
        for r in 0..2 {
            for c in 0..2 {
                let cov = data
                    .iter()
                    .map(|x| (x[r] - mean[r]) * (x[c] - mean[c]))
                    .sum::<f64>()
                    / n as f64;
                let got = sc.scatter[r * 2 + c];
                assert!(
                    (got - cov).abs() < 2e-3 * cov.abs().max(0.01),
                    "{r}{c}: {got} vs {cov}"
                );
            }
        }
        assert_eq!(sc.scatter[1], sc.scatter[2]);
    }
}
