//! Trees of revolute joints in Denavit-Hartenberg form (thesis 2.2-2.3).
//!
//! Link i hangs from link `parent(i)` (or from the tree's root frame) through a fixed `mount`,
//! which gives the frame i-1 whose z axis joint i turns about; then the standard D-H transform
//! A_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i) gives link i's frame. A serial chain is the tree
//! whose parents are 0, 1, ..., n-2 with identity mounts; the branches of Dav's upper body (both
//! arms and the neck on the torso) are fixed mounts on the torso's last link.
//!
//! Computed here, in the root frame: every link's frame (eq. 2.10), the geometric Jacobian of a
//! point on a link (eq. 2.15), the Lagrange-Euler terms of D(q) q'' + C(q, q') q' + g(q) = tau
//! (eqs. 2.16-2.18) from the Jacobians of each link's centre of mass, and the same torques by
//! recursive Newton-Euler in O(n). C is the factorisation
//!
//!   C = sum_l m_l Jv_l^T Jv_l' + Jw_l^T I_l Jw_l' + Jw_l^T S(w_l) I_l Jw_l,
//!
//! (I_l the link's inertia about its centre in root axes, w_l its angular velocity), for which
//! D' - 2C is skew-symmetric: the property passivity-based controllers rely on.

use super::spatial::{add, cross, dot, mat_vec, mul_mat, scale, sub, transpose, Mat3, Pose, Vec3};
use crate::Error;

/// One link: where it hangs, its D-H row, and its inertial parameters.
#[derive(Clone, Debug)]
pub struct Link {
    /// The link it hangs from; `None` for a link on the root frame.
    pub parent: Option<usize>,
    /// From the parent's frame (or the root) to the frame whose z axis the joint turns about.
    pub mount: Pose,
    pub a: f64,
    pub alpha: f64,
    pub d: f64,
    pub mass: f64,
    /// Centre of mass in the link's own frame.
    pub com: Vec3,
    /// Inertia tensor about the centre of mass, in the link's own axes.
    pub inertia: Mat3,
}

/// The kinematic state at one configuration: every joint's axis frame and link frame.
#[derive(Clone, Debug)]
pub struct Frames {
    /// Frame i-1 of joint i (its z axis is the joint axis), in the root frame.
    pub axis: Vec<Pose>,
    /// Link i's frame, in the root frame.
    pub link: Vec<Pose>,
}

#[derive(Clone, Debug)]
pub struct Tree {
    links: Vec<Link>,
    gravity: Vec3,
    /// Each link's ancestors and itself, root first.
    ancestors: Vec<Vec<usize>>,
}

impl Tree {
    /// A tree of `links`, each parent listed before its children, under `gravity` (m/s^2).
    pub fn new(links: Vec<Link>, gravity: Vec3) -> Result<Self, Error> {
        if links.is_empty() {
            return Err(Error::InvalidParameter(
                "a tree needs at least one link".into(),
            ));
        }
        let mut ancestors: Vec<Vec<usize>> = Vec::with_capacity(links.len());
        for (i, link) in links.iter().enumerate() {
            let mut chain = match link.parent {
                Some(p) if p >= i => {
                    return Err(Error::InvalidParameter(format!(
                        "link {i} hangs from link {p}, which is not listed before it"
                    )))
                }
                Some(p) => ancestors[p].clone(),
                None => Vec::new(),
            };
            chain.push(i);
            ancestors.push(chain);
            let finite = [link.a, link.alpha, link.d, link.mass]
                .iter()
                .chain(link.com.iter())
                .chain(link.inertia.iter().flatten())
                .all(|v| v.is_finite());
            if !finite || link.mass < 0.0 {
                return Err(Error::InvalidParameter(format!(
                    "link {i} needs finite parameters and a mass >= 0"
                )));
            }
        }
        Ok(Tree {
            links,
            gravity,
            ancestors,
        })
    }

    pub fn n(&self) -> usize {
        self.links.len()
    }

    pub fn links(&self) -> &[Link] {
        &self.links
    }

