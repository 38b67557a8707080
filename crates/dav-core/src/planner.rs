//! The grid planner of thesis 5.3.3-5.3.4: cost-to-go k(x) and next step b(x) by Dijkstra on
//! an 8-connected grid, with the length, turning and repulsive terms of eqs. 5.12-5.13, and
//! local re-planning inside the laser envelope (Algorithm 1).
//!
//! A state is a cell, or with a turning weight a (cell, direction of the next step) pair, so
//! that the turning between consecutive steps can be charged (it needs the direction in the
//! state). Moving from cell x in direction d costs `cell_cost[x] + beta * len(d)`, plus
//! `gamma * |turn|` (radians) between the directions of consecutive steps. Blocked cells are
//! never entered; a diagonal step may not cut the corner of a blocked cell.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use crate::Error;

/// The eight headings, counter-clockwise from east: E, NE, N, NW, W, SW, S, SE (Fig. 5.5).
pub const DIRS: [(i32, i32); 8] = [
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
];

/// An occupancy grid of `ny` rows by `nx` columns; row r, column c is index r * nx + c, with
/// the x axis along columns and y along rows.
#[derive(Clone, Debug)]
pub struct Grid {
    pub nx: usize,
    pub ny: usize,
    /// alpha c(x) + delta V(x): the cost charged for leaving cell x (eqs. 5.9, 5.13).
    pub cell_cost: Vec<f64>,
    pub blocked: Vec<bool>,
    /// beta of eq. 5.12, per cell length.
    pub beta: f64,
    /// gamma of eq. 5.12, per radian of turning; 0 plans on cells alone.
    pub gamma: f64,
    /// Bit d set when a step in direction d may arrive at the cell (precomputed from `step`).
    incoming: Vec<u8>,
}

/// k (cost to go) and b (direction index of the next step, -1 for none) per state.
#[derive(Clone, Debug)]
pub struct CostToGo {
    pub k: Vec<f64>,
    pub next: Vec<i8>,
    /// 1 (cells) or 8 (cell, direction) states per cell.
    pub per_cell: usize,
}

#[inline]
fn turn(d0: usize, d1: usize) -> f64 {
    let diff = (d0 as i32 - d1 as i32).rem_euclid(8);
    diff.min(8 - diff) as f64 * std::f64::consts::FRAC_PI_4
}

#[inline]
fn step_len(d: usize) -> f64 {
    if d % 2 == 1 {
        std::f64::consts::SQRT_2
    } else {
        1.0
    }
}

/// Costs and flags for every cell of an `ny` x `nx` grid, the costs finite and >= 0.
fn check_cells(nx: usize, ny: usize, cell_cost: &[f64], blocked: &[bool]) -> Result<(), Error> {
    if cell_cost.len() != nx * ny || blocked.len() != nx * ny {
        return Err(Error::Shape(format!(
            "a {ny} x {nx} grid needs {} costs and flags, got {} and {}",
            nx * ny,
            cell_cost.len(),
            blocked.len()
        )));
    }
    if let Some(i) = cell_cost.iter().position(|c| !(c.is_finite() && *c >= 0.0)) {
        return Err(Error::NonFinite(format!(
            "cell cost {i} = {} (costs must be finite and >= 0)",
            cell_cost[i]
        )));
    }
    Ok(())
}

