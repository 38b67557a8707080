//! The parameters of an IHDR tree, with the defaults and their reasons.

use serde::{Deserialize, Serialize};

use super::leaf::LwrFit;
use crate::amnesic::Amnesic;
use crate::Error;

/// How a leaf turns its prototypes into an estimate (Procedure 2, steps 5-7).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum LeafModel {
    /// The output of the nearest prototype (eq. A.5), the rule of the older IHDR.
    NearestNeighbour,
    /// Locally weighted regression in the parent's discriminant subspace (eq. A.6), made
    /// affine and ridge-regularised (see `Leaf::predict`).
    Lwr,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IhdrParams {
    /// q: clusters per node, hence children per internal node; the discriminant subspace of
    /// a node has at most q - 1 dimensions (eq. A.4).
    pub q: usize,
    /// n_f: a leaf spawns children once it holds more than n_f prototypes (Procedure 1, step 8).
    pub n_f: usize,
    /// w_x of eq. A.1; w_y = 1 - w_x.
    pub w_x: f64,
    /// n_s of step 7: the sample size from which a covariance estimate is trusted fully.
    pub n_s: f64,
    /// rho^2 of step 7, the isotropic prior variance; `None` takes the mean variance of the
    /// node's prototypes in its subspace (trace of their total scatter / dimension).
    pub rho2: Option<f64>,
    /// A sample farther than this (in the units of eq. A.1) from every cluster of its leaf
    /// founds a new one while the leaf has fewer than q (cluster creation, see module docs).
    pub new_cluster_distance: f64,
    /// Incremental vector quantisation (thesis 4.3.1): a sample whose nearest prototype lies
    /// within `vq_radius * sigma_x` (in the parent's subspace) updates that prototype instead
    /// of adding one. 0 stores every sample.
    pub vq_radius: f64,
    /// With incremental vector quantisation, the new output replaces the merged prototype's
    /// instead of being averaged into it (thesis 4.3.1: "the old stored action value was
    /// replaced with the new imposed one"). Right for a teacher who corrects; averaging is
    /// right for noisy targets, hence the default.
    pub replace_outputs: bool,
    /// Find the inputs that matter (`split::subspace_directions`): axes of the inputs the
    /// output depends on, centre differences cleaned of the others, clusters below the root in
    /// the parent's subspace, merges relative to the root's subspace. Off: appendix A's
    /// centre differences alone (with the denoising), clusters and merges in the input space.
    pub relevance: bool,
    /// Strength of the shrinkage of noisy centre differences before step 6 (see
    /// `split::denoised_differences`); 0 follows appendix A literally.
    pub denoise: f64,
    pub leaf_model: LeafModel,
    /// N_q of Procedure 2: with fewer prototypes than this a leaf answers by nearest neighbour.
    pub n_q: usize,
    /// The local regression uses this many prototypes nearest to the query.
    pub lwr_neighbours: usize,
    /// h_T of the kernel K(d) = exp(-|d| / h), relative: h = h_T times the mean distance from
    /// the query to the leaf's prototypes.
    pub h_t: f64,
    /// Ridge on the slopes of the local regression, relative to the summed kernel weight
    /// times h^2 (scale free); the intercept is not penalised.
    pub ridge: f64,
    /// Amnesic schedule of every cluster and prototype update (eq. A.2, A.3).
    pub amnesic: Amnesic,
}

impl Default for IhdrParams {
    fn default() -> Self {
        IhdrParams {
            q: 4,
            n_f: 256,
            w_x: 0.5,
            n_s: 20.0,
            rho2: None,
            new_cluster_distance: 0.0,
            vq_radius: 0.01,
            replace_outputs: false,
            relevance: true,
            denoise: 3.0,
            leaf_model: LeafModel::Lwr,
            n_q: 8,
            lwr_neighbours: 64,
            h_t: 0.5,
            ridge: 1e-3,
            amnesic: Amnesic::default(),
        }
    }
}

impl IhdrParams {
    pub fn lwr_fit(&self) -> LwrFit {
        LwrFit {
            neighbours: self.lwr_neighbours,
            h_t: self.h_t,
            ridge: self.ridge,
        }
    }

    pub fn validate(&self) -> Result<(), Error> {
        let bad = |msg: String| Err(Error::InvalidParameter(msg));
        if self.q < 2 {
            return bad(format!("q must be at least 2, got {}", self.q));
        }
        if self.n_f < self.q {
            return bad(format!(
                "n_f must be at least q = {}, got {}",
                self.q, self.n_f
            ));
        }
        if !(self.w_x > 0.0 && self.w_x <= 1.0) {
            return bad(format!("w_x must lie in (0, 1], got {}", self.w_x));
        }
        let nonneg = [
            ("n_s", self.n_s),
            ("new_cluster_distance", self.new_cluster_distance),
            ("vq_radius", self.vq_radius),
            ("ridge", self.ridge),
            ("denoise", self.denoise),
        ];
        for (name, v) in nonneg {
            if !(v.is_finite() && v >= 0.0) {
                return bad(format!("{name} must be finite and >= 0, got {v}"));
            }
        }
        if self.lwr_neighbours < self.n_q.max(2) {
            return bad(format!(
                "lwr_neighbours must be at least max(n_q, 2) = {}, got {}",
                self.n_q.max(2),
                self.lwr_neighbours
            ));
        }
        if !(self.h_t.is_finite() && self.h_t > 0.0) {
            return bad(format!("h_t must be finite and > 0, got {}", self.h_t));
        }
        if let Some(r) = self.rho2 {
            if !(r.is_finite() && r > 0.0) {
                return bad(format!("rho2 must be finite and > 0, got {r}"));
            }
        }
        Amnesic::new(
            self.amnesic.n1,
            self.amnesic.n2,
            self.amnesic.b,
            self.amnesic.d,
        )?;
        Ok(())
    }
}
