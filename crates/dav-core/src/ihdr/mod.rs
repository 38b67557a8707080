//! IHDR: incremental hierarchical discriminant regression (thesis 3.5.3, appendix A).
//!
//! `Tree::add_pattern` is Procedure 1, `Tree::predict` Procedure 2, `Tree::select_leaf`
//! Procedure 3. Where the appendix is silent or where this code deviates, it says so:
//!
//! * Cluster creation (left open by appendix A): as in Hwang & Weng's IHDR, a sample founds a
//!   new cluster of its leaf while the leaf has fewer than q clusters and the sample lies
//!   farther than `new_cluster_distance` (eq. A.1 units) from all of them; otherwise it updates
//!   the nearest (A.3).
//! * sigma_x and sigma_y of eq. A.1 are the root-mean-square distances of x and y to their
//!   amnesic means over the whole stream.
//! * Step 6-7 (subspace, Gamma, W) are computed when a leaf spawns, see `Split::from_leaf`.
//! * A spawn's children are the clusters that receive at least one prototype; a spawn that
//!   would send every prototype to one child is put off by n_f / 2 samples.
//! * A child's clusters start from its prototypes, replayed in arrival order.
//! * Prototypes carry their projection on the parent's subspace, computed once (the parent is
//!   frozen), so retrieval projects only the query.
//! * Incremental vector quantisation (thesis 4.3.1) merges a sample into its nearest prototype
//!   when closer than `vq_radius * sigma_x`; leaves answer with an affine, ridge-regularised
//!   LWR (`Prototypes::predict_lwr`) and by nearest neighbour below N_q prototypes (the
//!   printed "|P'_c| = N_q" of step 5 read as "<").
//! * The nearest prototype of eq. A.5 and the primed contexts are measured in the input space,
//!   as A.5 prints it: in the parent's q - 1 dimensional subspace, contexts that call for
//!   different actions fall together (a navigator tree matching there lasted about half as
//!   long in `corridor-obstacles` as one matching in the input space). The local regression
//!   (A.6) and the merge test of vector quantisation work in the subspace: merging in the
//!   input space keeps every sample of a stream with irrelevant noisy inputs (100,000
//!   prototypes of 100,000 on 100d-cross, at twice the time per sample).
//! * Layout for trees larger than the cache: a split's decision rule (basis, offset, the
//!   children's discriminants) is one allocation, and the local regression asks for its
//!   prototypes' arrays before reading them, so that one level or one leaf costs about one
//!   memory latency, not one per vector. `vq_radius = 0` skips the merge search.
//! * With `relevance` (the default; without it, appendix A's subspaces, as the chapter-5
//!   navigator was tuned on), three deviations for inputs that do not matter (issue 17):
//!   - a node's subspace adds the axes of the inputs whose spread differs between output
//!     slices of its prototypes (sliced average variance estimation: the cross function's
//!     y-clusters share their x-centres) and inherits its parent's; centre differences that
//!     lie in inputs the output does not depend on are dropped or cut
//!     (`split::subspace_directions`);
//!   - below the root, the input part of a cluster distance (A.1) is measured in the
//!     parent's subspace, so that irrelevant inputs do not decide the clusters; once the root
//!     has split, the merge radius is relative to the spread in the root's subspace, not to
//!     sigma_x, which wide irrelevant inputs inflate;
//!   - an averaging merge (not `replace_outputs`) also needs the outputs within sigma_y: a
//!     sample near a prototype in the subspace whose output differs by more reveals a
//!     direction the subspace lacks, and averaging would hide it and keep the leaf from
//!     growing to find it.

mod leaf;
mod params;
mod split;

pub use leaf::{LwrFit, Prototypes};
pub use params::{IhdrParams, LeafModel};
pub use split::{Cluster, Split};

use serde::{Deserialize, Serialize};

use crate::amnesic::{AmnesicMean, AmnesicScalar};
use crate::linalg::dist2;
use crate::Error;
use split::{nearest_cluster, Scales};

#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum Kind {
    Leaf { protos: Prototypes, retry_at: usize },
    Internal { split: Split, children: Vec<usize> },
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Node {
    pub clusters: Vec<Cluster>,
    pub kind: Kind,
    pub depth: usize,
}

