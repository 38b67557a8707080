//! Dav's four-caster base (thesis 2.2.1, 2.5): kinematics B(phi), dynamics (eq. 2.50), the
//! feedback-linearising controller of Fig. 2.15 and the circle following of 2.5.4.
//!
//! Robot frame x forward, y left; body velocity v = (v_x, v_y, omega); caster i pivots at p_i
//! on the corners of a square of half-side a (front-left, rear-left, rear-right, front-right),
//! its wheel of radius r touching the ground at the offset b behind the pivot. The derivation
//! of B (which replaces the printed eqs. 2.4-2.8) is in the Python module `dav.body.base`.
//!
//! Two plants: `Rigid`, where the wheels never slip (q' = B(phi) v exactly, eq. 2.7, the model
//! the controller assumes), and `Compliant`, where each wheel's contact obeys a viscous tyre
//! law (force -c times the slip velocity, along and across the wheel), so the joint rates can
//! leave the distribution of eq. 2.7; with the kinetic energy of eq. 2.44 and the contact
//! forces as generalised forces it tends to the rigid plant as c grows.

use super::spatial::{Mat3, Vec3};

pub type Bmat = [[f64; 3]; 8];

#[derive(Clone, Copy, Debug)]
pub struct Geometry {
    pub r: f64,
    pub a: f64,
    pub b: f64,
}

#[derive(Clone, Copy, Debug)]
pub struct Inertia {
    pub m: f64,
    pub inertia: f64,
    pub i_s: f64,
    pub i_w: f64,
}

fn wrap(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    a - two_pi * ((a + std::f64::consts::PI) / two_pi).floor()
}

/// x of the 3 x 3 system m x = y (Cramer's rule: m is the base's small, well-conditioned
/// mass matrix or B^T B).
pub fn solve3(m: &Mat3, y: Vec3) -> Vec3 {
    let det = |c: &Mat3| {
        c[0][0] * (c[1][1] * c[2][2] - c[1][2] * c[2][1])
            - c[0][1] * (c[1][0] * c[2][2] - c[1][2] * c[2][0])
            + c[0][2] * (c[1][0] * c[2][1] - c[1][1] * c[2][0])
    };
    let d = det(m);
    let mut x = [0.0; 3];
    for (k, xk) in x.iter_mut().enumerate() {
        let mut c = *m;
        for i in 0..3 {
            c[i][k] = y[i];
        }
        *xk = det(&c) / d;
    }
    x
}

impl Geometry {
    pub fn pivots(&self) -> [[f64; 2]; 4] {
        let a = self.a;
        [[a, a], [-a, a], [-a, -a], [a, -a]]
    }

    /// B(phi), rows (phi'_1, rho'_1, ..., phi'_4, rho'_4) (eq. 2.7).
    pub fn jacobian(&self, phi: &[f64; 4]) -> Bmat {
        let mut out = [[0.0; 3]; 8];
        for (i, (&[px, py], &ph)) in self.pivots().iter().zip(phi).enumerate() {
            let (s, c) = ph.sin_cos();
            out[2 * i] = [-s / self.b, c / self.b, (px * c + py * s) / self.b - 1.0];
            out[2 * i + 1] = [c / self.r, s / self.r, (px * s - py * c) / self.r];
        }
        out
    }

    /// B' v along the motion: sum_k (dB/dphi_k v) phi'_k, phi' the steering rows of B v
    /// (eq. 2.51; each caster's rows depend on its own angle only).
    pub fn jacobian_rate(&self, phi: &[f64; 4], v: Vec3) -> [f64; 8] {
        let b = self.jacobian(phi);
        let mut out = [0.0; 8];
        for (i, (&[px, py], &ph)) in self.pivots().iter().zip(phi).enumerate() {
            let (s, c) = ph.sin_cos();
            let rate = dot3(b[2 * i], v);
            let d_steer = [-c / self.b, -s / self.b, (-px * s + py * c) / self.b];
            let d_roll = [-s / self.r, c / self.r, (px * c + py * s) / self.r];
            out[2 * i] = dot3(d_steer, v) * rate;
            out[2 * i + 1] = dot3(d_roll, v) * rate;
        }
        out
    }

    /// B^T x.
    fn transposed(b: &Bmat, x: &[f64; 8]) -> Vec3 {
        let mut out = [0.0; 3];
        for (row, xi) in b.iter().zip(x) {
            for i in 0..3 {
                out[i] += row[i] * xi;
            }
        }
        out
    }

