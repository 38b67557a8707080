//! 2-D geometry of the simulated world: a uniform-grid index over line segments, laser ray
//! casting against segments and circles, and exact footprint collision tests.

use serde::{Deserialize, Serialize};

use crate::Error;

/// A segment (x0, y0) -> (x1, y1).
pub type Segment = [f64; 4];

/// Line segments bucketed in a uniform grid, so that a ray visits only the cells it crosses
/// (Amanatides & Woo traversal) and a footprint only the cells it covers.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SegmentIndex {
    segments: Vec<Segment>,
    origin: [f64; 2],
    cell: f64,
    nx: usize,
    ny: usize,
    /// CSR layout: the segments of cell c are items[starts[c]..starts[c + 1]].
    starts: Vec<u32>,
    items: Vec<u32>,
}

/// Parameter t >= 0 along the ray (o + t d, |d| = 1) where it meets the segment, if it does.
#[inline]
fn ray_segment(o: [f64; 2], d: [f64; 2], s: &Segment) -> Option<f64> {
    let (ex, ey) = (s[2] - s[0], s[3] - s[1]);
    let denom = d[0] * ey - d[1] * ex;
    if denom.abs() < 1e-15 {
        return None;
    }
    let (wx, wy) = (s[0] - o[0], s[1] - o[1]);
    let t = (wx * ey - wy * ex) / denom;
    let u = (wx * d[1] - wy * d[0]) / denom;
    (t >= 0.0 && (0.0..=1.0).contains(&u)).then_some(t)
}

/// Parameter t >= 0 where the ray enters the circle (cx, cy, r), if it does.
#[inline]
pub fn ray_circle(o: [f64; 2], d: [f64; 2], c: &[f64; 3]) -> Option<f64> {
    let (fx, fy) = (o[0] - c[0], o[1] - c[1]);
    let b = fx * d[0] + fy * d[1];
    let cc = fx * fx + fy * fy - c[2] * c[2];
    let disc = b * b - cc;
    if disc < 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    let t0 = -b - sq;
    if t0 >= 0.0 {
        Some(t0)
    } else if -b + sq >= 0.0 {
        Some(0.0) // the origin is inside the circle
    } else {
        None
    }
}

/// Distance from the point `p` to the rectangle of half sizes `half` = (length / 2,
/// width / 2) at `pose` = (x, y, yaw); 0 inside. (The arc check has its own, squared and
/// without `hypot`, for speed; this one matches numpy's `hypot` bit for bit.)
pub fn footprint_distance(pose: [f64; 3], half: [f64; 2], p: [f64; 2]) -> f64 {
    let (c, s) = (pose[2].cos(), pose[2].sin());
    let (dx, dy) = (p[0] - pose[0], p[1] - pose[1]);
    let (lx, ly) = (c * dx + s * dy, -s * dx + c * dy);
    let ex = (lx.abs() - half[0]).max(0.0);
    let ey = (ly.abs() - half[1]).max(0.0);
    ex.hypot(ey)
}

/// Do the closed segments p and q intersect?
pub fn segments_intersect(p: &Segment, q: &Segment) -> bool {
    let orient = |ax: f64, ay: f64, bx: f64, by: f64, cx: f64, cy: f64| {
        let v = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
        if v.abs() < 1e-12 {
            0
        } else if v > 0.0 {
            1
        } else {
            -1
        }
    };
    let on = |ax: f64, ay: f64, bx: f64, by: f64, cx: f64, cy: f64| {
        cx >= ax.min(bx) - 1e-12
            && cx <= ax.max(bx) + 1e-12
            && cy >= ay.min(by) - 1e-12
            && cy <= ay.max(by) + 1e-12
    };
    let o1 = orient(p[0], p[1], p[2], p[3], q[0], q[1]);
    let o2 = orient(p[0], p[1], p[2], p[3], q[2], q[3]);
    let o3 = orient(q[0], q[1], q[2], q[3], p[0], p[1]);
    let o4 = orient(q[0], q[1], q[2], q[3], p[2], p[3]);
    if o1 != o2 && o3 != o4 {
        return true;
    }
    (o1 == 0 && on(p[0], p[1], p[2], p[3], q[0], q[1]))
        || (o2 == 0 && on(p[0], p[1], p[2], p[3], q[2], q[3]))
        || (o3 == 0 && on(q[0], q[1], q[2], q[3], p[0], p[1]))
        || (o4 == 0 && on(q[0], q[1], q[2], q[3], p[2], p[3]))
}