impl Grid {
    pub fn new(
        nx: usize,
        ny: usize,
        cell_cost: Vec<f64>,
        blocked: Vec<bool>,
        beta: f64,
        gamma: f64,
    ) -> Result<Self, Error> {
        check_cells(nx, ny, &cell_cost, &blocked)?;
        for (name, v) in [("beta", beta), ("gamma", gamma)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::InvalidParameter(format!(
                    "{name} must be finite and >= 0, got {v}"
                )));
            }
        }
        let mut grid = Grid {
            nx,
            ny,
            cell_cost,
            blocked,
            beta,
            gamma,
            incoming: Vec::new(),
        };
        grid.incoming = (0..nx * ny).map(|cell| grid.incoming_of(cell)).collect();
        Ok(grid)
    }

    /// The directions of the allowed steps into `cell`, as bits. A step depends only on the
    /// cells it leaves and enters and, for a diagonal, the two beside it: all within one cell
    /// of where it arrives.
    fn incoming_of(&self, cell: usize) -> u8 {
        (0..8)
            .filter(|&d| self.from(cell, d).is_some())
            .fold(0u8, |m, d| m | (1 << d))
    }

    /// New costs and blocked cells (the same shape); the plan is the caller's to redo. The
    /// steps into a cell are recomputed only within one cell of a cell whose flag changed
    /// (see `incoming_of`), which is what a full rebuild would give.
    pub fn update(&mut self, cell_cost: Vec<f64>, blocked: Vec<bool>) -> Result<(), Error> {
        let (nx, ny) = (self.nx, self.ny);
        check_cells(nx, ny, &cell_cost, &blocked)?;
        let changed: Vec<usize> = (0..nx * ny)
            .filter(|&i| self.blocked[i] != blocked[i])
            .collect();
        self.cell_cost = cell_cost;
        self.blocked = blocked;
        for i in changed {
            let (c, r) = (i % nx, i / nx);
            for rr in r.saturating_sub(1)..=(r + 1).min(ny - 1) {
                for cc in c.saturating_sub(1)..=(c + 1).min(nx - 1) {
                    self.incoming[rr * nx + cc] = self.incoming_of(rr * nx + cc);
                }
            }
        }
        Ok(())
    }

    fn per_cell(&self) -> usize {
        if self.gamma > 0.0 {
            8
        } else {
            1
        }
    }

    /// The cell reached from `cell` by direction d, if the step is allowed.
    #[inline]
    pub fn step(&self, cell: usize, d: usize) -> Option<usize> {
        let (c, r) = ((cell % self.nx) as i32, (cell / self.nx) as i32);
        let (dx, dy) = DIRS[d];
        let (c2, r2) = (c + dx, r + dy);
        if c2 < 0 || r2 < 0 || c2 >= self.nx as i32 || r2 >= self.ny as i32 {
            return None;
        }
        let to = r2 as usize * self.nx + c2 as usize;
        if self.blocked[to] {
            return None;
        }
        if dx != 0 && dy != 0 {
            let side_a = r as usize * self.nx + c2 as usize;
            let side_b = r2 as usize * self.nx + c as usize;
            if self.blocked[side_a] || self.blocked[side_b] {
                return None;
            }
        }
        Some(to)
    }

    /// The cell a step in direction d arrives from, if that step is allowed (the reverse of
    /// `step`).
    #[inline]
    fn from(&self, cell: usize, d: usize) -> Option<usize> {
        let (c, r) = ((cell % self.nx) as i32, (cell / self.nx) as i32);
        let (dx, dy) = DIRS[d];
        let (c0, r0) = (c - dx, r - dy);
        if c0 < 0 || r0 < 0 || c0 >= self.nx as i32 || r0 >= self.ny as i32 {
            return None;
        }
        let src = r0 as usize * self.nx + c0 as usize;
        (!self.blocked[src] && self.step(src, d) == Some(cell)).then_some(src)
    }

    /// Full-grid plan toward `goal`: k and b for every state (Dijkstra, O(|V| log |V|)).
    pub fn plan(&self, goal: usize) -> Result<CostToGo, Error> {
        if goal >= self.nx * self.ny {
            return Err(Error::InvalidParameter(format!(
                "goal cell {goal} is outside the grid"
            )));
        }
        if self.blocked[goal] {
            return Err(Error::InvalidParameter(format!(
                "goal cell {goal} is occupied"
            )));
        }
        let per = self.per_cell();
        let mut ctg = CostToGo {
            k: vec![f64::INFINITY; self.nx * self.ny * per],
            next: vec![-1; self.nx * self.ny * per],
            per_cell: per,
        };
        let mut heap = BinaryHeap::new();
        // The goal: no further step is charged. With directions, every (goal, d) is free.
        for d in 0..per {
            ctg.k[goal * per + d] = 0.0;
            heap.push(Reverse((0u64, (goal * per + d) as u32)));
        }
        self.run(&mut ctg, &mut heap, None, goal);
        Ok(ctg)
    }

    /// Algorithm 1: recompute k and b inside `inside` (the laser envelope L(x_cur)) from the
    /// values k on its boundary B(x_cur), which stay as they are (eqs. 5.10, 5.11 with the
    /// non-informative start k_0 = 0).
    pub fn replan(&self, ctg: &mut CostToGo, inside: &[bool], goal: usize) -> Result<(), Error> {
        if inside.len() != self.nx * self.ny {
            return Err(Error::Shape(format!(
                "the envelope mask needs {} cells, got {}",
                self.nx * self.ny,
                inside.len()
            )));
        }
        let per = ctg.per_cell;
        let mut heap = BinaryHeap::new();
        for (cell, _) in inside.iter().enumerate().filter(|(_, &m)| m) {
            for d in 0..per {
                let s = cell * per + d;
                ctg.k[s] = if cell == goal { 0.0 } else { f64::INFINITY };
                ctg.next[s] = -1;
                if cell == goal {
                    heap.push(Reverse((0u64, s as u32)));
                }
            }
        }
        // Seeds: boundary states, i.e. states outside L that a cell of L can step to, whose
        // plan is still valid under the updated map (see `still_valid`).
        let mut status = vec![0u8; self.nx * self.ny * per];
        let (mut r0, mut r1, mut c0, mut c1) = (usize::MAX, 0, usize::MAX, 0);
        for (cell, _) in inside.iter().enumerate().filter(|(_, &m)| m) {
            let (r, c) = (cell / self.nx, cell % self.nx);
            (r0, r1, c0, c1) = (r0.min(r), r1.max(r), c0.min(c), c1.max(c));
        }
        if r0 == usize::MAX {
            return Ok(());
        }
        let rows = r0.saturating_sub(1)..=(r1 + 1).min(self.ny - 1);
        let ring = rows.flat_map(|r| {
            (c0.saturating_sub(1)..=(c1 + 1).min(self.nx - 1)).map(move |c| r * self.nx + c)
        });
        for cell in ring.collect::<Vec<_>>() {
            if inside[cell] || self.blocked[cell] {
                continue;
            }
            let touches = (0..8).any(|d| self.from(cell, d).is_some_and(|src| inside[src]));
            if touches {
                for d in 0..per {
                    let s = cell * per + d;
                    if ctg.k[s].is_finite() && self.still_valid(ctg, s, goal, inside, &mut status) {
                        heap.push(Reverse((ctg.k[s].to_bits(), s as u32)));
                    }
                }
            }
        }
        self.run(ctg, &mut heap, Some(inside), goal);
        Ok(())
    }

    /// Does following b(x) from state s reach the goal without entering an occupied cell?
    ///
    /// A deviation from Algorithm 1, which trusts every boundary value: a boundary cell whose
    /// old plan ran through an obstacle seen since keeps a stale, too low k, and would pull
    /// the robot back and forth (the oscillation the thesis notes). Such cells are not used
    /// as seeds. `status` memoises: 0 unknown, 1 valid, 2 invalid, 3 being followed.
    fn still_valid(
        &self,
        ctg: &CostToGo,
        s: usize,
        goal: usize,
        inside: &[bool],
        status: &mut [u8],
    ) -> bool {
        let per = ctg.per_cell;
        let mut chain = Vec::new();
        let mut cur = s;
        let verdict = loop {
            match status[cur] {
                1 => break 1,
                2 | 3 => break 2,
                _ => {}
            }
            let cell = cur / per;
            if cell == goal {
                break 1;
            }
            status[cur] = 3;
            chain.push(cur);
            let d = ctg.next[cur];
            let Some(to) = (d >= 0).then(|| self.step(cell, d as usize)).flatten() else {
                break 2;
            };
            if inside[to] {
                break 2; // its plan runs back into the region being re-planned
            }
            cur = if per == 8 {
                ctg.best_state(to, Some(d as usize), self.gamma)
            } else {
                to
            };
        };
        for c in chain {
            status[c] = verdict;
        }
        verdict == 1
    }

    /// Dijkstra backwards from the states in the heap; only cells in `inside` are updated.
    fn run(
        &self,
        ctg: &mut CostToGo,
        heap: &mut BinaryHeap<Reverse<(u64, u32)>>,
        inside: Option<&[bool]>,
        goal: usize,
    ) {
        let per = ctg.per_cell;
        let nx = self.nx as isize;
        let offset: [isize; 8] = DIRS.map(|(dx, dy)| dy as isize * nx + dx as isize);
        let mut turning = [[0.0f64; 8]; 8];
        for (a, row) in turning.iter_mut().enumerate() {
            for (b, t) in row.iter_mut().enumerate() {
                *t = if per == 8 {
                    self.gamma * turn(a, b)
                } else {
                    0.0
                };
            }
        }
        let step_cost: [f64; 8] = std::array::from_fn(|d| self.beta * step_len(d));
        while let Some(Reverse((bits, s))) = heap.pop() {
            let s = s as usize;
            let k = f64::from_bits(bits);
            if k > ctg.k[s] {
                continue;
            }
            let (cell, d_next) = (s / per, s % per);
            let mut mask = self.incoming[cell];
            // Predecessors: a step in direction d from `src` arrives at `cell`.
            while mask != 0 {
                let d = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let src = (cell as isize - offset[d]) as usize;
                if src == goal || inside.is_some_and(|m| !m[src]) {
                    continue;
                }
                let turn_cost = if cell == goal {
                    0.0
                } else {
                    turning[d][d_next]
                };
                let cand = k + self.cell_cost[src] + step_cost[d] + turn_cost;
                let t = src * per + if per == 8 { d } else { 0 };
                if cand < ctg.k[t] {
                    ctg.k[t] = cand;
                    ctg.next[t] = d as i8;
                    heap.push(Reverse((cand.to_bits(), t as u32)));
                }
            }
        }
    }
}