    /// B^T B.
    fn gram(b: &Bmat) -> Mat3 {
        let mut out = [[0.0; 3]; 3];
        for row in b {
            for i in 0..3 {
                for j in 0..3 {
                    out[i][j] += row[i] * row[j];
                }
            }
        }
        out
    }

    /// Least-squares body velocity from joint rates, (B^T B)^-1 B^T q' (eq. 5.16).
    pub fn body_velocity(&self, phi: &[f64; 4], q_dot: &[f64; 8]) -> Vec3 {
        let b = self.jacobian(phi);
        solve3(&Self::gram(&b), Self::transposed(&b, q_dot))
    }

    /// The steering angles after dt at body velocity v (the steering rows of eq. 2.7). A
    /// caster trails its pivot with the time constant b / |v_p| (50 ms at 1 m/s), so the
    /// integration takes midpoint steps of at most half of it.
    pub fn steer(&self, phi: &[f64; 4], v: Vec3, dt: f64) -> [f64; 4] {
        let [vx, vy, w] = v;
        let mut out = *phi;
        for (ph, &[px, py]) in out.iter_mut().zip(&self.pivots()) {
            let (vpx, vpy) = (vx - w * py, vy + w * px);
            let n = (dt * ((vpx * vpx + vpy * vpy).sqrt() + w.abs() * self.b) / (0.5 * self.b))
                .ceil()
                .max(1.0);
            let h = dt / n;
            let rate = |a: f64| (-a.sin() * vpx + a.cos() * vpy) / self.b - w;
            for _ in 0..n as usize {
                let mid = *ph + 0.5 * h * rate(*ph);
                *ph += h * rate(mid);
            }
            *ph = wrap(*ph);
        }
        out
    }
}