/// One primed context: a stored prototype of the matched leaf (thesis eq. 3.2).
#[derive(Clone, Debug, PartialEq)]
pub struct Primed {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub distance: f64,
    pub count: u64,
    pub id: u64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TreeStats {
    pub depth: usize,
    pub nodes: usize,
    pub leaves: usize,
    pub prototypes: usize,
    pub samples: u64,
    pub bytes: usize,
}

/// The layout of [`Tree::to_bytes`]; raised whenever a serialised field changes, so that a
/// file of another layout is refused by its number instead of misread.
pub const FORMAT_VERSION: u32 = 3;

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Tree {
    pub params: IhdrParams,
    pub dim_x: usize,
    pub dim_y: usize,
    pub nodes: Vec<Node>,
    mean_x: AmnesicMean,
    mean_y: AmnesicMean,
    spread_x: AmnesicScalar,
    spread_y: AmnesicScalar,
    samples: u64,
    next_id: u64,
}

/// The leaf a query reaches, with the query's projection on that leaf's parent subspace.
struct Reached {
    leaf: usize,
    parent: Option<usize>,
    u: Vec<f64>,
}

impl Tree {
    pub fn new(dim_x: usize, dim_y: usize, params: IhdrParams) -> Result<Self, Error> {
        params.validate()?;
        if dim_x == 0 || dim_y == 0 {
            return Err(Error::InvalidParameter(format!(
                "input and output dimensions must be positive, got {dim_x} and {dim_y}"
            )));
        }
        let root = Node {
            clusters: Vec::new(),
            kind: Kind::Leaf {
                protos: Prototypes::new(dim_x, dim_y, 0),
                retry_at: 0,
            },
            depth: 0,
        };
        Ok(Tree {
            params,
            dim_x,
            dim_y,
            nodes: vec![root],
            mean_x: AmnesicMean::new(dim_x),
            mean_y: AmnesicMean::new(dim_y),
            spread_x: AmnesicScalar::default(),
            spread_y: AmnesicScalar::default(),
            samples: 0,
            next_id: 0,
        })
    }

    pub fn samples(&self) -> u64 {
        self.samples
    }

    fn check(&self, what: &str, v: &[f64], dim: usize) -> Result<(), Error> {
        if v.len() != dim {
            return Err(Error::Shape(format!(
                "{what} has {} values, expected {dim}",
                v.len()
            )));
        }
        if let Some(i) = v.iter().position(|e| !e.is_finite()) {
            return Err(Error::NonFinite(format!("{what}[{i}] = {}", v[i])));
        }
        Ok(())
    }

    fn scales(&self) -> Scales {
        let floor = |s: f64| if s > 0.0 { s } else { 1.0 };
        Scales {
            in_subspace: self.params.relevance,
            w_x: self.params.w_x,
            sigma_x: floor(self.spread_x.value.sqrt()),
            sigma_y: floor(self.spread_y.value.sqrt()),
        }
    }

    /// Procedure 3: descend by the discriminants l_i to a leaf.
    fn select_leaf(&self, x: &[f64]) -> Reached {
        let mut id = 0;
        let mut parent = None;
        let mut u = Vec::new();
        let mut scratch = Vec::new();
        while let Kind::Internal { split, children } = &self.nodes[id].kind {
            split.project(x, &mut u);
            parent = Some(id);
            id = children[split.choose(&u, &mut scratch)];
        }
        Reached {
            leaf: id,
            parent,
            u,
        }
    }

    /// Procedure 1 (AddPattern). Bad input is an error and leaves the tree unchanged.
    pub fn add_pattern(&mut self, x: &[f64], y: &[f64]) -> Result<(), Error> {
        self.check("x", x, self.dim_x)?;
        self.check("y", y, self.dim_y)?;
        self.learn(x, y);
        Ok(())
    }

    /// AddPattern for a whole batch, validated as a whole before any of it is learned.
    pub fn add_patterns(&mut self, xs: &[f64], ys: &[f64]) -> Result<(), Error> {
        self.add_patterns_checked(xs, ys)?;
        for (x, y) in xs.chunks(self.dim_x).zip(ys.chunks(self.dim_y)) {
            self.learn(x, y);
        }
        Ok(())
    }

