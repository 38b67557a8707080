"""The grid planner against brute-force shortest paths, and re-planning around new obstacles."""

import math

import numpy as np
import pytest

from dav import _core
from dav.nav import presets
from dav.nav.planner import CostWeights, GridPlanner, HeadingSmoother, inflated, repulsion
from dav.world import parse_world
from dav.world.grid import OccupancyGrid, rasterise
from dav.world.laser import Laser
from dav.world.robot import RobotSpec
from dav.world.sim import Simulator

DIRS = [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)]


def moves(blocked):
    """All allowed steps (src, dst, direction, length) of the 8-connected grid."""
    ny, nx = blocked.shape
    out = []
    for r in range(ny):
        for c in range(nx):
            if blocked[r, c]:
                continue
            for d, (dx, dy) in enumerate(DIRS):
                r2, c2 = r + dy, c + dx
                if not (0 <= r2 < ny and 0 <= c2 < nx) or blocked[r2, c2]:
                    continue
                if dx and dy and (blocked[r, c2] or blocked[r2, c]):
                    continue  # no corner cutting
                out.append(((r, c), (r2, c2), d, math.hypot(dx, dy)))
    return out


def bellman_ford_cells(cost, blocked, goal, beta):
    k = np.full(cost.shape, np.inf)
    k[goal] = 0.0
    steps = moves(blocked)
    for _ in range(cost.size):
        changed = False
        for src, dst, _, length in steps:
            if src == goal:
                continue
            cand = k[dst] + cost[src] + beta * length
            if cand < k[src] - 1e-12:
                k[src], changed = cand, True
        if not changed:
            break
    return k


def bellman_ford_states(cost, blocked, goal, beta, gamma):
    """k(cell, direction of the next step), charging the turn between consecutive steps."""
    ny, nx = cost.shape
    k = np.full((ny, nx, 8), np.inf)
    k[goal] = 0.0
    steps = moves(blocked)

    def turn(a, b):
        d = (a - b) % 8
        return min(d, 8 - d) * math.pi / 4

    for _ in range(8 * cost.size):
        changed = False
        for src, dst, d, length in steps:
            if src == goal:
                continue
            nxt = 0.0 if dst == goal else min(k[dst][e] + gamma * turn(d, e) for e in range(8))
            cand = nxt + cost[src] + beta * length
            if cand < k[src][d] - 1e-12:
                k[src][d], changed = cand, True
        if not changed:
            break
    return k.min(axis=2)


@pytest.mark.parametrize("seed", range(6))
def test_cost_to_go_equals_brute_force_on_random_grids(seed):
    rng = np.random.default_rng(seed)
    blocked = rng.random((7, 9)) < 0.25
    cost = rng.uniform(0, 2, size=blocked.shape)
    free = np.argwhere(~blocked)
    goal = tuple(free[rng.integers(len(free))])
    core = _core.GridPlannerCore(cost, blocked, 0.7, 0.0)
    core.plan(*goal)
    np.testing.assert_allclose(
        core.cost_to_go(), bellman_ford_cells(cost, blocked, goal, 0.7), rtol=1e-12
    )


@pytest.mark.parametrize("seed", range(3))
def test_turning_cost_equals_brute_force_over_direction_states(seed):
    rng = np.random.default_rng(10 + seed)
    blocked = rng.random((5, 6)) < 0.2
    cost = rng.uniform(0, 1, size=blocked.shape)
    free = np.argwhere(~blocked)
    goal = tuple(free[rng.integers(len(free))])
    core = _core.GridPlannerCore(cost, blocked, 1.0, 0.8)
    core.plan(*goal)
    want = bellman_ford_states(cost, blocked, goal, 1.0, 0.8)
    np.testing.assert_allclose(core.cost_to_go(), want, rtol=1e-12)


def test_path_follows_b_and_reaches_the_goal():
    blocked = np.zeros((5, 5), dtype=bool)
    blocked[1:4, 2] = True  # a wall in the middle
    core = _core.GridPlannerCore(np.zeros((5, 5)), blocked, 1.0, 0.0)
    core.plan(2, 4)
    path = core.path(2, 0)
    assert path[0] == (2, 0) and path[-1] == (2, 4)
    assert all(not blocked[r, c] for r, c in path)
    steps = [math.hypot(a[0] - b[0], a[1] - b[1]) for a, b in zip(path, path[1:], strict=False)]
    assert sum(steps) == pytest.approx(core.cost_to_go()[2, 0])


def test_repulsion_counts_occupied_cells_within_the_radius():
    occ = np.zeros((9, 9), dtype=bool)
    occ[4, 4] = True
    V = repulsion(occ, 2.0)
    assert V[4, 4] == 1 and V[4, 6] == 1 and V[6, 6] == 0 and V[4, 7] == 0
    assert V.sum() == 13  # the cells within distance 2 of the centre


