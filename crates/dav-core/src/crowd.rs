//! People walking their paths among the walls and the robot: the simulator's crowd, all of it
//! stepped in one call (the Python `dav.world.sim.Crowd` describes the behaviour).
//!
//! Each person walks a polyline at a constant speed: round it when it loops, to its end and
//! stop otherwise. A person keeps 5 cm from the robot's footprint: one whose `sidestep` is
//! positive steps aside (at `LATERAL` m/s, right first, up to `sidestep` either way, never into
//! a wall), stands stepping aside, backs off along the path, and drifts back to the path once
//! the robot is out of the way within `LOOK` metres ahead; one whose `sidestep` is 0 waits.
//! The paths are given padded to one length (the last point repeated, cumulative lengths
//! `inf`), which fixes on which segment a point at a given arc length lies.

use crate::geometry::{footprint_distance, SegmentIndex};
use crate::Error;

/// m/s a person steps aside at.
pub const LATERAL: f64 = 1.0;
/// m ahead on their path a person looks for the robot before drifting back to it.
pub const LOOK: f64 = 2.0;
/// m a person keeps from the robot's footprint.
const KEEP: f64 = 0.05;

/// `a mod b` as numpy computes it: the sign of `b`.
fn modulo(a: f64, b: f64) -> f64 {
    let m = a % b;
    if m == 0.0 {
        0.0_f64.copysign(b)
    } else if (b < 0.0) != (m < 0.0) {
        m + b
    } else {
        m
    }
}

/// The people of a world, their paths and where they are.
#[derive(Debug, Clone)]
pub struct Crowd {
    /// Points per path after padding (at least 2).
    m: usize,
    points: Vec<[f64; 2]>,
    cum: Vec<f64>,
    total: Vec<f64>,
    looped: Vec<bool>,
    speed: Vec<f64>,
    radius: Vec<f64>,
    sidestep: Vec<f64>,
    /// Arc length along each path.
    pub s: Vec<f64>,
    /// Offset to the right of each path.
    pub shift: Vec<f64>,
    /// Where each person is.
    pub xy: Vec<[f64; 2]>,
}

/// One person's path and manner: `points` and `cum` (the cumulative lengths) padded to one
/// length for all, `total` the path's length.
pub struct Walker<'a> {
    pub points: &'a [[f64; 2]],
    pub cum: &'a [f64],
    pub total: f64,
    pub looped: bool,
    pub speed: f64,
    pub radius: f64,
    pub sidestep: f64,
}