    fn add_patterns_checked(&self, xs: &[f64], ys: &[f64]) -> Result<(), Error> {
        let n = xs.len() / self.dim_x;
        if xs.len() != n * self.dim_x || ys.len() != n * self.dim_y {
            return Err(Error::Shape(format!(
                "{} input values (dimension {}) do not pair with {} output values (dimension {})",
                xs.len(),
                self.dim_x,
                ys.len(),
                self.dim_y
            )));
        }
        for (name, data, dim) in [("x", xs, self.dim_x), ("y", ys, self.dim_y)] {
            if let Some(p) = data.iter().position(|e| !e.is_finite()) {
                return Err(Error::NonFinite(format!(
                    "{name} row {} column {} = {}",
                    p / dim,
                    p % dim,
                    data[p]
                )));
            }
        }
        Ok(())
    }

    /// Progressive validation: for each sample, predict it, then learn it (AddPattern), as a
    /// robot that performs while it learns. Validated as a whole first, like `add_patterns`.
    pub fn predict_then_learn(
        &mut self,
        xs: &[f64],
        ys: &[f64],
        out: &mut [f64],
    ) -> Result<(), Error> {
        self.add_patterns_checked(xs, ys)?;
        let (dx, dy) = (self.dim_x, self.dim_y);
        for (i, o) in out.chunks_mut(dy).enumerate() {
            let (x, y) = (&xs[i * dx..(i + 1) * dx], &ys[i * dy..(i + 1) * dy]);
            let reached = self.select_leaf(x); // the frozen splits: one descent serves both
            self.predict_reached(x, &reached, o);
            self.learn_reached(x, y, reached);
        }
        Ok(())
    }

    fn learn(&mut self, x: &[f64], y: &[f64]) {
        let reached = self.select_leaf(x);
        self.learn_reached(x, y, reached);
    }

    /// AddPattern for a sample whose leaf is known (`select_leaf` depends only on the splits,
    /// which learning a sample does not change before its leaf is updated).
    fn learn_reached(&mut self, x: &[f64], y: &[f64], reached: Reached) {
        let sched = self.params.amnesic;
        self.samples += 1;
        self.mean_x.update(x, &sched);
        self.mean_y.update(y, &sched);
        self.spread_x.update(dist2(x, &self.mean_x.mean), &sched);
        self.spread_y.update(dist2(y, &self.mean_y.mean), &sched);
        let scales = self.scales();
        let merge_scale = self.merge_scale(scales);
        let Reached { leaf, u, .. } = reached;
        let p = &self.params;
        let node = &mut self.nodes[leaf];
        // Steps 3-4: the nearest cluster, or a new one (see module docs).
        match nearest_cluster(&node.clusters, x, &u, y, scales) {
            Some((m, dist)) if node.clusters.len() >= p.q || dist <= p.new_cluster_distance => {
                node.clusters[m].update(x, &u, y, &sched)
            }
            _ => node.clusters.push(Cluster::new(x, &u, y)),
        }
        // Step 2 with incremental vector quantisation.
        let Kind::Leaf { protos, retry_at } = &mut node.kind else {
            unreachable!()
        };
        let radius = p.vq_radius * merge_scale;
        // An averaging merge also needs outputs within sigma_y: a sample near a prototype in
        // the subspace whose output differs by more shows a direction the subspace lacks, and
        // averaging the two would hide it (and keep the leaf from ever growing to find it).
        let alike = |protos: &Prototypes, i: usize| {
            p.replace_outputs
                || !p.relevance
                || dist2(y, protos.y(i)) <= scales.sigma_y * scales.sigma_y
        };
        let near = if radius > 0.0 {
            protos.nearest_projected(x, &u)
        } else {
            None // vq_radius = 0 stores every sample: no search
        };
        match near {
            Some((i, d2)) if d2 <= radius * radius && alike(protos, i) => {
                protos.merge(i, x, y, &u, &sched, p.replace_outputs)
            }
            _ => {
                protos.push(x, y, &u, 1, self.next_id);
                self.next_id += 1;
            }
        }
        // Step 8: spawn.
        if protos.len() > p.n_f && protos.len() >= *retry_at {
            self.spawn(leaf, scales);
        }
    }

    /// The length the merge radius is relative to: sigma_x until the root splits, then the
    /// spread of the input in the root's subspace, the inputs that matter as the tree first
    /// found them; inputs that do not matter, however wide, then do not coarsen the merges.
    fn merge_scale(&self, scales: Scales) -> f64 {
        match &self.nodes[0].kind {
            Kind::Internal { split, .. } if self.params.relevance && split.spread > 0.0 => {
                split.spread
            }
            _ => scales.sigma_x,
        }
    }

