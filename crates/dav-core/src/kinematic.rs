//! The simulator's kinematic base: one control step of Dav's base among walls and people.
//!
//! The body velocity ramps toward the command within the acceleration limits; the pose moves
//! on the exact arc of that velocity in sub-steps short enough (a quarter of the footprint's
//! smaller side) that no wall can be jumped over, and a sub-step whose footprint would touch a
//! segment or a person is refused (the base stops: a collision). The casters steer along
//! (the steering rows of eq. 2.7), the encoders read q' = B(phi) v plus their noise, and dead
//! reckoning integrates the least-squares body velocity of eq. 5.16.

use crate::body::base::Geometry;
use crate::geometry::{footprint_distance, SegmentIndex};

/// The pose after moving at the constant body velocity `v` = (v_x, v_y, omega) for `dt`.
pub fn integrate(pose: [f64; 3], v: [f64; 3], dt: f64) -> [f64; 3] {
    let [x, y, yaw] = pose;
    let [vx, vy, w] = v;
    let (dx, dy) = if w.abs() < 1e-9 {
        (vx * dt, vy * dt)
    } else {
        let (s, c) = ((w * dt).sin(), (w * dt).cos());
        ((vx * s - vy * (1.0 - c)) / w, (vx * (1.0 - c) + vy * s) / w)
    };
    let (cy, sy) = (yaw.cos(), yaw.sin());
    [x + cy * dx - sy * dy, y + sy * dx + cy * dy, yaw + w * dt]
}

/// The base as the kinematic simulation sees it.
#[derive(Debug, Clone, Copy)]
pub struct Base {
    /// The footprint's half length and half width.
    pub half: [f64; 2],
    /// Acceleration limits of (v_x, v_y, omega), per second.
    pub accel: [f64; 3],
    pub casters: Geometry,
}

/// Where the base is and how it moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    pub pose: [f64; 3],
    pub velocity: [f64; 3],
    pub phi: [f64; 4],
}

impl Base {
    /// The footprint's corners at `pose`, front-left first, counter-clockwise.
    pub fn corners(&self, pose: [f64; 3]) -> [[f64; 2]; 4] {
        let [x, y, yaw] = pose;
        let (c, s) = (yaw.cos(), yaw.sin());
        let [hl, hw] = self.half;
        [(hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw)]
            .map(|(a, b)| [x + c * a - s * b, y + s * a + c * b])
    }

    /// Would the footprint at `pose` touch a segment or a person (rows cx, cy, r)?
    pub fn blocked(&self, walls: &SegmentIndex, people: &[[f64; 3]], pose: [f64; 3]) -> bool {
        walls.touches_polygon(&self.corners(pose))
            || people
                .iter()
                .any(|c| footprint_distance(pose, self.half, [c[0], c[1]]) <= c[2])
    }

    /// One step of `dt` toward the body velocity `target` (within the speed limits); returns
    /// whether the base collided (then it stands where the last free sub-step left it).
    pub fn drive(
        &self,
        walls: &SegmentIndex,
        people: &[[f64; 3]],
        motion: &mut Motion,
        target: [f64; 3],
        dt: f64,
    ) -> bool {
        let mut v = [0.0; 3];
        for k in 0..3 {
            let step = self.accel[k] * dt;
            v[k] = motion.velocity[k] + (target[k] - motion.velocity[k]).clamp(-step, step);
        }
        let [hl, hw] = self.half;
        let reach = v[0].hypot(v[1]) * dt + v[2].abs() * dt * 0.5 * (2.0 * hl).hypot(2.0 * hw);
        let n_sub = (reach / (0.25 * (2.0 * hl).min(2.0 * hw))).ceil().max(1.0) as usize;
        let h = dt / n_sub as f64;
        let mut collision = false;
        for _ in 0..n_sub {
            let candidate = integrate(motion.pose, v, h);
            if self.blocked(walls, people, candidate) {
                collision = true;
                v = [0.0; 3];
                break;
            }
            motion.pose = candidate;
            motion.phi = self.casters.steer(&motion.phi, v, h);
        }
        motion.velocity = v;
        collision
    }

    /// The encoders' joint rates, q' = B(phi) v (eq. 2.7) plus `noise`.
    pub fn encoders(&self, motion: &Motion, noise: &[f64; 8]) -> [f64; 8] {
        let b = self.casters.jacobian(&motion.phi);
        let v = motion.velocity;
        std::array::from_fn(|i| b[i][0] * v[0] + b[i][1] * v[1] + b[i][2] * v[2] + noise[i])
    }