    fn check(&self, what: &str, v: &[f64]) -> Result<(), Error> {
        if v.len() != self.n() {
            return Err(Error::Shape(format!(
                "{what} needs {} values, got {}",
                self.n(),
                v.len()
            )));
        }
        if !v.iter().all(|x| x.is_finite()) {
            return Err(Error::NonFinite(format!(
                "{what} holds a value that is not finite"
            )));
        }
        Ok(())
    }

    /// Every joint's axis frame and every link's frame at `q` (eq. 2.10, link by link).
    pub fn frames(&self, q: &[f64]) -> Result<Frames, Error> {
        self.check("q", q)?;
        let mut out = Frames {
            axis: Vec::with_capacity(self.n()),
            link: Vec::with_capacity(self.n()),
        };
        for (link, &theta) in self.links.iter().zip(q) {
            let axis = match link.parent {
                Some(p) => out.link[p].compose(&link.mount),
                None => link.mount,
            };
            out.link
                .push(axis.compose(&Pose::dh(theta, link.a, link.alpha, link.d)));
            out.axis.push(axis);
        }
        Ok(out)
    }

    /// The geometric Jacobian (6 x n, row-major, linear velocity over angular) of the point
    /// `point` (root frame) carried by link `end` (eq. 2.15); columns of other branches are 0.
    pub fn jacobian(&self, f: &Frames, end: usize, point: Vec3, out: &mut [f64]) {
        let n = self.n();
        out.iter_mut().for_each(|v| *v = 0.0);
        for &k in &self.ancestors[end] {
            let z = f.axis[k].z();
            let v = cross(z, sub(point, f.axis[k].p));
            for r in 0..3 {
                out[r * n + k] = v[r];
                out[(r + 3) * n + k] = z[r];
            }
        }
    }

    /// Link i's centre of mass and inertia tensor about it, in the root frame.
    fn placed_inertia(&self, f: &Frames, i: usize) -> (Vec3, Mat3) {
        let link = &self.links[i];
        let frame = &f.link[i];
        let r = add(frame.p, mat_vec(&frame.r, link.com));
        let world = mul_mat(&mul_mat(&frame.r, &link.inertia), &transpose(&frame.r));
        (r, world)
    }

    /// D(q), n x n row-major: sum over links of m Jv^T Jv + Jw^T I Jw (eq. 2.16).
    pub fn mass_matrix(&self, q: &[f64], out: &mut [f64]) -> Result<(), Error> {
        self.mass_matrix_at(&self.frames(q)?, out);
        Ok(())
    }

    /// g(q): the torques that hold the tree still, -sum_l m_l Jv_l^T g0.
    pub fn gravity_torques(&self, q: &[f64], out: &mut [f64]) -> Result<(), Error> {
        self.gravity_at(&self.frames(q)?, out);
        Ok(())
    }

    /// C(q, q'), n x n row-major, the factorisation of the module docstring.
    pub fn coriolis(&self, q: &[f64], qd: &[f64], out: &mut [f64]) -> Result<(), Error> {
        let f = self.frames(q)?;
        self.check("qd", qd)?;
        self.coriolis_at(&f, qd, out);
        Ok(())
    }

    /// D, C and g at (q, q') from one pass of the frames.
    pub fn terms(
        &self,
        q: &[f64],
        qd: &[f64],
        d: &mut [f64],
        c: &mut [f64],
        g: &mut [f64],
    ) -> Result<(), Error> {
        let f = self.frames(q)?;
        self.check("qd", qd)?;
        self.mass_matrix_at(&f, d);
        self.coriolis_at(&f, qd, c);
        self.gravity_at(&f, g);
        Ok(())
    }

    fn mass_matrix_at(&self, f: &Frames, out: &mut [f64]) {
        let n = self.n();
        out.iter_mut().for_each(|v| *v = 0.0);
        let mut jv = Vec::with_capacity(n);
        let mut iz = Vec::with_capacity(n);
        for l in 0..n {
            let (r, inertia) = self.placed_inertia(f, l);
            let m = self.links[l].mass;
            let anc = &self.ancestors[l];
            jv.clear();
            iz.clear();
            for &k in anc {
                let z = f.axis[k].z();
                jv.push(cross(z, sub(r, f.axis[k].p)));
                iz.push(mat_vec(&inertia, z));
            }
            for (a, &k) in anc.iter().enumerate() {
                let zk = f.axis[k].z();
                for (b, &j) in anc.iter().enumerate().take(a + 1) {
                    let v = m * dot(jv[a], jv[b]) + dot(zk, iz[b]);
                    out[k * n + j] += v;
                    if j != k {
                        out[j * n + k] += v;
                    }
                }
            }
        }
    }