    /// Steps 8-9: the leaf becomes an internal node with one child per populated cluster.
    fn spawn(&mut self, id: usize, scales: Scales) {
        let node = &self.nodes[id];
        let Kind::Leaf { protos, .. } = &node.kind else {
            return;
        };
        let put_off = |tree: &mut Tree| {
            if let Kind::Leaf { protos, retry_at } = &mut tree.nodes[id].kind {
                *retry_at = protos.len() + tree.params.n_f / 2;
            }
        };
        if node.clusters.len() < 2 {
            return put_off(self);
        }
        let inherited = self.parent_of(id).map_or(&[][..], |s| &s.axes[..]);
        let Some(mut split) =
            Split::from_leaf(&node.clusters, protos, scales, &self.params, inherited)
        else {
            return put_off(self);
        };
        let q = node.clusters.len();
        let mut groups: Vec<Prototypes> = (0..q)
            .map(|_| Prototypes::new(self.dim_x, self.dim_y, split.k))
            .collect();
        let mut u = Vec::new();
        let mut scratch = Vec::new();
        for i in 0..protos.len() {
            split.project(protos.x(i), &mut u);
            let c = split.choose(&u, &mut scratch);
            groups[c].push(protos.x(i), protos.y(i), &u, protos.count[i], protos.id[i]);
        }
        if groups.iter().filter(|g| !g.is_empty()).count() < 2 {
            return put_off(self);
        }
        for i in (0..q).rev() {
            if groups[i].is_empty() {
                split.remove_child(i);
                groups.remove(i);
            }
        }
        let depth = node.depth + 1;
        let mut children = Vec::with_capacity(groups.len());
        for g in groups {
            let mut clusters: Vec<Cluster> = Vec::new();
            for i in 0..g.len() {
                match nearest_cluster(&clusters, g.x(i), g.u(i), g.y(i), scales) {
                    Some((m, dist))
                        if clusters.len() >= self.params.q
                            || dist <= self.params.new_cluster_distance =>
                    {
                        clusters[m].update(g.x(i), g.u(i), g.y(i), &self.params.amnesic)
                    }
                    _ => clusters.push(Cluster::new(g.x(i), g.u(i), g.y(i))),
                }
            }
            children.push(self.nodes.len());
            self.nodes.push(Node {
                clusters,
                kind: Kind::Leaf {
                    protos: g,
                    retry_at: 0,
                },
                depth,
            });
        }
        self.nodes[id].kind = Kind::Internal { split, children };
    }

    /// The split of the node whose child `id` is.
    fn parent_of(&self, id: usize) -> Option<&Split> {
        self.nodes.iter().find_map(|n| match &n.kind {
            Kind::Internal { split, children } if children.contains(&id) => Some(split),
            _ => None,
        })
    }

    fn leaf_protos(&self, id: usize) -> &Prototypes {
        match &self.nodes[id].kind {
            Kind::Leaf { protos, .. } => protos,
            Kind::Internal { .. } => unreachable!("select_leaf ends at a leaf"),
        }
    }

    /// The leaf's prototypes followed by those of its sibling leaves, all projected on the
    /// parent's subspace: the data of the local regression.
    fn neighbourhood(&self, leaf: usize, parent: Option<usize>) -> Vec<&Prototypes> {
        let mut sets = vec![self.leaf_protos(leaf)];
        if let Some(Kind::Internal { children, .. }) = parent.map(|p| &self.nodes[p].kind) {
            for &c in children.iter().filter(|&&c| c != leaf) {
                if let Kind::Leaf { protos, .. } = &self.nodes[c].kind {
                    sets.push(protos);
                }
            }
        }
        sets
    }

    /// Procedure 2 (Retrieval). An empty tree predicts zeros.
    pub fn predict(&self, x: &[f64], out: &mut [f64]) -> Result<(), Error> {
        self.check("x", x, self.dim_x)?;
        if out.len() != self.dim_y {
            return Err(Error::Shape(format!(
                "output buffer has {} values, expected {}",
                out.len(),
                self.dim_y
            )));
        }
        self.predict_unchecked(x, out);
        Ok(())
    }

    fn predict_unchecked(&self, x: &[f64], out: &mut [f64]) {
        self.predict_reached(x, &self.select_leaf(x), out);
    }