impl Crowd {
    pub fn new(walkers: &[Walker<'_>]) -> Result<Self, Error> {
        let m = walkers.first().map_or(2, |w| w.points.len());
        if m < 2 {
            return Err(Error::Shape(format!("a path needs 2 points, got {m}")));
        }
        let mut crowd = Crowd {
            m,
            points: Vec::with_capacity(walkers.len() * m),
            cum: Vec::with_capacity(walkers.len() * m),
            total: vec![],
            looped: vec![],
            speed: vec![],
            radius: vec![],
            sidestep: vec![],
            s: vec![0.0; walkers.len()],
            shift: vec![0.0; walkers.len()],
            xy: vec![],
        };
        for (i, w) in walkers.iter().enumerate() {
            if w.points.len() != m || w.cum.len() != m {
                return Err(Error::Shape(format!(
                    "person {i}: a path of {} points and {} lengths, the others {m}",
                    w.points.len(),
                    w.cum.len()
                )));
            }
            let values = [
                ("total", w.total),
                ("speed", w.speed),
                ("radius", w.radius),
                ("sidestep", w.sidestep),
            ];
            if let Some((name, v)) = values.iter().find(|(_, v)| !v.is_finite()) {
                return Err(Error::NonFinite(format!("person {i}: {name} = {v}")));
            }
            crowd.points.extend_from_slice(w.points);
            crowd.cum.extend_from_slice(w.cum);
            crowd.total.push(w.total);
            crowd.looped.push(w.looped);
            crowd.speed.push(w.speed);
            crowd.radius.push(w.radius);
            crowd.sidestep.push(w.sidestep);
        }
        crowd.xy = (0..walkers.len()).map(|i| crowd.locate(i, 0.0).0).collect();
        Ok(crowd)
    }

    pub fn len(&self) -> usize {
        self.s.len()
    }

    pub fn is_empty(&self) -> bool {
        self.s.is_empty()
    }

    pub fn radius(&self) -> &[f64] {
        &self.radius
    }

    /// (point, unit right-hand normal) of person `i`'s path at arc length `s`.
    pub fn locate(&self, i: usize, s: f64) -> ([f64; 2], [f64; 2]) {
        let (m, total) = (self.m, self.total[i]);
        let s = if self.looped[i] {
            modulo(s, if total > 0.0 { total } else { 1.0 })
        } else {
            s.min(total)
        };
        let cum = &self.cum[i * m..(i + 1) * m];
        let passed = cum.iter().filter(|&&c| c <= s).count();
        let k = passed.saturating_sub(1).min(m - 2);
        let (c0, c1) = (cum[k], cum[k + 1]);
        let span = if c1.is_finite() && c1 > c0 {
            c1 - c0
        } else {
            1.0
        };
        let t = ((s - c0) / span).clamp(0.0, 1.0);
        let (a, b) = (self.points[i * m + k], self.points[i * m + k + 1]);
        let d = [b[0] - a[0], b[1] - a[1]];
        let norm = d[0].hypot(d[1]);
        let norm = if norm > 0.0 { norm } else { 1.0 };
        (
            [a[0] + t * d[0], a[1] + t * d[1]],
            [d[1] / norm, -d[0] / norm],
        )
    }

    /// Person `i` at arc length `s`, `shift` to the right of the path.
    fn place(&self, i: usize, s: f64, shift: f64) -> [f64; 2] {
        let (p, right) = self.locate(i, s);
        [p[0] + shift * right[0], p[1] + shift * right[1]]
    }

    /// Everyone steps on for `dt` seconds (see the module's description), the robot's
    /// footprint of half sizes `half` standing at `pose`.
    pub fn step(&mut self, dt: f64, pose: [f64; 3], half: [f64; 2], walls: &SegmentIndex) {
        let sidestepping = self.sidestep.iter().any(|&v| v > 0.0);
        let step = LATERAL * dt;
        for i in 0..self.len() {
            let (s, shift, side) = (self.s[i], self.shift[i], self.sidestep[i]);
            let ahead = s + self.speed[i] * dt;
            // In order of preference: walk on (drifting back to the path), walk on stepping
            // right, or left, stand stepping right, or left, back off along the path, wait.
            let candidates: &[(f64, f64)] = if sidestepping {
                let right = (shift + step).min(side);
                let left = (shift - step).max(-side);
                let sign = if shift > 0.0 {
                    1.0
                } else if shift < 0.0 {
                    -1.0
                } else {
                    0.0
                };
                let back = shift - sign * shift.abs().min(step / 2.0);
                let retreat = if side > 0.0 {
                    s - self.speed[i] * dt
                } else {
                    s
                };
                &[
                    (ahead, back),
                    (ahead, right),
                    (ahead, left),
                    (s, right),
                    (s, left),
                    (retreat, shift),
                    (s, shift),
                ]
            } else {
                &[(ahead, shift), (s, shift)]
            };
            let clear = self.radius[i] + KEEP;
            let last = candidates.len() - 1;
            let mut chosen = (candidates[last], self.place(i, s, shift));
            for (j, &(cs, cshift)) in candidates[..last].iter().enumerate() {
                let xy = self.place(i, cs, cshift);
                if footprint_distance(pose, half, xy) <= clear {
                    continue;
                }
                if side > 0.0 && walls.clearance(xy[0], xy[1], 1.0) <= self.radius[i] {
                    continue; // off their path, people avoid the walls
                }
                if j == 0 && sidestepping && !self.way_clear(i, pose, half) {
                    continue; // the robot in the way: no drifting back
                }
                chosen = ((cs, cshift), xy);
                break;
            }
            let ((cs, cshift), xy) = chosen;
            (self.s[i], self.shift[i], self.xy[i]) = (cs, cshift, xy);
        }
    }

    /// Is the robot out of person `i`'s way at a quarter, a half, three quarters and all of
    /// `LOOK` metres ahead on the path?
    fn way_clear(&self, i: usize, pose: [f64; 3], half: [f64; 2]) -> bool {
        let way = (1..=4)
            .map(|k| {
                let look = LOOK * k as f64 / 4.0;
                let there = self.place(i, self.s[i] + look, self.shift[i]);
                footprint_distance(pose, half, there)
            })
            .fold(f64::INFINITY, f64::min);
        way > self.radius[i] + 0.3
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walls() -> SegmentIndex {
        SegmentIndex::new(vec![[0.0, 0.0, 10.0, 0.0], [0.0, 6.0, 10.0, 6.0]], 1.0).unwrap()
    }

    /// A path from (1, 3) to (9, 3) padded to `m` points.
    fn line(m: usize) -> (Vec<[f64; 2]>, Vec<f64>) {
        let mut points = vec![[1.0, 3.0], [9.0, 3.0]];
        let mut cum = vec![0.0, 8.0];
        points.resize(m, [9.0, 3.0]);
        cum.resize(m, f64::INFINITY);
        (points, cum)
    }

    fn walker<'a>(
        points: &'a [[f64; 2]],
        cum: &'a [f64],
        sidestep: f64,
        looped: bool,
    ) -> Walker<'a> {
        Walker {
            points,
            cum,
            total: 8.0,
            looped,
            speed: 1.0,
            radius: 0.25,
            sidestep,
        }
    }