/// Is the point inside the polygon (even-odd rule)?
pub fn point_in_polygon(x: f64, y: f64, poly: &[[f64; 2]]) -> bool {
    let mut inside = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a[1] > y) != (b[1] > y) && x < a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]) {
            inside = !inside;
        }
    }
    inside
}

/// Squared distance from a point to a segment.
pub fn point_segment_dist2(x: f64, y: f64, s: &Segment) -> f64 {
    let (ex, ey) = (s[2] - s[0], s[3] - s[1]);
    let len2 = ex * ex + ey * ey;
    let t = if len2 > 0.0 {
        (((x - s[0]) * ex + (y - s[1]) * ey) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (px, py) = (s[0] + t * ex - x, s[1] + t * ey - y);
    px * px + py * py
}

impl SegmentIndex {
    /// Builds the index; `cell` is the grid pitch in metres (about the typical segment length
    /// works well).
    pub fn new(segments: Vec<Segment>, cell: f64) -> Result<Self, Error> {
        if !(cell.is_finite() && cell > 0.0) {
            return Err(Error::InvalidParameter(format!(
                "cell size must be positive, got {cell}"
            )));
        }
        if let Some(i) = segments
            .iter()
            .position(|s| s.iter().any(|v| !v.is_finite()))
        {
            return Err(Error::NonFinite(format!("segment {i} = {:?}", segments[i])));
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for s in &segments {
            for (k, v) in [s[0], s[1], s[2], s[3]].iter().enumerate() {
                lo[k % 2] = lo[k % 2].min(*v);
                hi[k % 2] = hi[k % 2].max(*v);
            }
        }
        if segments.is_empty() {
            (lo, hi) = ([0.0, 0.0], [cell, cell]);
        }
        // At most 2^14 cells a side: a coarser pitch for a huge world.
        let span = (hi[0] - lo[0]).max(hi[1] - lo[1]);
        let cell = cell.max(span / 16383.0);
        let nx = ((hi[0] - lo[0]) / cell).floor() as usize + 1;
        let ny = ((hi[1] - lo[1]) / cell).floor() as usize + 1;
        let mut index = SegmentIndex {
            segments,
            origin: lo,
            cell,
            nx,
            ny,
            starts: Vec::new(),
            items: Vec::new(),
        };
        let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); nx * ny];
        for (i, s) in index.segments.iter().enumerate() {
            // Every cell the segment's bounding box covers and that the segment touches; the
            // box grown by the cells' tolerance, so that a segment on a cell's edge belongs to
            // the cells on both sides (what touches does not then depend on the pitch).
            let eps = 1e-9 * index.cell;
            let (c0, r0) = index.cell_of(s[0].min(s[2]) - eps, s[1].min(s[3]) - eps);
            let (c1, r1) = index.cell_of(s[0].max(s[2]) + eps, s[1].max(s[3]) + eps);
            for r in r0..=r1 {
                for c in c0..=c1 {
                    if index.segment_touches_cell(s, c, r) {
                        buckets[r * nx + c].push(i as u32);
                    }
                }
            }
        }
        index.starts.push(0);
        for b in &buckets {
            index.items.extend_from_slice(b);
            index.starts.push(index.items.len() as u32);
        }
        Ok(index)
    }

    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    fn cell_of(&self, x: f64, y: f64) -> (usize, usize) {
        let c = ((x - self.origin[0]) / self.cell)
            .floor()
            .clamp(0.0, (self.nx - 1) as f64) as usize;
        let r = ((y - self.origin[1]) / self.cell)
            .floor()
            .clamp(0.0, (self.ny - 1) as f64) as usize;
        (c, r)
    }

    fn cell_box(&self, c: usize, r: usize) -> [f64; 4] {
        let x0 = self.origin[0] + c as f64 * self.cell;
        let y0 = self.origin[1] + r as f64 * self.cell;
        [x0, y0, x0 + self.cell, y0 + self.cell]
    }

    fn segment_touches_cell(&self, s: &Segment, c: usize, r: usize) -> bool {
        let b = self.cell_box(c, r);
        let eps = 1e-9 * self.cell;
        let inside = |x: f64, y: f64| {
            x >= b[0] - eps && x <= b[2] + eps && y >= b[1] - eps && y <= b[3] + eps
        };
        if inside(s[0], s[1]) || inside(s[2], s[3]) {
            return true;
        }
        let edges = [
            [b[0], b[1], b[2], b[1]],
            [b[2], b[1], b[2], b[3]],
            [b[2], b[3], b[0], b[3]],
            [b[0], b[3], b[0], b[1]],
        ];
        edges.iter().any(|e| segments_intersect(s, e))
    }

    fn bucket(&self, c: usize, r: usize) -> &[u32] {
        let k = r * self.nx + c;
        &self.items[self.starts[k] as usize..self.starts[k + 1] as usize]
    }

    /// Distance along the ray from (x, y) at `angle` to the nearest segment, or `max_range`.
    pub fn cast(&self, x: f64, y: f64, angle: f64, max_range: f64, stamp: &mut Stamp) -> f64 {
        self.cast_along([x, y], [angle.cos(), angle.sin()], max_range, stamp)
    }

    /// [`SegmentIndex::cast`] from `o` along the unit direction `d`.
    fn cast_along(&self, o: [f64; 2], d: [f64; 2], max_range: f64, stamp: &mut Stamp) -> f64 {
        stamp.next(self.segments.len());
        let mut best = max_range;
        // Clip the ray to the grid's box, then walk its cells in order.
        let (lo, hi) = (
            self.origin,
            [
                self.origin[0] + self.nx as f64 * self.cell,
                self.origin[1] + self.ny as f64 * self.cell,
            ],
        );
        let (mut t_enter, mut t_exit) = (0.0f64, max_range);
        for k in 0..2 {
            if d[k].abs() < 1e-15 {
                if o[k] < lo[k] || o[k] > hi[k] {
                    return max_range;
                }
            } else {
                let (a, b) = ((lo[k] - o[k]) / d[k], (hi[k] - o[k]) / d[k]);
                t_enter = t_enter.max(a.min(b));
                t_exit = t_exit.min(a.max(b));
            }
        }
        if t_enter > t_exit {
            return max_range;
        }
        let px = o[0] + t_enter * d[0];
        let py = o[1] + t_enter * d[1];
        let (mut c, mut r) = self.cell_of(px, py);
        let step_x: isize = if d[0] > 0.0 { 1 } else { -1 };
        let step_y: isize = if d[1] > 0.0 { 1 } else { -1 };
        let next_boundary = |i: usize, step: isize, origin: f64| {
            origin + (i as f64 + if step > 0 { 1.0 } else { 0.0 }) * self.cell
        };
        let mut t_max_x = if d[0].abs() < 1e-15 {
            f64::INFINITY
        } else {
            (next_boundary(c, step_x, lo[0]) - o[0]) / d[0]
        };
        let mut t_max_y = if d[1].abs() < 1e-15 {
            f64::INFINITY
        } else {
            (next_boundary(r, step_y, lo[1]) - o[1]) / d[1]
        };
        let t_delta_x = if d[0].abs() < 1e-15 {
            f64::INFINITY
        } else {
            self.cell / d[0].abs()
        };
        let t_delta_y = if d[1].abs() < 1e-15 {
            f64::INFINITY
        } else {
            self.cell / d[1].abs()
        };
        loop {
            for &i in self.bucket(c, r) {
                if stamp.seen(i as usize) {
                    continue;
                }
                if let Some(t) = ray_segment(o, d, &self.segments[i as usize]) {
                    best = best.min(t);
                }
            }
            // A hit inside the current cell cannot be beaten by a later cell.
            let cell_exit = t_max_x.min(t_max_y);
            if best <= cell_exit || cell_exit > t_exit {
                return best;
            }
            if t_max_x < t_max_y {
                let nc = c as isize + step_x;
                if nc < 0 || nc >= self.nx as isize {
                    return best;
                }
                c = nc as usize;
                t_max_x += t_delta_x;
            } else {
                let nr = r as isize + step_y;
                if nr < 0 || nr >= self.ny as isize {
                    return best;
                }
                r = nr as usize;
                t_max_y += t_delta_y;
            }
        }
    }

    /// A whole scan from pose (x, y, yaw): ranges at the given bearings (robot frame), against
    /// the segments and the circles (cx, cy, r), clipped to `max_range`.
    ///
    /// With few segments (at most one for every [`BEAMS_PER_SEGMENT`] beams) the scan goes
    /// segment by segment, testing each against the beams within its angular extent, as it
    /// does the circles; otherwise beam by beam through the grid. Either way a range is the
    /// least of the same `ray_segment` values, so the two give the same ranges to the bit.
    pub fn scan(
        &self,
        pose: [f64; 3],
        bearings: &[f64],
        max_range: f64,
        circles: &[[f64; 3]],
        out: &mut [f64],
    ) {
        let o = [pose[0], pose[1]];
        let dirs: Vec<[f64; 2]> = bearings
            .iter()
            .map(|&b| {
                let a = pose[2] + b;
                [a.cos(), a.sin()]
            })
            .collect();
        if self.segments.len() * BEAMS_PER_SEGMENT <= bearings.len() {
            out.fill(max_range);
            for s in &self.segments {
                let (centre, half) = segment_extent(o, s);
                let runs = beams_within(bearings, centre - pose[2], half);
                shade(out, &dirs, runs, |d| ray_segment(o, d, s));
            }
        } else {
            let mut stamp = Stamp::default();
            for (r, &d) in out.iter_mut().zip(&dirs) {
                *r = self.cast_along(o, d, max_range, &mut stamp);
            }
        }
        for c in circles {
            let (dx, dy) = (c[0] - o[0], c[1] - o[1]);
            let dist = dx.hypot(dy);
            if dist - c[2] >= max_range {
                continue;
            }
            let half = if dist <= c[2] {
                std::f64::consts::PI
            } else {
                (c[2] / dist).asin()
            };
            let runs = beams_within(bearings, dy.atan2(dx) - pose[2], half);
            shade(out, &dirs, runs, |d| ray_circle(o, d, c));
        }
    }

    /// Does the closed polygon (a footprint) touch any segment: an edge crossing, or a segment
    /// lying wholly inside it?
    pub fn touches_polygon(&self, poly: &[[f64; 2]]) -> bool {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in poly {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let (c0, r0) = self.cell_of(lo[0], lo[1]);
        let (c1, r1) = self.cell_of(hi[0], hi[1]);
        let n = poly.len();
        for r in r0..=r1 {
            for c in c0..=c1 {
                for &i in self.bucket(c, r) {
                    let s = &self.segments[i as usize];
                    if point_in_polygon(s[0], s[1], poly) {
                        return true;
                    }
                    for k in 0..n {
                        let e = [
                            poly[k][0],
                            poly[k][1],
                            poly[(k + 1) % n][0],
                            poly[(k + 1) % n][1],
                        ];
                        if segments_intersect(s, &e) {
                            return true;
                        }
                    }
                }
            }
        }
        false
    }

    /// Distance from a point to the nearest segment within `radius` (or `radius` if none).
    pub fn clearance(&self, x: f64, y: f64, radius: f64) -> f64 {
        let (c0, r0) = self.cell_of(x - radius, y - radius);
        let (c1, r1) = self.cell_of(x + radius, y + radius);
        let mut best = radius * radius;
        for r in r0..=r1 {
            for c in c0..=c1 {
                for &i in self.bucket(c, r) {
                    best = best.min(point_segment_dist2(x, y, &self.segments[i as usize]));
                }
            }
        }
        best.sqrt()
    }
}

/// A scan goes segment by segment when it has at least this many beams a segment (see
/// [`SegmentIndex::scan`]): a segment costs two `atan2` and a test of each beam within its
/// extent, a beam through the grid a walk through its cells up to its first hit. With Dav's
/// 361 beams every world of the thesis (4-130 segments) goes by segment; BARN's (2,500, where
/// each beam stops within a few cells) keeps the grid.
pub const BEAMS_PER_SEGMENT: usize = 2;

/// The direction (world frame) of the middle of the segment `s` seen from `o`, and half the
/// angle it subtends: every ray from `o` that meets it lies within. A segment that subtends
/// nearly a half turn or more (`o` on it or beside it) is given the whole turn.
fn segment_extent(o: [f64; 2], s: &Segment) -> (f64, f64) {
    let (a, b) = ([s[0] - o[0], s[1] - o[1]], [s[2] - o[0], s[3] - o[1]]);
    let from = a[1].atan2(a[0]);
    let span = (b[1].atan2(b[0]) - from + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
        - std::f64::consts::PI;
    let touching = a[0].hypot(a[1]) < 1e-9 || b[0].hypot(b[1]) < 1e-9;
    if touching || span.abs() >= 3.0 {
        (from, std::f64::consts::PI)
    } else {
        (from + span / 2.0, span.abs() / 2.0)
    }
}

/// The runs of the sorted `bearings` within `half` (plus a hair) of `centre`, taken a turn
/// either way: a half of pi or more is every bearing, once.
fn beams_within(
    bearings: &[f64],
    centre: f64,
    half: f64,
) -> impl Iterator<Item = std::ops::Range<usize>> + '_ {
    let whole = half >= std::f64::consts::PI;
    let centre =
        (centre + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    (-1..=1).filter_map(move |k: i32| {
        if whole {
            return (k == 0).then_some(0..bearings.len());
        }
        let mid = centre + k as f64 * std::f64::consts::TAU;
        let lo = bearings.partition_point(|&b| b < mid - half - 1e-12);
        let hi = bearings.partition_point(|&b| b <= mid + half + 1e-12);
        (lo < hi).then_some(lo..hi)
    })
}

/// Brings each range of the beams in `runs` down to where the beam along `dirs` meets a
/// shape (`hit`: the distance, if it does).
fn shade(
    out: &mut [f64],
    dirs: &[[f64; 2]],
    runs: impl Iterator<Item = std::ops::Range<usize>>,
    hit: impl Fn([f64; 2]) -> Option<f64>,
) {
    for run in runs {
        for (r, &d) in out[run.clone()].iter_mut().zip(&dirs[run]) {
            if let Some(t) = hit(d) {
                *r = r.min(t);
            }
        }
    }
}

/// Marks which segments one ray has already tested (a segment may lie in many cells).
#[derive(Default)]
pub struct Stamp {
    marks: Vec<u32>,
    current: u32,
}

impl Stamp {
    fn next(&mut self, n: usize) {
        if self.marks.len() < n {
            self.marks.resize(n, 0);
        }
        self.current = self.current.wrapping_add(1);
        if self.current == 0 {
            self.marks.iter_mut().for_each(|m| *m = 0);
            self.current = 1;
        }
    }

    #[inline]
    fn seen(&mut self, i: usize) -> bool {
        let was = self.marks[i] == self.current;
        self.marks[i] = self.current;
        was
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Uniform numbers in [0, 1) from a xorshift generator seeded with `seed`.
    fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % 1_000_000) as f64 / 1_000_000.0
        }
    }

    fn box_world() -> SegmentIndex {
        // A 10 x 6 box.
        let segs = vec![
            [0.0, 0.0, 10.0, 0.0],
            [10.0, 0.0, 10.0, 6.0],
            [10.0, 6.0, 0.0, 6.0],
            [0.0, 6.0, 0.0, 0.0],
        ];
        SegmentIndex::new(segs, 1.0).unwrap()
    }

    #[test]
    fn a_wall_on_a_cell_edge_touches_whatever_the_pitch() {
        // A box's right wall at x = 10 lies on an edge of the grid for pitches 0.5, 1 and 2;
        // a footprint 2e-14 m short of it touches it (the segment tests' 1e-12 tolerance)
        // for every pitch, as it does for a pitch that puts the wall inside a cell.
        let walls = vec![
            [0.0, 0.0, 10.0, 0.0],
            [10.0, 0.0, 10.0, 6.0],
            [10.0, 6.0, 0.0, 6.0],
            [0.0, 6.0, 0.0, 0.0],
        ];
        let x = 10.0 - 2e-14;
        let near = [[x, 1.85], [9.3, 1.85], [9.3, 1.15], [x, 1.15]];
        let off = near.map(|[px, py]| [px - 1e-3, py]);
        for cell in [0.5, 1.0, 1.94, 2.0, 3.0] {
            let idx = SegmentIndex::new(walls.clone(), cell).unwrap();
            assert!(idx.touches_polygon(&near), "pitch {cell}");
            assert!(!idx.touches_polygon(&off), "pitch {cell}");
        }
    }

    #[test]
    fn ranges_in_a_box_match_hand_computed_distances() {
        let idx = box_world();
        let mut st = Stamp::default();
        let (x, y) = (2.0, 1.5);
        assert!((idx.cast(x, y, 0.0, 50.0, &mut st) - 8.0).abs() < 1e-12);
        assert!((idx.cast(x, y, std::f64::consts::FRAC_PI_2, 50.0, &mut st) - 4.5).abs() < 1e-12);
        assert!((idx.cast(x, y, std::f64::consts::PI, 50.0, &mut st) - 2.0).abs() < 1e-12);
        // 45 degrees: hits the top wall at y = 6 after 4.5 / sin 45.
        let want = 4.5 * std::f64::consts::SQRT_2;
        assert!((idx.cast(x, y, std::f64::consts::FRAC_PI_4, 50.0, &mut st) - want).abs() < 1e-9);
        assert_eq!(idx.cast(x, y, 0.0, 3.0, &mut st), 3.0);
    }

    #[test]
    fn the_index_agrees_with_brute_force_on_random_segments() {
        let mut rnd = uniform(12345);
        let segs: Vec<Segment> = (0..300)
            .map(|_| {
                let (x, y) = (rnd() * 40.0, rnd() * 30.0);
                [x, y, x + (rnd() - 0.5) * 4.0, y + (rnd() - 0.5) * 4.0]
            })
            .collect();
        let idx = SegmentIndex::new(segs.clone(), 1.3).unwrap();
        let mut st = Stamp::default();
        for _ in 0..2000 {
            let (x, y, a) = (rnd() * 44.0 - 2.0, rnd() * 34.0 - 2.0, rnd() * 6.3);
            let d = [a.cos(), a.sin()];
            let brute = segs
                .iter()
                .filter_map(|s| ray_segment([x, y], d, s))
                .fold(25.0f64, f64::min);
            let got = idx.cast(x, y, a, 25.0, &mut st);
            assert!(
                (got - brute).abs() < 1e-9,
                "{got} vs {brute} from ({x}, {y}) at {a}"
            );
        }
    }

    #[test]
    fn a_scan_segment_by_segment_gives_the_grid_s_ranges_to_the_bit() {
        let mut rnd = uniform(777);
        let mut segs: Vec<Segment> = (0..80)
            .map(|_| {
                let (x, y) = (rnd() * 20.0, rnd() * 15.0);
                [x, y, x + (rnd() - 0.5) * 6.0, y + (rnd() - 0.5) * 6.0]
            })
            .collect();
        segs.push([3.0, 3.0, 3.0, 3.0]); // a point
        let idx = SegmentIndex::new(segs.clone(), 1.0).unwrap();
        let n = 361;
        assert!(
            segs.len() * BEAMS_PER_SEGMENT <= n,
            "the scan must go by segment"
        );
        let step = std::f64::consts::TAU / (n - 1) as f64;
        let bearings: Vec<f64> = (0..n)
            .map(|i| -std::f64::consts::PI + i as f64 * step)
            .collect();
        // poses anywhere, with any yaw (unwrapped too), on a segment's end and on its middle
        let mut poses: Vec<[f64; 3]> = (0..300)
            .map(|_| [rnd() * 24.0 - 2.0, rnd() * 19.0 - 2.0, (rnd() - 0.5) * 20.0])
            .collect();
        let s = segs[0];
        poses.push([s[0], s[1], 0.3]);
        poses.push([(s[0] + s[2]) / 2.0, (s[1] + s[3]) / 2.0, -2.0]);
        poses.push([3.0, 3.0, 1.0]);
        let (mut out, mut st) = (vec![0.0; n], Stamp::default());
        let mut hits = 0;
        for p in poses {
            idx.scan(p, &bearings, 12.0, &[], &mut out);
            for (i, &b) in bearings.iter().enumerate() {
                let grid = idx.cast(p[0], p[1], p[2] + b, 12.0, &mut st);
                assert_eq!(out[i].to_bits(), grid.to_bits(), "beam {i} from {p:?}");
                hits += usize::from(out[i] < 12.0);
            }
        }
        assert!(hits > 50_000, "{hits} beams hit a segment");
    }

    #[test]
    fn scans_see_circles_only_where_they_are() {
        let idx = box_world();
        let step = std::f64::consts::PI / 360.0;
        let bearings: Vec<f64> = (0..361)
            .map(|i| -std::f64::consts::FRAC_PI_2 + i as f64 * step)
            .collect();
        let circles = [[6.0, 1.5, 0.5]];
        let mut out = vec![0.0; 361];
        idx.scan([2.0, 1.5, 0.0], &bearings, 50.0, &circles, &mut out);
        // Straight ahead hits the circle's near side; brute force agrees on every beam.
        assert!((out[180] - 3.5).abs() < 1e-12);
        let mut st = Stamp::default();
        for (i, &b) in bearings.iter().enumerate() {
            let d = [b.cos(), b.sin()];
            let circle = ray_circle([2.0, 1.5], d, &circles[0]).unwrap_or(f64::INFINITY);
            let want = idx.cast(2.0, 1.5, b, 50.0, &mut st).min(circle);
            assert!((out[i] - want).abs() < 1e-12, "beam {i}");
        }
    }

    #[test]
    fn circles_block_rays() {
        let c = [5.0, 0.0, 1.0];
        assert_eq!(ray_circle([0.0, 0.0], [1.0, 0.0], &c), Some(4.0));
        assert_eq!(ray_circle([0.0, 0.0], [-1.0, 0.0], &c), None);
        assert_eq!(ray_circle([5.0, 0.5], [1.0, 0.0], &c), Some(0.0));
    }

    #[test]
    fn footprint_contact() {
        let idx = box_world();
        let square = |cx: f64, cy: f64, h: f64| {
            [
                [cx - h, cy - h],
                [cx + h, cy - h],
                [cx + h, cy + h],
                [cx - h, cy + h],
            ]
        };
        assert!(!idx.touches_polygon(&square(5.0, 3.0, 0.35)));
        assert!(
            idx.touches_polygon(&square(0.35, 3.0, 0.35)),
            "touching the wall is contact"
        );
        assert!(idx.touches_polygon(&square(9.9, 3.0, 0.35)));
        let inner = SegmentIndex::new(vec![[4.9, 2.9, 5.1, 3.1]], 1.0).unwrap();
        assert!(
            inner.touches_polygon(&square(5.0, 3.0, 0.35)),
            "a segment inside the footprint"
        );
        assert!((idx.clearance(2.0, 1.5, 10.0) - 1.5).abs() < 1e-12);
    }
}