    fn predict_reached(&self, x: &[f64], reached: &Reached, out: &mut [f64]) {
        out.iter_mut().for_each(|o| *o = 0.0);
        let Reached { leaf, parent, u } = reached;
        let (leaf, parent) = (*leaf, *parent);
        let protos = self.leaf_protos(leaf);
        let p = &self.params;
        let lwr = p.leaf_model == LeafModel::Lwr && protos.dim_u > 0 && protos.len() >= p.n_q;
        if !(lwr
            && Prototypes::predict_lwr(&self.neighbourhood(leaf, parent), u, &p.lwr_fit(), out))
        {
            protos.predict_nearest(x, out);
        }
    }

    /// The k best-matching prototypes of the leaf x reaches, nearest first (eq. 3.2, R: L -> 2^P),
    /// by their distance to x in the input space (eq. A.5).
    pub fn retrieve(&self, x: &[f64], k: usize) -> Result<Vec<Primed>, Error> {
        self.check("x", x, self.dim_x)?;
        let protos = self.leaf_protos(self.select_leaf(x).leaf);
        let mut order: Vec<(usize, f64)> = (0..protos.len())
            .map(|i| (i, protos.dist2_to(i, x)))
            .collect();
        order.sort_by(|a, b| a.1.total_cmp(&b.1));
        Ok(order
            .into_iter()
            .take(k)
            .map(|(i, d2)| Primed {
                x: protos.x(i).to_vec(),
                y: protos.y(i).to_vec(),
                distance: d2.sqrt(),
                count: protos.count[i],
                id: protos.id[i],
            })
            .collect())
    }

    pub fn stats(&self) -> TreeStats {
        let f = std::mem::size_of::<f64>();
        let mut s = TreeStats {
            depth: 0,
            nodes: self.nodes.len(),
            leaves: 0,
            prototypes: 0,
            samples: self.samples,
            bytes: 0,
        };
        for n in &self.nodes {
            s.depth = s.depth.max(n.depth);
            s.bytes += std::mem::size_of::<Node>()
                + n.clusters
                    .iter()
                    .map(|c| (c.x.len() + c.y.len()) * f)
                    .sum::<usize>();
            match &n.kind {
                Kind::Leaf { protos, .. } => {
                    s.leaves += 1;
                    s.prototypes += protos.len();
                    s.bytes += (protos.x.len() + protos.y.len() + protos.u.len()) * f
                        + (protos.count.len() + protos.id.len()) * 8;
                }
                Kind::Internal { split, .. } => {
                    s.bytes += (split.center.len() + split.rule.len()) * f;
                }
            }
        }
        s
    }

    pub fn to_bytes(&self) -> Result<Vec<u8>, Error> {
        postcard::to_stdvec(self).map_err(|e| Error::Format(e.to_string()))
    }

    pub fn from_bytes(bytes: &[u8]) -> Result<Self, Error> {
        let tree: Tree = postcard::from_bytes(bytes).map_err(|e| {
            Error::Format(format!(
                "not an IHDR tree of this version of Dav ({e}); trees saved before \
                 prototypes had ids must be retrained"
            ))
        })?;
        tree.params.validate()?;
        tree.check_structure()?;
        Ok(tree)
    }

