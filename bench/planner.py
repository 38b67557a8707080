"""Grid planning speed on the 430 x 300 grid of ``unknown-obstacles`` (10 cm), one core.

Full-grid cost-to-go with the length and repulsive terms, and with turning in the state; local
re-planning inside a 15 m laser envelope; against scipy.sparse.csgraph.dijkstra (same graph,
same edge costs: the costs must agree) and skimage.graph.MCP_Geometric (its own cost model:
the mean of the two cells' costs times the step length), both on the same grid.

    python bench/planner.py
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import math  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from _report import report  # noqa: E402
from scipy.sparse import csr_matrix  # noqa: E402
from scipy.sparse.csgraph import dijkstra  # noqa: E402

from dav.nav.planner import CostWeights, GridPlanner  # noqa: E402
from dav.world import load_world  # noqa: E402
from dav.world.grid import rasterise  # noqa: E402
from dav.world.laser import Laser  # noqa: E402
from dav.world.robot import RobotSpec  # noqa: E402
from dav.world.sim import Simulator  # noqa: E402

DIRS = [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)]


def timed(fn, repeat: int = 5) -> float:
    fn()
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return 1e3 * best


def csgraph_of(cost: np.ndarray, blocked: np.ndarray, beta: float) -> csr_matrix:
    """The planner's graph, edges x -> y weighted cost[x] + beta * |step| (no corner cutting)."""
    ny, nx = cost.shape
    rows, cols, w = [], [], []
    idx = np.arange(ny * nx).reshape(ny, nx)
    for dx, dy in DIRS:
        r0, r1 = max(0, -dy), ny - max(0, dy)
        c0, c1 = max(0, -dx), nx - max(0, dx)
        src = idx[r0:r1, c0:c1]
        dst = idx[r0 + dy : r1 + dy, c0 + dx : c1 + dx]
        ok = ~blocked[r0:r1, c0:c1] & ~blocked[r0 + dy : r1 + dy, c0 + dx : c1 + dx]
        if dx and dy:
            ok &= ~blocked[r0:r1, c0 + dx : c1 + dx] & ~blocked[r0 + dy : r1 + dy, c0:c1]
        rows.append(src[ok])
        cols.append(dst[ok])
        w.append(cost[r0:r1, c0:c1][ok] + beta * math.hypot(dx, dy))
    n = ny * nx
    # Tiny offset: csgraph drops explicit zero weights.
    return csr_matrix(
        (np.concatenate(w) + 1e-300, (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
    )


def main() -> None:
    world = load_world("unknown-obstacles")
    grid = rasterise(world, 0.1, unknown=True)
    goal = world.goals["G1"]
    rows = {"grid": f"{grid.shape[0]} x {grid.shape[1]}"}

    plain = GridPlanner(grid, CostWeights(alpha=1.0, beta=1.0, delta=0.2, repulse_radius=1.0))
    rows["ours_length_repulsive_ms"] = timed(lambda: plain.plan(goal))
    curved = GridPlanner(grid, CostWeights(alpha=1.0, beta=1.0, gamma=0.5, delta=0.2))
    rows["ours_with_turning_ms"] = timed(lambda: curved.plan(goal), repeat=3)

    # The same costs through scipy: cost-to-go = distances to the goal on the reversed graph.
    cost, blocked = plain.cell_costs(), plain.blocked
    beta = plain.weights.beta * grid.resolution
    graph = csgraph_of(cost, blocked, beta)
    gr, gc = plain.cell(goal)
    g = gr * grid.shape[1] + gc
    rows["scipy_csgraph_ms"] = timed(lambda: dijkstra(graph.T, indices=g), repeat=3)
    theirs = dijkstra(graph.T.tocsr(), indices=g).reshape(grid.shape)
    ours = plain.cost_to_go()
    both = np.isfinite(ours) & np.isfinite(theirs)
    rows["max_cost_difference_vs_scipy"] = float(np.abs(ours[both] - theirs[both]).max())
    rows["same_reachable_cells"] = bool((np.isfinite(ours) == np.isfinite(theirs)).all())
    try:
        from skimage.graph import MCP_Geometric

        mcp_cost = np.where(blocked, np.inf, cost + beta)

        def skimage_plan():
            MCP_Geometric(mcp_cost, fully_connected=True).find_costs([(gr, gc)])

        rows["skimage_mcp_ms"] = timed(skimage_plan, repeat=3)
    except ImportError:
        rows["skimage_mcp_ms"] = "not installed"

    # Local re-planning within 15 m of the start, after the first scan.
    sim = Simulator(world, robot=RobotSpec.dav().with_(laser=Laser(noise_sd=0.0)), seed=0)
    scan = sim.reset().scan
    pose = sim.pose
    local = GridPlanner(rasterise(world, 0.1), CostWeights(beta=1.0, delta=0.2))
    local.plan(goal)
    local.observe(pose, scan, sim.laser.bearings, sim.laser.max_range)
    rows["envelope_cells"] = int(local.envelope(pose, scan, sim.laser.bearings, 15.0).sum())
    rows["ours_local_replan_15m_ms"] = timed(
        lambda: local.replan(pose, scan, sim.laser.bearings, 15.0)
    )
    inside = np.ascontiguousarray(local.envelope(pose, scan, sim.laser.bearings, 15.0))
    rows["ours_local_replan_core_only_ms"] = timed(lambda: local.core.replan(inside))

    report(
        rows,
        "grid planning, unknown-obstacles at 10 cm, one core",
        Path("results/bench/planner.json"),
    )


if __name__ == "__main__":
    main()
