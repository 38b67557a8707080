//! The scripted teacher's choice of a command among driving arcs (thesis 5.4, 5.6), the whole
//! of a cycle's decision in one call (the Python `dav.nav.oracle.Oracle` owns its settings
//! and what the arcs must keep clear of; this is its rule, run where it is fast).
//!
//! Among the arcs forward that stay clear of the points for the horizon and keep the least
//! clearance they must, it takes the one that best turns towards the heading, fast and far
//! from everything, by the score -0.5 |wrap(heading - omega look_ahead)| + v / v_max +
//! 0.3 clearance. It considers only the arcs no faster than the clutter allows (the
//! trainers slowed down in tight places, 5.6: v_max clip((nearest range - half width) /
//! slow_clearance, 0.25, 1)) and than a turn towards a heading far off its nose allows (v_max
//! clip(1 - |heading| / (pi / 2), 0.2, 1)). When none of those will do, it turns on the
//! spot: towards the heading when only the heading held it back, else (boxed in: not even a
//! slower arc is safe) towards the more open side of the scan, or with `keep_turning` the way
//! it is already turning (a trainer who has begun a turn does not reverse it each time the
//! view changes), or with `turn_left_first` to the left whatever the scan (a trainer who
//! always turns the same way); the other way if that turn would hit a point within the
//! horizon, not at all if both would.

use crate::arcs::ArcCheck;
use std::f64::consts::{PI, TAU};

/// Clearances beyond this (m) count the same in the score (and let the check skip far points).
pub const CLEARANCE_CAP: f64 = 1.0;

/// The teacher's settings (see the module documentation).
#[derive(Debug, Clone)]
pub struct Teacher {
    /// Footprint, horizon, step and acceleration limits; its `start` and `cap` are set by
    /// each call.
    pub check: ArcCheck,
    /// The arcs forward (v > 0) it chooses among, as (v, omega).
    pub fan: Vec<[f64; 2]>,
    pub v_max: f64,
    pub omega_max: f64,
    /// Seconds over which an arc's turn should meet the heading.
    pub look_ahead: f64,
    /// Side clearance (m) below which it slows down.
    pub slow_clearance: f64,
    /// m/s between the speeds of the fan: an arc no faster than this creeps.
    pub speed_step: f64,
    /// The least clearance a creeping arc must keep, when smaller than the cycle's.
    pub creep_margin: Option<f64>,
    /// Held back only by the heading, it turns on the spot towards it (else: the open side).
    pub turn_to_heading: bool,
    /// A turn on the spot that would go to the open side (boxed in, or any without
    /// `turn_to_heading`) goes the way it is already turning, if it is (|omega| >= [`TURNING`]).
    pub keep_turning: bool,
    /// A turn on the spot that would go to the open side and is not kept goes left instead.
    pub turn_left_first: bool,
}

/// rad/s: a turn at least this fast counts as a turn under way (for `keep_turning`).
pub const TURNING: f64 = 0.1;

/// What a cycle of the teacher decides.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Choice {
    /// The command (v, omega) it would give.
    pub action: [f64; 2],
    /// Whether the extra command checked with the fan (the robot's own) is safe.
    pub extra_safe: Option<bool>,
}

impl Teacher {
    /// The least clearance an arc at speed `v` must keep: `least`, or at a creep the smaller
    /// creep margin.
    fn least_at(&self, least: f64, v: f64) -> f64 {
        match self.creep_margin {
            Some(creep) if v <= self.speed_step + 1e-9 => least.min(creep),
            _ => least,
        }
    }

    /// Does an arc at speed `v` with this free time and clearance stay clear for the horizon
    /// and keep what it must?
    fn safe(&self, least: f64, v: f64, (free, clear): (f64, f64)) -> bool {
        free >= self.check.horizon && clear.min(CLEARANCE_CAP) >= self.least_at(least, v)
    }

    /// Free times and clearances of `commands`, each given up once it comes nearer than it
    /// may (it is not safe, whatever else it does).
    fn clearances(
        &self,
        check: &ArcCheck,
        points: &[[f64; 2]],
        commands: &[[f64; 2]],
        least: f64,
    ) -> Vec<(f64, f64)> {
        let floors: Vec<f64> = commands
            .iter()
            .map(|c| self.least_at(least, c[0]))
            .collect();
        check.clearances(points, commands, Some(&floors))
    }