    fn crowd(sidestep: f64, looped: bool) -> Crowd {
        let (points, cum) = line(3);
        Crowd::new(&[walker(&points, &cum, sidestep, looped)]).unwrap()
    }

    const FAR: [f64; 3] = [5.0, 5.5, 0.0];
    const HALF: [f64; 2] = [0.35, 0.35];

    #[test]
    fn a_person_walks_their_path_and_stops_at_its_end() {
        let mut c = crowd(0.0, false);
        for _ in 0..30 {
            c.step(0.1, FAR, HALF, &walls());
        }
        assert!((c.xy[0][0] - 4.0).abs() < 1e-12, "{:?}", c.xy[0]); // 3 s at 1 m/s
        for _ in 0..100 {
            c.step(0.1, FAR, HALF, &walls());
        }
        assert_eq!(c.xy[0], [9.0, 3.0]);
    }

    #[test]
    fn a_looping_person_comes_back() {
        let c = crowd(0.0, true);
        // 8 m along a looping path of 8 m is its start again; 10 m is 2 m in.
        assert_eq!(c.locate(0, 8.0).0, [1.0, 3.0]);
        assert!((c.locate(0, 10.0).0[0] - 3.0).abs() < 1e-12);
        assert!((c.locate(0, -1.0).0[0] - 8.0).abs() < 1e-12);
        assert_eq!(c.locate(0, 2.0).1, [0.0, -1.0]); // walking +x, the right is -y
    }

    #[test]
    fn a_person_waits_for_the_robot_in_the_way() {
        let mut c = crowd(0.0, false);
        let robot = [2.5, 3.0, 0.0]; // its back at 2.15: the person (0.25) waits 5 cm off
        for _ in 0..20 {
            c.step(0.1, robot, HALF, &walls());
        }
        let gap = footprint_distance(robot, HALF, c.xy[0]) - 0.25;
        assert!(gap > KEEP && gap < KEEP + 0.1 + 1e-9, "{gap}");
    }

    #[test]
    fn a_person_who_may_sidestep_passes_the_robot_and_returns_to_the_path() {
        let mut c = crowd(0.8, false);
        let robot = [5.0, 3.0, 0.0];
        let mut widest: f64 = 0.0;
        for _ in 0..150 {
            c.step(0.1, robot, HALF, &walls());
            widest = widest.max((c.xy[0][1] - 3.0).abs());
            assert!(footprint_distance(robot, HALF, c.xy[0]) > 0.25 + KEEP);
        }
        assert_eq!(c.xy[0], [9.0, 3.0]);
        assert!(
            (0.35 + 0.25 + KEEP..=0.8 + 1e-12).contains(&widest),
            "{widest}"
        );
    }

    #[test]
    fn numpy_modulo() {
        assert_eq!(modulo(-1.0, 8.0), 7.0);
        assert_eq!(modulo(17.0, 8.0), 1.0);
        assert_eq!(modulo(16.0, 8.0), 0.0);
    }

    #[test]
    fn paths_of_different_lengths_are_refused() {
        let ((p3, c3), (p4, c4)) = (line(3), line(4));
        let e =
            Crowd::new(&[walker(&p3, &c3, 0.0, true), walker(&p4, &c4, 0.0, true)]).unwrap_err();
        assert!(e.to_string().contains("person 1"), "{e}");
    }
}