    /// Checks what decoding cannot: every vector has its dimension, every child index points
    /// forward to an existing node (so the tree has no cycle), every split has a child per
    /// class. A tree that passes cannot index out of bounds when used.
    pub fn check_structure(&self) -> Result<(), Error> {
        let (dx, dy) = (self.dim_x, self.dim_y);
        let fail = |i: usize, what: &str| {
            Err(Error::Format(format!(
                "inconsistent IHDR tree: node {i}: {what}"
            )))
        };
        if dx == 0 || dy == 0 || self.nodes.is_empty() {
            return Err(Error::Format("inconsistent IHDR tree: empty".into()));
        }
        if self.mean_x.mean.len() != dx || self.mean_y.mean.len() != dy {
            return Err(Error::Format(
                "inconsistent IHDR tree: input or output means".into(),
            ));
        }
        for (i, node) in self.nodes.iter().enumerate() {
            if node
                .clusters
                .iter()
                .any(|c| c.x.len() != dx || c.y.len() != dy)
            {
                return fail(i, "a cluster of the wrong dimension");
            }
            match &node.kind {
                Kind::Leaf { protos, .. } => {
                    let n = protos.count.len();
                    let ok = protos.dim_x == dx
                        && protos.dim_y == dy
                        && protos.x.len() == n * dx
                        && protos.y.len() == n * dy
                        && protos.u.len() == n * protos.dim_u
                        && protos.id.len() == n;
                    if !ok {
                        return fail(i, "prototypes of the wrong sizes");
                    }
                }
                Kind::Internal { split, children } => {
                    let k = split.k;
                    let m = children.len();
                    let ok = m > 0
                        && split.center.len() == dx
                        && split.rule.len() == Split::rule_len(k, dx, m);
                    if !ok {
                        return fail(i, "a split of the wrong sizes");
                    }
                    if children.iter().any(|&c| c <= i || c >= self.nodes.len()) {
                        return fail(i, "a child index out of order or out of range");
                    }
                    let projected = |c: usize| match &self.nodes[c].kind {
                        Kind::Leaf { protos, .. } => protos.dim_u == k,
                        Kind::Internal { .. } => true,
                    };
                    if !children.iter().all(|&c| projected(c)) {
                        return fail(i, "a child leaf not projected on the split's subspace");
                    }
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::dot;

    /// A deterministic stream on [-1, 1]^2 with y = x0 * x1 (a Weyl sequence, no RNG needed).
    fn stream(n: usize) -> (Vec<f64>, Vec<f64>) {
        let mut xs = Vec::with_capacity(2 * n);
        let mut ys = Vec::with_capacity(n);
        for i in 0..n {
            let a = 2.0 * ((i as f64) * 0.618_033_988_75).fract() - 1.0;
            let b = 2.0 * ((i as f64) * 0.414_213_562_37).fract() - 1.0;
            xs.extend([a, b]);
            ys.push(a * b);
        }
        (xs, ys)
    }

    fn grown(n: usize) -> Tree {
        let mut t = Tree::new(
            2,
            1,
            IhdrParams {
                n_f: 32,
                ..Default::default()
            },
        )
        .unwrap();
        let (xs, ys) = stream(n);
        t.add_patterns(&xs, &ys).unwrap();
        t
    }

    #[test]
    fn removing_a_child_keeps_the_others_discriminants() {
        let t = grown(2000);
        let Kind::Internal { split, .. } = &t.nodes[0].kind else {
            panic!("the root must have split")
        };
        let m = split.children();
        assert!(m >= 2);
        let mut fewer = split.clone();
        fewer.remove_child(0);
        assert_eq!(fewer.children(), m - 1);
        assert_eq!(fewer.rule.len(), Split::rule_len(split.k, 2, m - 1));
        for i in 1..m {
            assert_eq!(fewer.mean(i - 1), split.mean(i));
            assert_eq!(fewer.chol(i - 1), split.chol(i));
            assert_eq!(fewer.log_det(i - 1), split.log_det(i));
        }
        assert_eq!(
            (fewer.basis(), fewer.offset()),
            (split.basis(), split.offset())
        );
    }

    #[test]
    fn vq_radius_zero_keeps_even_a_repeated_sample() {
        let params = IhdrParams {
            vq_radius: 0.0,
            ..Default::default()
        };
        let mut t = Tree::new(2, 1, params).unwrap();
        for _ in 0..3 {
            t.add_pattern(&[0.5, -0.5], &[1.0]).unwrap();
        }
        assert_eq!(t.stats().prototypes, 3);
    }

    #[test]
    fn a_decoded_tree_whose_structure_is_inconsistent_is_refused() {
        let t = grown(2000);
        assert!(t.nodes.len() > 1, "the tree must have split");
        assert!(Tree::from_bytes(&t.to_bytes().unwrap()).is_ok());
        let mut cycle = t.clone();
        if let Kind::Internal { children, .. } = &mut cycle.nodes[0].kind {
            children[0] = 0; // the root its own child: a descent would never end
        }
        let e = Tree::from_bytes(&cycle.to_bytes().unwrap()).unwrap_err();
        assert!(e.to_string().contains("node 0: a child index"), "{e}");
        let mut short = t.clone();
        short.nodes.last_mut().unwrap().clusters[0].x.pop();
        let e = Tree::from_bytes(&short.to_bytes().unwrap()).unwrap_err();
        assert!(e.to_string().contains("wrong dimension"), "{e}");
        let mut protos = t.clone();
        let leaf = protos
            .nodes
            .iter_mut()
            .find(|n| matches!(n.kind, Kind::Leaf { .. }))
            .unwrap();
        if let Kind::Leaf { protos, .. } = &mut leaf.kind {
            protos.id.push(99);
        }
        let e = Tree::from_bytes(&protos.to_bytes().unwrap()).unwrap_err();
        assert!(
            e.to_string().contains("prototypes of the wrong sizes"),
            "{e}"
        );
    }

    #[test]
    fn a_bad_row_anywhere_leaves_the_tree_unchanged() {
        let mut t = grown(2000);
        let before = t.to_bytes().unwrap();
        let (mut xs, ys) = stream(10);
        xs[13] = f64::NAN;
        let e = t.add_patterns(&xs, &ys).unwrap_err();
        assert!(e.to_string().contains("x row 6"), "{e}");
        assert!(t.add_patterns(&xs[..5], &ys).is_err());
        assert_eq!(t.to_bytes().unwrap(), before);
    }

    #[test]
    fn bytes_round_trip() {
        let t = grown(1000);
        let back = Tree::from_bytes(&t.to_bytes().unwrap()).unwrap();
        assert_eq!(back.to_bytes().unwrap(), t.to_bytes().unwrap());
        assert_eq!(back.stats(), t.stats());
        assert!(Tree::from_bytes(&[1, 2, 3]).is_err());
    }

    #[test]
    fn every_split_has_an_orthonormal_basis_and_every_sample_is_kept() {
        let t = grown(5000);
        let mut counted = 0;
        for node in &t.nodes {
            match &node.kind {
                Kind::Internal { split, children } => {
                    let d = split.center.len();
                    for r in 0..split.k {
                        for c in 0..split.k {
                            let g = dot(
                                &split.basis()[r * d..(r + 1) * d],
                                &split.basis()[c * d..(c + 1) * d],
                            );
                            assert!((g - if r == c { 1.0 } else { 0.0 }).abs() < 1e-9);
                        }
                    }
                    assert!(children.len() >= 2 && children.len() == split.children());
                }
                Kind::Leaf { protos, .. } => counted += protos.count.iter().sum::<u64>(),
            }
        }
        assert_eq!(counted, 5000);
        assert!(t.stats().depth >= 3);
    }

    #[test]
    fn prototype_ids_are_unique_and_survive_spawns() {
        let t = grown(5000);
        let mut ids: Vec<u64> = Vec::new();
        for node in &t.nodes {
            if let Kind::Leaf { protos, .. } = &node.kind {
                assert_eq!(protos.id.len(), protos.len());
                ids.extend(&protos.id);
            }
        }
        let n = ids.len();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), n, "duplicate prototype ids");
        // Every id was handed out once, in order: 0..next_id covers exactly the stored ones.
        assert_eq!(*ids.last().unwrap() + 1, t.next_id);
        assert_eq!(t.next_id as usize, n);
        // The prototype a query retrieves keeps its id while the tree grows and splits.
        let mut u = grown(20);
        let first = u.retrieve(&[0.3, -0.2], 1).unwrap()[0].clone();
        let (xs, ys) = stream(3000);
        u.add_patterns(&xs[40..], &ys[20..]).unwrap();
        let found = u.nodes.iter().any(|node| match &node.kind {
            Kind::Leaf { protos, .. } => (0..protos.len())
                .any(|i| protos.id[i] == first.id && protos.x(i) == first.x.as_slice()),
            _ => false,
        });
        assert!(found, "prototype {} lost", first.id);
    }

    #[test]
    fn replace_outputs_overrides_the_stored_action() {
        let params = |replace_outputs| IhdrParams {
            vq_radius: 0.1,
            replace_outputs,
            ..Default::default()
        };
        for (replace, expected) in [(true, 1.2), (false, 0.5 * (1.0 + 1.2))] {
            let mut t = Tree::new(1, 1, params(replace)).unwrap();
            for (x, y) in [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.001, 1.2)] {
                t.add_pattern(&[x], &[y]).unwrap();
            }
            let p = t.retrieve(&[0.0], 5).unwrap();
            assert_eq!(p.len(), 3, "the last sample must merge");
            assert!(
                (p[0].y[0] - expected).abs() < 1e-12,
                "{replace}: {}",
                p[0].y[0]
            );
        }
    }

    #[test]
    fn the_root_finds_the_one_input_an_even_function_depends_on() {
        // y = exp(-10 x0^2) of x0 alone; x1..x20 as wide as x0 and irrelevant (Weyl sequences
        // of the square roots of the primes): the y-clusters share their x-centres, so only
        // the spread of x0 tells the slices apart.
        let primes = [
            2.0f64, 3., 5., 7., 11., 13., 17., 19., 23., 29., 31., 37., 41., 43., 47., 53., 59.,
            61., 67., 71., 73.,
        ]; // fmt: skip
        let mut t = Tree::new(21, 1, IhdrParams::default()).unwrap();
        for i in 0..600 {
            let x: Vec<f64> = primes
                .iter()
                .map(|p| 2.0 * ((i as f64 + 0.5) * p.sqrt()).fract() - 1.0)
                .collect();
            t.add_pattern(&x, &[(-10.0 * x[0] * x[0]).exp()]).unwrap();
        }
        let Kind::Internal { split, .. } = &t.nodes[0].kind else {
            panic!("the root must have split")
        };
        assert_eq!(split.axes, vec![0]);
        let d = t.dim_x;
        for r in 0..split.k {
            let row = &split.basis()[r * d..(r + 1) * d];
            let off: f64 = row[1..].iter().map(|v| v * v).sum();
            assert!(off < 1e-12, "row {r} leans on irrelevant inputs: {off}");
        }
    }

    #[test]
    fn an_averaging_merge_needs_outputs_within_sigma_y() {
        for (replace, kept) in [(false, 4), (true, 3)] {
            let params = IhdrParams {
                vq_radius: 0.1,
                replace_outputs: replace,
                ..Default::default()
            };
            let mut t = Tree::new(1, 1, params).unwrap();
            // sigma_y of this stream is about 3: an output 6 away from its neighbour's is
            // kept apart by averaging (a direction the inputs do not show), replaced by a teacher
            for (x, y) in [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.001, 7.0)] {
                t.add_pattern(&[x], &[y]).unwrap();
            }
            assert_eq!(
                t.retrieve(&[0.0], 5).unwrap().len(),
                kept,
                "replace {replace}"
            );
        }
    }