    /// The cycle's choice for the `points` its arcs must keep `least` clear of (robot frame),
    /// the scan (`ranges` at `bearings`, for the clutter and the open side), the `heading`
    /// (robot frame, rad) and the robot's `velocity` (v, omega); with an `extra` command,
    /// checked in the same pass, whether it is safe.
    #[allow(clippy::too_many_arguments)]
    pub fn choose(
        &self,
        points: &[[f64; 2]],
        ranges: &[f64],
        bearings: &[f64],
        heading: f64,
        velocity: [f64; 2],
        least: f64,
        extra: Option<[f64; 2]>,
    ) -> Choice {
        let check = ArcCheck {
            start: velocity,
            cap: CLEARANCE_CAP,
            ..self.check
        };
        let nearest = ranges.iter().copied().fold(f64::INFINITY, f64::min);
        let ratio = (nearest - self.check.half_width) / self.slow_clearance;
        let room = self.v_max * ratio.clamp(0.25, 1.0);
        let turning = self.v_max * (1.0 - heading.abs() / (PI / 2.0)).clamp(0.2, 1.0);
        let allowed = |c: &[f64; 2]| c[0] <= room + 1e-9;
        let moving: Vec<[f64; 2]> = (self.fan.iter())
            .filter(|c| allowed(c) && c[0] <= turning + 1e-9)
            .copied()
            .collect();
        let commands: Vec<[f64; 2]> = moving.iter().copied().chain(extra).collect();
        let checked = self.clearances(&check, points, &commands, least);
        let extra_safe = extra.map(|e| self.safe(least, e[0], checked[moving.len()]));
        let mut best: Option<(f64, [f64; 2])> = None;
        for (c, &result) in moving.iter().zip(&checked) {
            if !self.safe(least, c[0], result) {
                continue;
            }
            let turn_error = wrap(heading - c[1] * self.look_ahead).abs();
            let score = -0.5 * turn_error + c[0] / self.v_max + 0.3 * result.1.min(CLEARANCE_CAP);
            if best.is_none_or(|(top, _)| score > top) {
                best = Some((score, *c));
            }
        }
        let action = match best {
            Some((_, c)) => c,
            None => {
                let rest: Vec<[f64; 2]> = (self.fan.iter())
                    .filter(|c| allowed(c) && c[0] > turning + 1e-9)
                    .copied()
                    .collect();
                let checked = self.clearances(&check, points, &rest, least);
                let boxed =
                    !(rest.iter().zip(checked)).any(|(c, result)| self.safe(least, c[0], result));
                [
                    0.0,
                    self.spin(&check, points, ranges, bearings, heading, boxed),
                ]
            }
        };
        Choice { action, extra_safe }
    }

    /// The turn on the spot (omega) when no arc forward will do (see the module
    /// documentation); only a touch matters, so the check looks at the nearest points only.
    fn spin(
        &self,
        check: &ArcCheck,
        points: &[[f64; 2]],
        ranges: &[f64],
        bearings: &[f64],
        heading: f64,
        boxed: bool,
    ) -> f64 {
        let omega_now = check.start[1];
        let left = if !boxed && self.turn_to_heading {
            heading > 0.0
        } else if self.keep_turning && omega_now.abs() >= TURNING {
            omega_now > 0.0
        } else if self.turn_left_first {
            true
        } else {
            let mean = |side: fn(f64) -> bool| {
                let (sum, n) = (ranges.iter().zip(bearings))
                    .filter(|(_, &b)| side(b))
                    .fold((0.0, 0.0), |(s, n), (r, _)| (s + r, n + 1.0));
                sum / n // NaN for an empty side, which is never the more open
            };
            mean(|b| b > 0.0) >= mean(|b| b < 0.0)
        };
        let w = if left {
            self.omega_max
        } else {
            -self.omega_max
        };
        let touch = ArcCheck {
            cap: 1e-3,
            ..*check
        };
        let turns = [[0.0, w], [0.0, -w]];
        let free = touch.clearances(points, &turns, None);
        (turns.iter().zip(free))
            .find(|(_, (f, _))| *f >= self.check.horizon)
            .map_or(0.0, |(t, _)| t[1])
    }
}

/// `angle` brought into [-pi, pi).
fn wrap(angle: f64) -> f64 {
    (angle + PI).rem_euclid(TAU) - PI
}

#[cfg(test)]
mod tests {
    use super::*;

    fn teacher() -> Teacher {
        let mut fan = Vec::new();
        for i in 1..=4 {
            for j in 0..13 {
                let w = -PI / 2.0 + PI * j as f64 / 12.0;
                fan.push([0.25 * i as f64, w]);
            }
        }
        Teacher {
            check: ArcCheck {
                half_length: 0.35,
                half_width: 0.3,
                horizon: 2.0,
                dt: 0.2,
                start: [0.0, 0.0],
                limits: [f64::INFINITY, f64::INFINITY],
                cap: CLEARANCE_CAP,
            },
            fan,
            v_max: 1.0,
            omega_max: PI / 2.0,
            look_ahead: 1.0,
            slow_clearance: 0.8,
            speed_step: 0.25,
            creep_margin: None,
            turn_to_heading: true,
            keep_turning: false,
            turn_left_first: false,
        }
    }