impl CostToGo {
    /// Best state of a cell: with directions, the one minimising k plus the turn from the
    /// direction the robot faces (`facing`, a direction index), else the cell itself.
    pub fn best_state(&self, cell: usize, facing: Option<usize>, gamma: f64) -> usize {
        if self.per_cell == 1 {
            return cell;
        }
        (0..8)
            .map(|d| {
                let extra = facing.map_or(0.0, |f| gamma * turn(f, d));
                (cell * 8 + d, self.k[cell * 8 + d] + extra)
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(s, _)| s)
            .expect("eight directions")
    }

    /// The cells of the planned path from `start` to the goal (empty if none reaches it).
    pub fn path(
        &self,
        grid: &Grid,
        start: usize,
        facing: Option<usize>,
        max_len: usize,
    ) -> Vec<usize> {
        let mut s = self.best_state(start, facing, grid.gamma);
        if !self.k[s].is_finite() {
            return Vec::new();
        }
        let mut cells = vec![start];
        while self.next[s] >= 0 && cells.len() < max_len {
            let d = self.next[s] as usize;
            let Some(to) = grid.step(s / self.per_cell, d) else {
                break;
            };
            cells.push(to);
            s = if self.per_cell == 8 {
                // Continue with the state (to, d') that the search chose when it reached `to`.
                self.best_state(to, Some(d), grid.gamma)
            } else {
                to
            };
        }
        cells
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(nx: usize, ny: usize, blocked_cells: &[usize], beta: f64, gamma: f64) -> Grid {
        let mut blocked = vec![false; nx * ny];
        for &b in blocked_cells {
            blocked[b] = true;
        }
        Grid::new(nx, ny, vec![0.0; nx * ny], blocked, beta, gamma).unwrap()
    }

    #[test]
    fn an_update_steps_as_a_grid_built_afresh() {
        let (nx, ny) = (9, 7);
        let mut g = grid(nx, ny, &[10, 11, 30], 1.0, 0.5);
        for blocked_cells in [vec![10, 11, 12, 40], vec![0, 8, 62, 40], vec![]] {
            let mut blocked = vec![false; nx * ny];
            for &b in &blocked_cells {
                blocked[b] = true;
            }
            let cost: Vec<f64> = (0..nx * ny).map(|i| (i % 5) as f64).collect();
            g.update(cost.clone(), blocked.clone()).unwrap();
            let fresh = Grid::new(nx, ny, cost, blocked, 1.0, 0.5).unwrap();
            assert_eq!(g.incoming, fresh.incoming, "{blocked_cells:?}");
            assert_eq!(g.cell_cost, fresh.cell_cost);
        }
        let bad = g.update(vec![-1.0; nx * ny], vec![false; nx * ny]);
        assert!(bad
            .unwrap_err()
            .to_string()
            .contains("costs must be finite and >= 0"));
    }

    #[test]
    fn straight_corridor_costs_its_length() {
        let g = grid(10, 1, &[], 1.0, 0.0);
        let ctg = g.plan(9).unwrap();
        for c in 0..10 {
            assert!((ctg.k[c] - (9 - c) as f64).abs() < 1e-12);
        }
        assert_eq!(ctg.next[0], 0); // east
        assert_eq!(g.plan(3).unwrap().path(&g, 0, None, 100), vec![0, 1, 2, 3]);
    }

    #[test]
    fn diagonals_cost_root_two_and_do_not_cut_corners() {
        let g = grid(3, 3, &[], 1.0, 0.0);
        let ctg = g.plan(8).unwrap();
        assert!((ctg.k[0] - 2.0 * std::f64::consts::SQRT_2).abs() < 1e-12);
        // Block the cell east of the start: the first diagonal would cut its corner.
        let g = grid(3, 3, &[1], 1.0, 0.0);
        let ctg = g.plan(4).unwrap();
        assert!((ctg.k[0] - 2.0).abs() < 1e-12, "{}", ctg.k[0]);
    }

    #[test]
    fn turning_is_charged_when_gamma_is_positive() {
        // An L-shaped route: one 90 degree turn.
        let g = grid(3, 3, &[0, 1, 3, 4], 1.0, 1.0);
        // free cells: 2 (r0,c2), 5 (r1,c2), 6, 7, 8 (row 2). From 2 to 6: up twice, then west.
        let ctg = g.plan(6).unwrap();
        let s = ctg.best_state(2, None, g.gamma);
        assert!(
            (ctg.k[s] - (4.0 + std::f64::consts::FRAC_PI_2)).abs() < 1e-12,
            "{}",
            ctg.k[s]
        );
        assert_eq!(ctg.path(&g, 2, None, 10), vec![2, 5, 8, 7, 6]);
    }

    #[test]
    fn bad_grids_are_refused() {
        assert!(Grid::new(2, 2, vec![0.0; 3], vec![false; 4], 1.0, 0.0).is_err());
        assert!(Grid::new(2, 2, vec![f64::NAN; 4], vec![false; 4], 1.0, 0.0).is_err());
        let g = grid(2, 2, &[3], 1.0, 0.0);
        assert!(g.plan(3).is_err());
        assert!(g.plan(7).is_err());
    }
}