def test_heading_smoother_is_a_circular_mean():
    s = HeadingSmoother(10)
    for _ in range(10):
        out = s(0.1)
    assert out == pytest.approx(0.1)
    s = HeadingSmoother(2)
    s(math.pi - 0.1)
    assert abs(s(-math.pi + 0.1)) == pytest.approx(math.pi)


CORRIDOR = """\
name: corridor
size: [20.0, 6.0]
walls: [[[0, 0], [20, 0], [20, 6], [0, 6], [0, 0]]]
obstacles:
  - {polygon: [[9, 0], [10, 0], [10, 4.5], [9, 4.5]], known: false}
start: [2.0, 2.0, 0.0]
goals: {G: [18.0, 2.0]}
"""


def test_replanning_never_walks_into_a_newly_seen_obstacle():
    world = parse_world(CORRIDOR)
    planner = presets.planner(world)  # the experiments' planner: length and repulsion
    planner.plan(world.goals["G"])
    pose = np.array(world.start)
    before = planner.path(pose)
    truth = rasterise(world, 0.1, unknown=True).occupied
    rows, cols = planner.grid.cell_of(before)
    assert truth[rows, cols].any()  # the prior plan runs through the unknown wall
    laser = Laser(noise_sd=0.0)
    scan = Simulator(world, robot=RobotSpec.dav().with_(laser=laser), seed=0).reset().scan
    assert planner.observe(pose, scan, laser.bearings, laser.max_range) > 0
    assert planner.obstructed(pose, 15.0)
    planner.replan(pose, scan, laser.bearings, 15.0)
    after = planner.path(pose)
    rows, cols = planner.grid.cell_of(after)
    seen = planner.grid.occupied & truth & ~rasterise(world, 0.1).occupied
    assert seen.sum() > 30  # the obstacle's face, now on the robot's map
    assert not planner.grid.occupied[rows, cols].any()
    # It crosses the line of the face it saw (x = 9) only above the obstacle's top (y = 4.5).
    assert (after[np.abs(after[:, 0] - 9.0) < 0.1, 1] > 4.5).all()
    assert np.hypot(*(after[-1] - world.goals["G"])) < 0.1
    assert after[:, 1].max() > 4.5  # it goes round the top of the obstacle
    assert planner.heading(pose) is not None


def test_planner_errors_name_the_problem():
    world = parse_world(CORRIDOR)
    planner = GridPlanner(rasterise(world, 0.1))
    with pytest.raises(ValueError, match="no plan yet"):
        planner.heading((2.0, 2.0, 0.0))
    with pytest.raises(ValueError, match="outside the grid"):
        planner.plan((50.0, 2.0))
    with pytest.raises(ValueError, match="CostWeights.gamma"):
        CostWeights(gamma=-1.0)


def test_inflation_blocks_the_cells_a_robot_centre_cannot_reach():
    from dav.nav.planner import inflated

    occ = np.zeros((9, 9), dtype=bool)
    occ[4, 4] = True
    blocked = inflated(occ, 2.0)
    rows, cols = np.nonzero(blocked)
    # Centre-to-centre within 2 cells of (4, 4): the 13 cells with dr^2 + dc^2 <= 4.
    assert sorted(zip(rows - 4, cols - 4, strict=True)) == sorted(
        (dr, dc) for dr in range(-2, 3) for dc in range(-2, 3) if dr * dr + dc * dc <= 4
    )
    assert inflated(occ, 0.0) is occ


def test_an_inflated_planner_does_not_plan_through_a_gap_narrower_than_the_body():
    from dav.world.grid import OccupancyGrid

    # A 6 m x 4 m room split by a wall at x = 3 m with a 0.3 m gap in its middle.
    occ = np.zeros((40, 60), dtype=bool)
    occ[:, 30] = True
    occ[20:23, 30] = False
    grid = OccupancyGrid(occ, 0.1)
    point = GridPlanner(grid)
    point.plan((5.0, 2.0))
    assert point.heading((1.0, 2.0, 0.0)) is not None  # a point passes the gap
    body = GridPlanner(grid, inflation=0.215)  # the Jackal's inscribed radius
    body.plan((5.0, 2.0))
    assert body.heading((1.0, 2.0, 0.0)) is None  # its 0.43 m body does not
    occ[17:26, 30] = False  # a 0.9 m gap: it does
    wide = GridPlanner(grid, inflation=0.215)
    wide.plan((5.0, 2.0))
    assert wide.heading((1.0, 2.0, 0.0)) is not None
    with pytest.raises(ValueError, match="inflation must be a length >= 0"):
        GridPlanner(grid, inflation=-0.1)