    /// Dead reckoning: the least-squares body velocity of the joint rates `q_dot` at the
    /// steering angles `phi` (eq. 5.16), and the pose `odometry` moved on by it for `dt`.
    pub fn dead_reckon(
        &self,
        phi: &[f64; 4],
        q_dot: &[f64; 8],
        odometry: [f64; 3],
        dt: f64,
    ) -> ([f64; 3], [f64; 3]) {
        let estimate = self.casters.body_velocity(phi, q_dot);
        (estimate, integrate(odometry, estimate, dt))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base() -> Base {
        Base {
            half: [0.35, 0.35],
            accel: [1.0, 1.0, 2.0 * std::f64::consts::PI],
            casters: Geometry {
                r: 0.0889,
                a: 0.223,
                b: 0.0508,
            },
        }
    }

    /// A 10 m x 6 m box.
    fn walls() -> SegmentIndex {
        let c = [[0.0, 0.0], [10.0, 0.0], [10.0, 6.0], [0.0, 6.0], [0.0, 0.0]];
        let segments = c
            .windows(2)
            .map(|w| [w[0][0], w[0][1], w[1][0], w[1][1]])
            .collect();
        SegmentIndex::new(segments, 1.0).unwrap()
    }

    fn at(pose: [f64; 3]) -> Motion {
        Motion {
            pose,
            velocity: [0.0; 3],
            phi: [0.0; 4],
        }
    }

    #[test]
    fn a_quarter_circle_ends_where_geometry_says() {
        // 1 m/s, pi/2 rad/s for 1 s: a quarter of the circle of radius 2/pi about (0, 2/pi).
        let r = 2.0 / std::f64::consts::PI;
        let p = integrate(
            [0.0, 0.0, 0.0],
            [1.0, 0.0, std::f64::consts::FRAC_PI_2],
            1.0,
        );
        assert!(
            (p[0] - r).abs() < 1e-12 && (p[1] - r).abs() < 1e-12,
            "{p:?}"
        );
        assert!((p[2] - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    }

    #[test]
    fn the_speed_ramps_at_the_acceleration_limit() {
        let (b, w) = (base(), walls());
        let mut m = at([2.0, 3.0, 0.0]);
        for _ in 0..3 {
            assert!(!b.drive(&w, &[], &mut m, [1.0, 0.0, 0.0], 0.1));
        }
        assert!((m.velocity[0] - 0.3).abs() < 1e-12);
        // 0.1 + 0.2 + 0.3 m at 0.1 s each: 0.06 m
        assert!((m.pose[0] - 2.06).abs() < 1e-12, "{:?}", m.pose);
    }

    #[test]
    fn a_wall_stops_the_base_short_of_it() {
        let (b, w) = (base(), walls());
        let mut m = at([8.0, 3.0, 0.0]);
        m.velocity = [1.0, 0.0, 0.0];
        let hit = (0..40).any(|_| b.drive(&w, &[], &mut m, [1.0, 0.0, 0.0], 0.1));
        assert!(hit);
        assert_eq!(m.velocity, [0.0; 3]);
        // sub-steps of 0.1 m / ceil(0.1 / 0.175) = 0.1 m: stopped within one of the wall
        let front = m.pose[0] + 0.35;
        assert!(front < 10.0 && front > 10.0 - 0.1 - 1e-9, "{front}");
    }

    #[test]
    fn a_person_blocks_like_a_wall() {
        let b = base();
        let person = [[3.0, 3.0, 0.25]];
        assert!(b.blocked(&walls(), &person, [2.45, 3.0, 0.0])); // front at 2.80: 0.20 < 0.25
        assert!(!b.blocked(&walls(), &person, [2.35, 3.0, 0.0])); // 0.30 off
        assert!(b.blocked(&walls(), &[], [0.3, 3.0, 0.0])); // through the wall x = 0
    }

    #[test]
    fn dead_reckoning_of_noise_free_encoders_gives_back_the_velocity() {
        let b = base();
        let mut m = at([5.0, 3.0, 0.0]);
        m.velocity = [0.4, 0.1, 0.3];
        m.phi = [0.2, -0.1, 0.4, 1.0];
        let q_dot = b.encoders(&m, &[0.0; 8]);
        assert!(q_dot.iter().any(|&q| q.abs() > 0.5));
        let (estimate, odometry) = b.dead_reckon(&m.phi, &q_dot, [1.0, 2.0, 0.0], 0.5);
        for k in 0..3 {
            assert!((estimate[k] - m.velocity[k]).abs() < 1e-12, "{estimate:?}");
        }
        assert_eq!(odometry, integrate([1.0, 2.0, 0.0], estimate, 0.5));
    }
}