    /// Solves A z = b by Gaussian elimination with partial pivoting; returns (z, ln |det A|).
    fn gauss(mut a: Vec<f64>, mut b: Vec<f64>, n: usize) -> (Vec<f64>, f64) {
        let mut log_det = 0.0;
        for col in 0..n {
            let piv = (col..n)
                .max_by(|&i, &j| a[i * n + col].abs().total_cmp(&a[j * n + col].abs()))
                .unwrap();
            for c in 0..n {
                a.swap(col * n + c, piv * n + c);
            }
            b.swap(col, piv);
            log_det += a[col * n + col].abs().ln();
            for r in (col + 1)..n {
                let f = a[r * n + col] / a[col * n + col];
                for c in col..n {
                    a[r * n + c] -= f * a[col * n + c];
                }
                b[r] -= f * b[col];
            }
        }
        for r in (0..n).rev() {
            let s: f64 = ((r + 1)..n).map(|c| a[r * n + c] * b[c]).sum();
            b[r] = (b[r] - s) / a[r * n + r];
        }
        (b, log_det)
    }

    #[test]
    fn discriminants_match_an_independent_evaluation_of_eq_3_10() {
        let t = grown(3000);
        let mut scratch = Vec::new();
        let mut checked = 0;
        for node in &t.nodes {
            if let Kind::Internal { split, .. } = &node.kind {
                let k = split.k;
                for i in 0..split.children() {
                    let l = split.chol(i);
                    let w: Vec<f64> = (0..k * k)
                        .map(|rc| {
                            (0..k)
                                .map(|m| l[(rc / k) * k + m] * l[(rc % k) * k + m])
                                .sum()
                        })
                        .collect();
                    let u: Vec<f64> = (0..k)
                        .map(|j| split.mean(i)[j] + 0.3 * (j as f64 + 1.0))
                        .collect();
                    let dev: Vec<f64> = u.iter().zip(split.mean(i)).map(|(a, b)| a - b).collect();
                    let (z, log_det) = gauss(w, dev.clone(), k);
                    let want = 0.5 * dot(&dev, &z) + 0.5 * log_det;
                    let got = split.discriminant(i, &u, &mut scratch);
                    assert!(
                        (got - want).abs() < 1e-9 * want.abs().max(1.0),
                        "{got} vs {want}"
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 10);
    }
}