    /// The choice from rest, keeping 0.2 m, in a scan of 181 beams over the front half of
    /// ranges `r(bearing)`.
    fn choose(r: impl Fn(f64) -> f64, heading: f64, extra: Option<[f64; 2]>) -> Choice {
        choose_by(&teacher(), r, heading, [0.0, 0.0], extra)
    }

    /// [`choose`] by `teacher` at `velocity`.
    fn choose_by(
        teacher: &Teacher,
        r: impl Fn(f64) -> f64,
        heading: f64,
        velocity: [f64; 2],
        extra: Option<[f64; 2]>,
    ) -> Choice {
        let bearings: Vec<f64> = (0..181)
            .map(|k| -PI / 2.0 + PI * k as f64 / 180.0)
            .collect();
        let ranges: Vec<f64> = bearings.iter().map(|&b| r(b)).collect();
        let points: Vec<[f64; 2]> = (ranges.iter().zip(&bearings))
            .map(|(r, b)| [r * b.cos(), r * b.sin()])
            .collect();
        teacher.choose(&points, &ranges, &bearings, heading, velocity, 0.2, extra)
    }

    #[test]
    fn in_the_open_it_drives_at_full_speed_towards_the_heading() {
        assert_eq!(choose(|_| 20.0, 0.0, None).action, [1.0, 0.0]);
        // a heading of pi/4: slowed to 0.5 m/s, turning at the fan's rate nearest pi/4 / 1 s
        let [v, w] = choose(|_| 20.0, PI / 4.0, None).action;
        assert_eq!(v, 0.5);
        assert!((w - PI / 4.0).abs() < 1e-12, "{w}");
    }

    #[test]
    fn a_wall_ahead_boxes_it_in_and_it_turns_to_the_open_side() {
        // a wall 0.6 m ahead, farther on the right than on the left
        let wall = |b: f64| (0.6 / b.cos().max(1e-3)).min(if b < 0.0 { 3.0 } else { 1.0 });
        let choice = choose(wall, 0.0, Some([0.5, 0.0]));
        assert_eq!(choice.action, [0.0, -PI / 2.0]);
        assert_eq!(choice.extra_safe, Some(false));
    }

    #[test]
    fn boxed_in_while_turning_it_keeps_the_turn_only_when_told_to() {
        // the wall of the test above, the robot already turning left on the spot
        let wall = |b: f64| (0.6 / b.cos().max(1e-3)).min(if b < 0.0 { 3.0 } else { 1.0 });
        let left = [0.0, 1.0];
        let keeping = Teacher {
            keep_turning: true,
            ..teacher()
        };
        assert_eq!(
            choose_by(&teacher(), wall, 0.0, left, None).action,
            [0.0, -PI / 2.0]
        );
        assert_eq!(
            choose_by(&keeping, wall, 0.0, left, None).action,
            [0.0, PI / 2.0]
        );
        // a turn slower than TURNING is no turn under way: the open side again
        let creeping = [0.0, 0.5 * TURNING];
        assert_eq!(
            choose_by(&keeping, wall, 0.0, creeping, None).action,
            [0.0, -PI / 2.0]
        );
    }

    #[test]
    fn boxed_in_a_left_first_teacher_turns_left_unless_it_keeps_a_right_turn() {
        // the wall of the tests above: more open on the right
        let wall = |b: f64| (0.6 / b.cos().max(1e-3)).min(if b < 0.0 { 3.0 } else { 1.0 });
        let left_first = Teacher {
            keep_turning: true,
            turn_left_first: true,
            ..teacher()
        };
        let still = [0.0, 0.0];
        assert_eq!(
            choose_by(&left_first, wall, 0.0, still, None).action,
            [0.0, PI / 2.0]
        );
        assert_eq!(
            choose_by(&left_first, wall, 0.0, [0.0, -1.0], None).action,
            [0.0, -PI / 2.0]
        );
    }

    #[test]
    fn the_robots_own_arc_is_safe_where_the_fans_are() {
        let choice = choose(|_| 20.0, 0.0, Some([0.3, 0.1]));
        assert_eq!(choice.extra_safe, Some(true));
        assert_eq!(choice.action, [1.0, 0.0]);
    }

    #[test]
    fn wrap_brings_angles_into_a_turn() {
        for (a, w) in [
            (0.0, 0.0),
            (3.0 * PI / 2.0, -PI / 2.0),
            (-5.0 * PI / 2.0, -PI / 2.0),
        ] {
            assert!((wrap(a) - w).abs() < 1e-12, "{a}: {}", wrap(a));
        }
    }
}