fn dot3(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The base's dynamic model: geometry and inertias (eq. 2.50).
#[derive(Clone, Copy, Debug)]
pub struct Model {
    pub geometry: Geometry,
    pub inertia: Inertia,
}

impl Model {
    fn j0(&self) -> [f64; 8] {
        let k = self.inertia;
        [k.i_s, k.i_w, k.i_s, k.i_w, k.i_s, k.i_w, k.i_s, k.i_w]
    }

    /// B^T J0 B + M0.
    pub fn mass(&self, phi: &[f64; 4]) -> Mat3 {
        let b = self.geometry.jacobian(phi);
        let j0 = self.j0();
        let mut m = [[0.0; 3]; 3];
        for (row, j) in b.iter().zip(j0) {
            for i in 0..3 {
                for k in 0..3 {
                    m[i][k] += j * row[i] * row[k];
                }
            }
        }
        m[0][0] += self.inertia.m;
        m[1][1] += self.inertia.m;
        m[2][2] += self.inertia.inertia;
        m
    }

    /// B^T J0 B' v + c(v), with c(v) = m omega (-v_y, v_x, 0) the rotating frame's term.
    pub fn bias(&self, phi: &[f64; 4], v: Vec3) -> Vec3 {
        let b = self.geometry.jacobian(phi);
        let rate = self.geometry.jacobian_rate(phi, v);
        let j0 = self.j0();
        let m = self.inertia.m;
        let mut out = [-m * v[2] * v[1], m * v[2] * v[0], 0.0];
        for ((row, j), r) in b.iter().zip(j0).zip(rate) {
            for i in 0..3 {
                out[i] += row[i] * j * r;
            }
        }
        out
    }

    /// v' of eq. 2.50 for the joint torques tau.
    pub fn acceleration(&self, phi: &[f64; 4], v: Vec3, tau: &[f64; 8]) -> Vec3 {
        let b = self.geometry.jacobian(phi);
        let bt_tau = Geometry::transposed(&b, tau);
        let bias = self.bias(phi, v);
        solve3(&self.mass(phi), [0, 1, 2].map(|i| bt_tau[i] - bias[i]))
    }

    /// The inner loop (eqs. 2.55, 2.57): tau = H ((B^T J0 B + M0) u + B^T J0 B' v), with
    /// H = B (B^T B)^-1, so that B^T tau = F and tau is its least-norm solution. With
    /// `k_perp` > 0 and the measured joint rates, eq. 2.58's correction -k_perp (I - B B^+) q'
    /// is added as a torque (the thesis adds it to H, which would break B^T H = I).
    pub fn torques(
        &self,
        k_perp: f64,
        phi: &[f64; 4],
        v: Vec3,
        u: Vec3,
        q_dot: Option<&[f64; 8]>,
    ) -> [f64; 8] {
        let b = self.geometry.jacobian(phi);
        let mass = self.mass(phi);
        let bias = self.bias(phi, v);
        let force = [0, 1, 2].map(|i| dot3(mass[i], u) + bias[i]);
        let y = solve3(&Geometry::gram(&b), force);
        let mut tau = b.map(|row| dot3(row, y));
        if let (Some(q_dot), true) = (q_dot, k_perp > 0.0) {
            let fit = self.geometry.body_velocity(phi, q_dot);
            for ((t, row), qd) in tau.iter_mut().zip(&b).zip(q_dot) {
                *t -= k_perp * (qd - dot3(*row, fit));
            }
        }
        tau
    }
}

/// The outer loop for a circle (eqs. 2.60-2.64): z = (|p - c|^2, |v|^2, omega) driven to
/// z_d = (R^2, speed^2, 0) with the bandwidths `w_*`; from rest |v|^2 cannot be steered (its
/// rate is 2 v . a), so below `start_speed` the base accelerates along the tangent.
#[derive(Clone, Copy, Debug)]
pub struct Circle {
    pub centre: [f64; 2],
    pub radius: f64,
    pub speed: f64,
    pub w_radius: f64,
    pub w_speed: f64,
    pub w_turn: f64,
    pub start_speed: f64,
}

impl Circle {
    /// (a_x, a_y, omega') in the world frame for the pose and world velocity.
    pub fn acceleration(&self, pose: Vec3, v_world: [f64; 2], omega: f64) -> Vec3 {
        let d = [pose[0] - self.centre[0], pose[1] - self.centre[1]];
        let z1 = d[0] * d[0] + d[1] * d[1];
        let z1_dot = 2.0 * (d[0] * v_world[0] + d[1] * v_world[1]);
        let speed2 = v_world[0] * v_world[0] + v_world[1] * v_world[1];
        let a1 = -self.w_radius.powi(2) * (z1 - self.radius.powi(2)) - 2.0 * self.w_radius * z1_dot;
        let a2 = -self.w_speed * (speed2 - self.speed.powi(2));
        let a3 = -self.w_turn * omega;
        if speed2 < self.start_speed.powi(2) {
            let norm = z1.sqrt().max(1e-9);
            let mut t = [-d[1] / norm, d[0] / norm];
            let along = t[0] * v_world[0] + t[1] * v_world[1];
            let heading = pose[2].cos() * t[0] + pose[2].sin() * t[1];
            if (along < 0.0 || speed2 == 0.0) && heading < 0.0 {
                t = [-t[0], -t[1]];
            }
            let k = self.w_speed * self.speed;
            return [k * t[0], k * t[1], a3];
        }
        // eq. 2.64: 2 d . a + 2 |v|^2 = a1 and 2 v . a = a2
        let (r1, r2) = (a1 - 2.0 * speed2, a2);
        let det = 2.0 * (d[0] * v_world[1] - d[1] * v_world[0]);
        let ax = (r1 * v_world[1] - r2 * d[1]) / det;
        let ay = (r2 * d[0] - r1 * v_world[0]) / det;
        [ax, ay, a3]
    }
}

/// What the wheels do on the ground.
#[derive(Clone, Copy, Debug)]
pub enum Plant {
    /// No slip: q' = B(phi) v.
    Rigid,
    /// A viscous tyre of `c` N s/m at each contact (module docstring).
    Compliant { c: f64 },
}

/// The plant's state: pose in the world, body velocity, steering angles and joint rates.
#[derive(Clone, Copy, Debug)]
pub struct State {
    pub pose: Vec3,
    pub v: Vec3,
    pub phi: [f64; 4],
    pub q_dot: [f64; 8],
}

impl State {
    pub fn at_rest(pose: Vec3, phi: [f64; 4]) -> Self {
        State {
            pose,
            v: [0.0; 3],
            phi,
            q_dot: [0.0; 8],
        }
    }
}

fn advance_pose(pose: &mut Vec3, v: Vec3, h: f64) {
    let (s, c) = pose[2].sin_cos();
    pose[0] += h * (c * v[0] - s * v[1]);
    pose[1] += h * (s * v[0] + c * v[1]);
    pose[2] += h * v[2];
}

impl Model {
    /// One step of h seconds of the plant under the torques tau (held).
    pub fn step(&self, plant: Plant, state: &mut State, tau: &[f64; 8], h: f64) {
        match plant {
            Plant::Rigid => {
                let a = self.acceleration(&state.phi, state.v, tau);
                state.v = [0, 1, 2].map(|i| state.v[i] + h * a[i]);
                state.phi = self.geometry.steer(&state.phi, state.v, h);
                state.q_dot = self
                    .geometry
                    .jacobian(&state.phi)
                    .map(|row| dot3(row, state.v));
            }
            Plant::Compliant { c } => self.slip_step(c, state, tau, h),
        }
        advance_pose(&mut state.pose, state.v, h);
    }

    /// The compliant plant: contact point velocity v_c = v_p - b (omega + phi') n, slips
    /// s_l = v_c . e - r rho', s_n = v_c . n, contact force F = -c (s_l e + s_n n); the platform
    /// takes F at the pivot and the moment -b F_n, the steering joint tau_s - b F_n, the wheel
    /// tau_w - r F_e. The wheel, the stiffest part, is integrated implicitly in its own slip.
    fn slip_step(&self, c: f64, state: &mut State, tau: &[f64; 8], h: f64) {
        let (g, k) = (self.geometry, self.inertia);
        let [vx, vy, w] = state.v;
        let mut force = [-k.m * w * -vy, -k.m * w * vx, 0.0]; // minus c(v)
        for (i, &[px, py]) in g.pivots().iter().enumerate() {
            let (s, co) = state.phi[i].sin_cos();
            let (e, n) = ([co, s], [-s, co]);
            let (steer, roll) = (state.q_dot[2 * i], state.q_dot[2 * i + 1]);
            let vp = [vx - w * py, vy + w * px];
            let vc = [
                vp[0] - g.b * (w + steer) * n[0],
                vp[1] - g.b * (w + steer) * n[1],
            ];
            let along = vc[0] * e[0] + vc[1] * e[1];
            let across = vc[0] * n[0] + vc[1] * n[1];
            // the wheel: I_w rho'' = tau_w + r c (along - r rho'), implicit in rho'
            let roll = (k.i_w * roll + h * (tau[2 * i + 1] + g.r * c * along))
                / (k.i_w + h * g.r * g.r * c);
            let f_e = -c * (along - g.r * roll);
            let f_n = -c * across;
            let f = [f_e * e[0] + f_n * n[0], f_e * e[1] + f_n * n[1]];
            force[0] += f[0];
            force[1] += f[1];
            force[2] += px * f[1] - py * f[0] - g.b * f_n;
            state.q_dot[2 * i] = steer + h * (tau[2 * i] - g.b * f_n) / k.i_s;
            state.q_dot[2 * i + 1] = roll;
        }
        let mass = [k.m, k.m, k.inertia];
        state.v = [0, 1, 2].map(|j| state.v[j] + h * force[j] / mass[j]);
        for i in 0..4 {
            state.phi[i] = wrap(state.phi[i] + h * state.q_dot[2 * i]);
        }
    }
}

/// The closed loop of Fig. 2.15, logged every period: pose, dead-reckoned pose, body
/// velocity, steering angles, joint rates.
#[derive(Clone, Debug, Default)]
pub struct Log {
    pub pose: Vec<Vec3>,
    pub estimate: Vec<Vec3>,
    pub v: Vec<Vec3>,
    pub phi: Vec<[f64; 4]>,
    pub q_dot: Vec<[f64; 8]>,
}

/// How the closed loop runs: the controller's model and gain of eq. 2.58, the sampling
/// period and the plant's steps per period.
#[derive(Clone, Copy, Debug)]
pub struct Loop {
    pub controller: Model,
    pub k_perp: f64,
    pub period: f64,
    pub substeps: usize,
}

impl Loop {
    /// Follow `circle` for `steps` periods from `start`: every period the controller reads
    /// the encoders (q, q' + `noise[k]`), estimates v = B^+ q' (eq. 5.16), dead-reckons the
    /// pose and sets the torques, held while the plant takes its substeps.
    pub fn follow(
        &self,
        plant_model: &Model,
        plant: Plant,
        circle: &Circle,
        start: State,
        steps: usize,
        noise: &[[f64; 8]],
    ) -> Log {
        let geometry = self.controller.geometry;
        let (mut state, mut estimate) = (start, start.pose);
        let mut log = Log::default();
        for k in 0..=steps {
            log.pose.push(state.pose);
            log.estimate.push(estimate);
            log.v.push(state.v);
            log.phi.push(state.phi);
            log.q_dot.push(state.q_dot);
            if k == steps {
                break;
            }
            let mut q_dot = state.q_dot;
            if let Some(n) = noise.get(k) {
                q_dot.iter_mut().zip(n).for_each(|(q, e)| *q += e);
            }
            let v_hat = geometry.body_velocity(&state.phi, &q_dot);
            let (s, c) = estimate[2].sin_cos();
            let v_world = [c * v_hat[0] - s * v_hat[1], s * v_hat[0] + c * v_hat[1]];
            let a = circle.acceleration(estimate, v_world, v_hat[2]);
            // the world acceleration as the body's: a_w = R (v_b' + omega x v_b)
            let u = [
                c * a[0] + s * a[1] + v_hat[2] * v_hat[1],
                -s * a[0] + c * a[1] - v_hat[2] * v_hat[0],
                a[2],
            ];
            self.actuate(plant_model, plant, &mut state, v_hat, u, &q_dot);
            advance_pose(&mut estimate, v_hat, self.period);
        }
        log
    }

    /// One period: the inner loop's torques for u, held over the plant's substeps.
    fn actuate(
        &self,
        plant_model: &Model,
        plant: Plant,
        state: &mut State,
        v_hat: Vec3,
        u: Vec3,
        q_dot: &[f64; 8],
    ) {
        let tau = self
            .controller
            .torques(self.k_perp, &state.phi, v_hat, u, Some(q_dot));
        let h = self.period / self.substeps as f64;
        for _ in 0..self.substeps {
            plant_model.step(plant, state, &tau, h);
        }
    }

    /// Drive the plant for `periods` sampling periods toward the body velocity `target`: the
    /// inner loop of eq. 2.55 with u = gain (target - v_hat), each component clipped to
    /// `max_accel`, v_hat = B^+ q' from the encoders (a velocity servo in place of the
    /// circle's outer loop, for a navigator that commands velocities).
    #[allow(clippy::too_many_arguments)]
    pub fn track(
        &self,
        plant_model: &Model,
        plant: Plant,
        state: &mut State,
        target: Vec3,
        gain: f64,
        max_accel: Vec3,
        periods: usize,
    ) {
        for _ in 0..periods {
            let q_dot = state.q_dot;
            let v_hat = self.controller.geometry.body_velocity(&state.phi, &q_dot);
            let u = [0, 1, 2]
                .map(|i| (gain * (target[i] - v_hat[i])).clamp(-max_accel[i], max_accel[i]));
            self.actuate(plant_model, plant, state, v_hat, u, &q_dot);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DAV: Geometry = Geometry {
        r: 0.0889,
        a: 0.223,
        b: 0.0508,
    };

    #[test]
    fn odometry_inverts_the_kinematics() {
        let phi = [0.3, -1.0, 2.2, 0.7];
        let v = [0.4, -0.2, 0.3];
        let q_dot = DAV.jacobian(&phi).map(|row| dot3(row, v));
        let back = DAV.body_velocity(&phi, &q_dot);
        for (a, b) in back.iter().zip(v) {
            assert!((a - b).abs() < 1e-12);
        }
    }

    #[test]
    fn a_stiff_tyre_keeps_the_joint_rates_on_the_distribution() {
        let model = Model {
            geometry: DAV,
            inertia: Inertia {
                m: 250.0,
                inertia: 174.5,
                i_s: 0.0313,
                i_w: 0.005,
            },
        };
        let mut state = State::at_rest([0.0; 3], [0.0; 4]);
        let tau = [0.0, 2.0, 0.0, 2.0, 0.0, 2.0, 0.0, 2.0];
        for _ in 0..20000 {
            model.step(Plant::Compliant { c: 5000.0 }, &mut state, &tau, 1e-4);
        }
        let fit = DAV.body_velocity(&state.phi, &state.q_dot);
        let b = DAV.jacobian(&state.phi);
        let off: f64 = b
            .iter()
            .zip(&state.q_dot)
            .map(|(row, q)| (q - dot3(*row, fit)).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(state.v[0] > 0.1 && off < 1e-3 * state.v[0] / DAV.r, "{off}");
    }
}
