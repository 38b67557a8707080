//! The clearance of driving arcs among laser points: what the scripted teacher and the
//! dynamic window check before they choose a command (thesis 5.4: the trainer's arc, eq. 5.14).
//!
//! A command (v, omega) is driven for `horizon` seconds from the velocity `start`, each
//! speed approaching its command under its acceleration limit, and the rectangular footprint
//! is placed every `dt` along the way (midpoint headings). For each command: the free time
//! until the footprint would touch a point (`horizon` if never), and the least gap between
//! footprint and points before then. Gaps beyond `cap` are reported as `cap`, which lets the
//! points farther than the footprint's circumradius plus `cap` from a pose be skipped.

use crate::Error;

/// The footprint, the horizon and the robot's limits of an arc check.
#[derive(Debug, Clone, Copy)]
pub struct ArcCheck {
    pub half_length: f64,
    pub half_width: f64,
    pub horizon: f64,
    pub dt: f64,
    /// (v0, omega0): the velocity the robot starts at.
    pub start: [f64; 2],
    /// (m/s^2, rad/s^2): infinite for the command's arc itself.
    pub limits: [f64; 2],
    pub cap: f64,
}

impl ArcCheck {
    pub fn validate(&self) -> Result<(), Error> {
        let positive = [
            ("horizon", self.horizon),
            ("dt", self.dt),
            ("cap", self.cap),
        ];
        for (name, v) in positive {
            if v.is_nan() || v <= 0.0 {
                return Err(Error::InvalidParameter(format!(
                    "{name} must be > 0, got {v}"
                )));
            }
        }
        let sizes = [
            ("half_length", self.half_length),
            ("half_width", self.half_width),
        ];
        let limits = [("limits[0]", self.limits[0]), ("limits[1]", self.limits[1])];
        for (name, v) in sizes.into_iter().chain(limits) {
            if v.is_nan() || v < 0.0 {
                return Err(Error::InvalidParameter(format!(
                    "{name} must be >= 0, got {v}"
                )));
            }
        }
        if !(self.start[0].is_finite() && self.start[1].is_finite()) {
            return Err(Error::NonFinite(format!("start {:?}", self.start)));
        }
        Ok(())
    }

    /// The least gap (at most `cap`) from the footprint at (x, y, yaw) to the points;
    /// 0 when one is inside it.
    fn gap(&self, points: &[[f64; 2]], x: f64, y: f64, yaw: f64) -> f64 {
        let (s, c) = yaw.sin_cos();
        let reach = self.half_length.hypot(self.half_width) + self.cap;
        let reach2 = reach * reach;
        let mut least = self.cap;
        for p in points {
            let (dx, dy) = (p[0] - x, p[1] - y);
            if dx * dx + dy * dy > reach2 {
                continue;
            }
            let lx = (c * dx + s * dy).abs() - self.half_length;
            let ly = (-s * dx + c * dy).abs() - self.half_width;
            let g = lx.max(0.0).hypot(ly.max(0.0));
            if g < least {
                least = g;
                if g <= 0.0 {
                    return 0.0;
                }
            }
        }
        least
    }

    /// (free time, least gap) of driving `command` = (v, omega) among `points`.
    pub fn clearance(&self, points: &[[f64; 2]], command: [f64; 2]) -> (f64, f64) {
        if points.is_empty() {
            return (self.horizon, f64::INFINITY);
        }
        let n = (self.horizon / self.dt).round() as usize;
        let [v0, w0] = self.start;
        let (mut x, mut y, mut yaw) = (0.0, 0.0, 0.0);
        let mut least = f64::INFINITY;
        for k in 0..=n {
            let t = k as f64 * self.dt;
            if k > 0 {
                let (a, alpha) = (self.limits[0] * t, self.limits[1] * t);
                let vt = v0 + (command[0] - v0).clamp(-a, a);
                let wt = w0 + (command[1] - w0).clamp(-alpha, alpha);
                yaw += wt * self.dt;
                let heading = yaw - 0.5 * wt * self.dt;
                x += vt * heading.cos() * self.dt;
                y += vt * heading.sin() * self.dt;
            }
            let g = self.gap(points, x, y, yaw);
            if g <= 0.0 {
                return (t, least);
            }
            least = least.min(g);
        }
        (self.horizon, least)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(cap: f64) -> ArcCheck {
        ArcCheck {
            half_length: 0.35,
            half_width: 0.35,
            horizon: 5.0,
            dt: 0.05,
            start: [1.0, 0.0],
            limits: [f64::INFINITY, f64::INFINITY],
            cap,
        }
    }

    #[test]
    fn straight_at_a_point_touches_when_the_front_reaches_it() {
        // 1 m/s at a point 2 m ahead: the front (0.35 m) meets it after 1.65 s.
        let (free, least) = check(f64::INFINITY).clearance(&[[2.0, 0.0]], [1.0, 0.0]);
        assert!((free - 1.65).abs() < 1e-9, "{free}");
        assert!((least - 0.05).abs() < 1e-9, "{least}"); // the last pose before: 0.05 m off
    }

    #[test]
    fn a_point_beside_the_path_is_passed_at_its_gap() {
        // 1 m beside the straight path: the side passes it at 1 - 0.35 m.
        let (free, least) = check(f64::INFINITY).clearance(&[[2.0, 1.0]], [1.0, 0.0]);
        assert_eq!(free, 5.0);
        assert!((least - 0.65).abs() < 1e-12);
    }

    #[test]
    fn the_cap_prunes_without_changing_what_it_does_not_cap() {
        let points: Vec<[f64; 2]> = (0..200)
            .map(|k| {
                let b = -1.5 + 3.0 * k as f64 / 199.0;
                let r = 0.8 + (k % 7) as f64;
                [r * b.cos(), r * b.sin()]
            })
            .collect();
        for command in [[1.0, 0.0], [0.5, 1.2], [0.0, -1.5], [0.8, -0.4]] {
            let (f_all, l_all) = check(f64::INFINITY).clearance(&points, command);
            let (f_cap, l_cap) = check(0.5).clearance(&points, command);
            assert_eq!(f_all, f_cap);
            assert!((l_all.min(0.5) - l_cap).abs() < 1e-12, "{l_all} {l_cap}");
        }
    }

    #[test]
    fn bad_parameters_are_named() {
        let mut c = check(1.0);
        c.dt = 0.0;
        assert!(c
            .validate()
            .unwrap_err()
            .to_string()
            .contains("dt must be > 0"));
    }
}