FIELD = """
name: unseen-wall
size: [10.0, 10.0]
walls: [[[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]]]
obstacles:
  - {polygon: [[0, 4.8], [8.5, 4.8], [8.5, 5.2], [0, 5.2]], known: false}
start: [3.0, 2.0, 1.5707963267948966]
goals: {G: [3.0, 9.0]}
"""


def test_where_algorithm_1_leaves_no_way_the_whole_grid_is_replanned():
    from dataclasses import replace

    # A map built from the laser (BARN's): empty at first, so the first plan runs straight
    # through the wall the robot then sees, and so does every old plan around the envelope.
    world = parse_world(FIELD)
    laser = Laser(noise_sd=0.0)
    scan = Simulator(world, robot=RobotSpec.dav().with_(laser=laser), seed=0).reset().scan
    pose = np.array(world.start)

    def seeing():
        planner = presets.planner(replace(world, walls=(), obstacles=()), inflation=0.215)
        planner.plan(world.goals["G"])
        planner.observe(pose, scan, laser.bearings, laser.max_range)
        return planner

    alone = seeing()
    alone.core.replan(np.ascontiguousarray(alone.envelope(pose, scan, laser.bearings, 5.0)))
    assert alone.core.heading(*alone.cell(pose), None) < 0  # Algorithm 1 alone: no way
    planner = seeing()
    planner.replan(pose, scan, laser.bearings, 5.0)
    path = planner.path(pose)
    assert np.hypot(*(path[-1] - world.goals["G"])) < 0.1
    crossing = path[np.abs(path[:, 1] - 5.0) < 0.25]
    assert (crossing[:, 0] > 8.5 + 0.215).all()  # round the wall's open end, as the body fits


def test_from_a_cell_the_inflation_blocks_the_heading_leads_out_towards_the_goal():
    from dav.world.grid import OccupancyGrid

    occ = np.zeros((60, 60), dtype=bool)
    occ[30, 30] = True  # a post at (3.05, 3.05)
    planner = GridPlanner(OccupancyGrid(occ, 0.1), inflation=0.3)
    for goal, pose in [((5.5, 3.05), (3.2, 3.05, math.pi)), ((0.5, 3.05), (3.2, 3.1, 0.0))]:
        planner.plan(goal)
        assert planner.blocked[planner.cell(pose)]  # 0.15 m from the post: inside
        assert planner.core.heading(*planner.cell(pose), None) < 0  # no plan from there
        # Followed in 5 cm steps, the way out leaves the blocked disc, never over the post,
        # and hands over to the plan, which then leads to the goal.
        at, steps = np.asarray(pose[:2], dtype=np.float64), 0
        while planner.blocked[planner.cell(at)]:
            heading = planner.heading((*at, 0.0))
            at = at + 0.05 * np.array([math.cos(heading), math.sin(heading)])
            steps += 1
            assert not planner.grid.occupied[planner.cell(at)] and steps < 10
        assert planner.core.heading(*planner.cell(at), None) >= 0
        assert np.hypot(*(planner.path((*at, 0.0))[-1] - goal)) < 0.1
    # A cell from which the goal cannot be reached, not blocked: no heading at all
    occ[:, 45] = True
    walled = GridPlanner(OccupancyGrid(occ, 0.1), inflation=0.3)
    walled.plan((5.5, 3.05))
    assert walled.heading((1.0, 1.0, 0.0)) is None


def test_costs_updated_cell_by_cell_are_those_of_the_whole_grid_convolved():
    # What the laser marks adds its disks to V(x) and to the cells never entered; the same as
    # convolving the whole grid again (an FFT), with cells marked twice and at the borders.
    rng = np.random.default_rng(3)
    for _ in range(40):
        shape = tuple(rng.integers(5, 50, 2))
        weights = CostWeights(delta=0.05, repulse_radius=rng.uniform(0.05, 1.2))
        inflation = rng.choice([0.0, 0.05, 0.265, 0.4])
        grid = OccupancyGrid(rng.random(shape) < 0.03, 0.1, (0.0, 0.0))
        planner = GridPlanner(grid, weights, inflation=inflation)
        for _ in range(4):
            rows, cols = rng.integers(0, shape[0], 12), rng.integers(0, shape[1], 12)
            rows[1], cols[1] = rows[0], cols[0]  # one cell seen by two beams
            new = ~planner.grid.occupied[rows, cols]
            planner._occupy(rows[new], cols[new])
            occupied = planner.grid.occupied
            assert np.array_equal(
                planner.cell_costs(),
                occupied + 0.05 * repulsion(occupied, weights.repulse_radius / 0.1),
            )
            assert np.array_equal(planner.blocked, inflated(occupied, inflation / 0.1))