    fn gravity_at(&self, f: &Frames, out: &mut [f64]) {
        out.iter_mut().for_each(|v| *v = 0.0);
        for l in 0..self.n() {
            let (r, _) = self.placed_inertia(f, l);
            let m = self.links[l].mass;
            for &k in &self.ancestors[l] {
                let jv = cross(f.axis[k].z(), sub(r, f.axis[k].p));
                out[k] -= m * dot(self.gravity, jv);
            }
        }
    }

    /// Every link's angular velocity, its frame origin's velocity, and each joint axis
    /// origin's velocity (a point of the parent link).
    fn velocities(&self, f: &Frames, qd: &[f64]) -> (Vec<Vec3>, Vec<Vec3>, Vec<Vec3>) {
        let n = self.n();
        let (mut w, mut v, mut v_axis) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::new());
        for (i, link) in self.links.iter().enumerate() {
            let o = f.axis[i].p;
            let (w_p, v_o) = match link.parent {
                Some(p) => (w[p], add(v[p], cross(w[p], sub(o, f.link[p].p)))),
                None => ([0.0; 3], [0.0; 3]),
            };
            let w_i = add(w_p, scale(qd[i], f.axis[i].z()));
            v.push(add(v_o, cross(w_i, sub(f.link[i].p, o))));
            w.push(w_i);
            v_axis.push(v_o);
        }
        (w, v, v_axis)
    }

    fn coriolis_at(&self, f: &Frames, qd: &[f64], out: &mut [f64]) {
        let n = self.n();
        let (w, v, v_axis) = self.velocities(f, qd);
        // the rate of each joint axis: it is fixed in the parent link
        let z_rate: Vec<Vec3> = (0..n)
            .map(|k| match self.links[k].parent {
                Some(p) => cross(w[p], f.axis[k].z()),
                None => [0.0; 3],
            })
            .collect();
        out.iter_mut().for_each(|x| *x = 0.0);
        let (mut jv, mut jv_rate, mut iz, mut iz_rate, mut spin) =
            (vec![], vec![], vec![], vec![], vec![]);
        for l in 0..n {
            let (r, inertia) = self.placed_inertia(f, l);
            let r_rate = add(v[l], cross(w[l], sub(r, f.link[l].p)));
            let m = self.links[l].mass;
            let anc = &self.ancestors[l];
            for buf in [&mut jv, &mut jv_rate, &mut iz, &mut iz_rate, &mut spin] {
                buf.clear();
            }
            for &k in anc {
                let (z, o) = (f.axis[k].z(), f.axis[k].p);
                let arm = sub(r, o);
                jv.push(cross(z, arm));
                jv_rate.push(add(cross(z_rate[k], arm), cross(z, sub(r_rate, v_axis[k]))));
                let i_z = mat_vec(&inertia, z);
                iz.push(i_z);
                iz_rate.push(mat_vec(&inertia, z_rate[k]));
                spin.push(cross(w[l], i_z));
            }
            for (a, &k) in anc.iter().enumerate() {
                let zk = f.axis[k].z();
                for (b, &j) in anc.iter().enumerate() {
                    out[k * n + j] +=
                        m * dot(jv[a], jv_rate[b]) + dot(zk, iz_rate[b]) + dot(zk, spin[b]);
                }
            }
        }
    }

    /// tau = D q'' + C q' + g by recursive Newton-Euler: outward the links' velocities and
    /// accelerations (the root accelerating at -g0 stands for gravity), inward the wrenches.
    pub fn inverse_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        out: &mut [f64],
    ) -> Result<(), Error> {
        let f = self.frames(q)?;
        self.check("qd", qd)?;
        self.check("qdd", qdd)?;
        let n = self.n();
        let zero = [0.0; 3];
        let (mut w, mut dw, mut acc) = (vec![zero; n], vec![zero; n], vec![zero; n]);
        let (mut force, mut moment) = (vec![zero; n], vec![zero; n]);
        for (i, link) in self.links.iter().enumerate() {
            let (z, o) = (f.axis[i].z(), f.axis[i].p);
            let (w_p, dw_p, a_o) = match link.parent {
                Some(p) => {
                    let arm = sub(o, f.link[p].p);
                    let a = add(
                        add(acc[p], cross(dw[p], arm)),
                        cross(w[p], cross(w[p], arm)),
                    );
                    (w[p], dw[p], a)
                }
                None => (zero, zero, scale(-1.0, self.gravity)),
            };
            w[i] = add(w_p, scale(qd[i], z));
            dw[i] = add(add(dw_p, scale(qdd[i], z)), scale(qd[i], cross(w_p, z)));
            let at = |x: Vec3| {
                let arm = sub(x, o);
                add(add(a_o, cross(dw[i], arm)), cross(w[i], cross(w[i], arm)))
            };
            acc[i] = at(f.link[i].p);
            let (r, inertia) = self.placed_inertia(&f, i);
            let f_i = scale(link.mass, at(r));
            let spin = add(
                mat_vec(&inertia, dw[i]),
                cross(w[i], mat_vec(&inertia, w[i])),
            );
            force[i] = f_i;
            moment[i] = add(spin, cross(sub(r, o), f_i)); // about o_{i-1}
        }
        for i in (0..n).rev() {
            out[i] = dot(moment[i], f.axis[i].z());
            if let Some(p) = self.links[i].parent {
                let (fi, mi) = (force[i], moment[i]);
                let lever = sub(f.axis[i].p, f.axis[p].p);
                force[p] = add(force[p], fi);
                moment[p] = add(add(moment[p], mi), cross(lever, fi));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn planar(n: usize) -> Tree {
        let links = (0..n)
            .map(|i| Link {
                parent: i.checked_sub(1),
                mount: Pose::IDENTITY,
                a: 1.0,
                alpha: 0.0,
                d: 0.0,
                mass: 1.0,
                com: [-0.5, 0.0, 0.0],
                inertia: [[0.0; 3]; 3],
            })
            .collect();
        Tree::new(links, [0.0, -9.81, 0.0]).unwrap()
    }

    #[test]
    fn a_planar_two_link_arm_has_the_textbook_inertia_matrix() {
        // point masses at the links' middles: D11 = m(l/2)^2 + m(l^2 + (l/2)^2 + 2 l (l/2) c2)
        let tree = planar(2);
        let q2: f64 = 0.7;
        let mut d = vec![0.0; 4];
        tree.mass_matrix(&[0.3, q2], &mut d).unwrap();
        let c2 = q2.cos();
        let expect = [1.5 + c2, 0.25 + 0.5 * c2, 0.25 + 0.5 * c2, 0.25];
        for (got, want) in d.iter().zip(expect) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
    }

    #[test]
    fn newton_euler_equals_lagrange_euler() {
        let tree = planar(3);
        let (q, qd, qdd) = ([0.2, -0.4, 0.9], [0.5, 1.1, -0.7], [0.3, -0.2, 0.8]);
        let n = 3;
        let (mut d, mut c, mut g, mut tau) = (vec![0.0; 9], vec![0.0; 9], vec![0.0; 3], [0.0; 3]);
        tree.terms(&q, &qd, &mut d, &mut c, &mut g).unwrap();
        tree.inverse_dynamics(&q, &qd, &qdd, &mut tau).unwrap();
        for k in 0..n {
            let le: f64 = (0..n)
                .map(|j| d[k * n + j] * qdd[j] + c[k * n + j] * qd[j])
                .sum();
            assert!((le + g[k] - tau[k]).abs() < 1e-10);
        }
    }

    #[test]
    fn a_parent_listed_after_its_child_is_refused() {
        let mut links = planar(2).links().to_vec();
        links[0].parent = Some(1);
        assert!(Tree::new(links, [0.0; 3]).is_err());
    }
}
