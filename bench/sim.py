"""The simulator's speed: steps per second with the laser, and the laser's ray casting alone.

1. Steps per second at a 10 Hz cycle in the 43 m x 30 m ``unknown-obstacles`` world with 20
   walking people and the 361-beam laser (ours: the median of 3 runs), against ir-sim (pip
   ``ir-sim``) on an equivalent world (same size and obstacles, 20 moving circles, a 361-beam
   2-D lidar), one run.
2. One 361-beam scan in a world of 1,000 segments and 20 people: our Rust index against a
   straightforward numpy vectorised ray-segment intersection and against shapely 2.

``--record FILE`` writes instead every step of 2,000 in five worlds (scan, pose, odometry,
encoder rates, velocity estimate, collision, people) to FILE (.npz), and ``--compare FILE``
tells which worlds' steps differ from a recording by a single bit (exit status 1 if any do):
a change meant to make the simulator faster must leave them as they were. To compare with an
older commit, run this file's ``--record`` in a checkout of that commit (it uses only the
simulator's public API).

    python bench/sim.py [--steps 3000] [--record FILE | --compare FILE]
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import math  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from dataclasses import replace  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import shapely  # noqa: E402
from _report import report  # noqa: E402

from dav import _core  # noqa: E402
from dav.world import Person, load_world  # noqa: E402
from dav.world.barn import barn_world  # noqa: E402
from dav.world.laser import Laser  # noqa: E402
from dav.world.sim import Simulator  # noqa: E402


def crowded_world(n_people: int = 20, seed: int = 0):
    world = load_world("unknown-obstacles")
    rng = np.random.default_rng(seed)
    people = []
    while len(people) < n_people:
        a, b = rng.uniform([1, 1], [42, 29], size=(2, 2))
        line = shapely.LineString([a, b]).buffer(0.3)
        if not any(line.intersects(shapely.Polygon(o.polygon)) for o in world.obstacles):
            people.append(Person(np.array([a, b]), float(rng.uniform(0.5, 1.2)), 0.25, True))
    return replace(world, people=tuple(people))


def bench_ours(world, steps: int, repeats: int = 3) -> float:
    """Steps per second, the median of ``repeats`` runs (one run is at the mercy of whatever
    else the machine does)."""
    rates = []
    for _ in range(repeats):
        sim = Simulator(world, seed=0)
        t0 = time.perf_counter()
        for i in range(steps):
            r = sim.step((0.6, 0.4 if (i // 40) % 2 else -0.4))
            if r.collision:
                sim.reset()
        rates.append(steps / (time.perf_counter() - t0))
    return float(np.median(rates))


def bench_irsim(world, steps: int) -> float | str:
    try:
        import irsim
        import yaml
    except ImportError:
        return "not installed"
    cfg = {
        "world": {
            "height": world.size[1],
            "width": world.size[0],
            "step_time": 0.1,
            "sample_time": 0.1,
            "collision_mode": "stop",
        },
        "robot": [
            {
                "kinematics": {"name": "diff"},
                "shape": {"name": "rectangle", "length": 0.7, "width": 0.7},
                "state": list(world.start),
                "goal": [37.1, 25.0, 0],
                "vel_max": [1.0, 1.57],
                "sensors": [
                    {
                        "name": "lidar2d",
                        "range_min": 0,
                        "range_max": 50,
                        "angle_range": math.pi,
                        "number": 361,
                    }
                ],
            }
        ],
        "obstacle": [
            {"shape": {"name": "polygon", "vertices": o.polygon.tolist()}, "state": [0, 0, 0]}
            for o in world.obstacles
        ]
        + [
            {
                "number": len(world.people),
                "distribution": {"name": "manual"},
                "state": [[*p.path[0].tolist(), 0] for p in world.people],
                "goal": [[*p.path[1].tolist(), 0] for p in world.people],
                "kinematics": {"name": "omni"},
                "behavior": {"name": "dash"},
                "shape": [{"name": "circle", "radius": 0.25}] * len(world.people),
                "vel_max": [1.0, 1.0],
            },
        ],
    }
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench_world.yaml"
        path.write_text(yaml.safe_dump(cfg))
        try:
            env = irsim.make(str(path), display=False, disable_all_plot=True)
        except Exception as e:  # a peer's API change is a finding, not a crash of the bench
            return f"failed: {type(e).__name__}: {e}"[:80]
        t0 = time.perf_counter()
        for _ in range(steps):
            env.step(action=np.array([[0.6], [0.3]]))
        rate = steps / (time.perf_counter() - t0)
        env.end(0)
    return rate


def trajectories(steps: int = 2000) -> dict[str, np.ndarray]:
    """Each step's scan, pose, odometry, encoder rates, velocity estimate, collision and people,
    one row a step, weaving at 0.5 m/s (a reset after every seventh collision) in the bench's
    world, ``crowd``, ``corridor-obstacles``, ``msu-floor3`` and BARN's world 7."""
    worlds = {
        "bench": crowded_world(),
        "crowd": load_world("crowd"),
        "corridor-obstacles": load_world("corridor-obstacles"),
        "msu-floor3": load_world("msu-floor3"),
        "barn-007": barn_world(7),
    }
    out = {}
    for name, world in worlds.items():
        sim, rows = Simulator(world, seed=3), []
        for i in range(steps):
            r = sim.step((0.5, 0.5 if (i // 30) % 2 else -0.5))
            state = [r.scan, r.pose, r.odometry, r.q_dot, r.velocity, [r.collision]]
            rows.append(np.concatenate([*state, sim.circles().ravel()]))
            if r.collision and i % 7 == 0:
                sim.reset()
        out[name] = np.array(rows)
    return out


def compare(path: Path) -> None:
    """Which worlds' steps differ, bit for bit, from the recording at ``path``."""
    try:
        want = np.load(path)
    except (OSError, ValueError) as e:
        raise SystemExit(f"--compare {path}: not a recording of --record ({e})") from None
    got = trajectories()
    differ = [
        name
        for name in got
        if name not in want
        or want[name].shape != got[name].shape
        or not np.array_equal(want[name].view(np.int64), got[name].view(np.int64))
    ]
    for name in got:
        print(f"{name}: {'DIFFERS' if name in differ else 'the same to the bit'}")
    raise SystemExit(1 if differ else 0)


def random_segments(n: int, rng) -> np.ndarray:
    xy = rng.uniform([0, 0], [43, 30], size=(n, 2))
    ang = rng.uniform(0, math.pi, n)
    length = rng.uniform(0.2, 2.0, n)
    return np.column_stack([xy, xy + length[:, None] * np.column_stack([np.cos(ang), np.sin(ang)])])


def scan_numpy(segs, circles, pose, bearings, max_range) -> np.ndarray:
    """Every ray against every segment and circle, vectorised."""
    a = pose[2] + bearings
    d = np.column_stack([np.cos(a), np.sin(a)])[:, None, :]  # (R, 1, 2)
    p, e = segs[None, :, :2], (segs[:, 2:] - segs[:, :2])[None]
    w = p - np.array(pose[:2])
    denom = d[..., 0] * e[..., 1] - d[..., 1] * e[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[..., 0] * e[..., 1] - w[..., 1] * e[..., 0]) / denom
        u = (w[..., 0] * d[..., 1] - w[..., 1] * d[..., 0]) / denom
    t = np.where((t >= 0) & (u >= 0) & (u <= 1), t, np.inf).min(axis=1)
    f = np.array(pose[:2]) - circles[:, :2]  # (C, 2)
    b = d[:, 0, :] @ f.T  # (R, C)
    disc = b**2 - ((f**2).sum(1) - circles[:, 2] ** 2)[None]
    tc = np.where(disc >= 0, -b - np.sqrt(np.maximum(disc, 0)), np.inf)
    tc = np.where(tc >= 0, tc, np.inf).min(axis=1)
    return np.minimum(np.minimum(t, tc), max_range)


def scan_shapely(tree, lines, circles, pose, bearings, max_range) -> np.ndarray:
    """Rays as LineStrings, candidate pairs from an STRtree, exact intersections and
    distances computed by shapely 2's vectorised functions."""
    a = pose[2] + bearings
    ends = np.column_stack([pose[0] + max_range * np.cos(a), pose[1] + max_range * np.sin(a)])
    rays = shapely.linestrings(np.stack([np.broadcast_to(pose[:2], ends.shape), ends], axis=1))
    ray_idx, geom_idx = tree.query(rays, predicate="intersects")
    hits = shapely.intersection(rays[ray_idx], lines[geom_idx])
    dist = shapely.distance(shapely.Point(pose[:2]), hits)
    out = np.full(len(rays), max_range)
    np.minimum.at(out, ray_idx, dist)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--out", type=Path, default=Path("results/bench/sim.json"))
    which = ap.add_mutually_exclusive_group()
    which.add_argument("--record", type=Path, metavar="FILE", help="write the steps to FILE")
    which.add_argument("--compare", type=Path, metavar="FILE", help="compare with FILE")
    args = ap.parse_args()
    if args.record:
        np.savez(args.record, **trajectories())
        return
    if args.compare:
        compare(args.compare)
    world = crowded_world()
    rows = {
        "ours_steps_per_s": bench_ours(world, args.steps),
        "irsim_steps_per_s": bench_irsim(world, min(args.steps, 1000)),
    }

    rng = np.random.default_rng(1)
    segs = np.ascontiguousarray(random_segments(1000, rng))
    circles = np.column_stack([rng.uniform([0, 0], [43, 30], size=(20, 2)), np.full(20, 0.25)])
    pose = (21.5, 15.0, 0.3)
    laser = Laser()
    index = _core.SegmentIndexCore(segs, 1.0)
    lines = np.concatenate(
        [
            shapely.linestrings(segs.reshape(-1, 2, 2)),
            shapely.boundary(shapely.buffer(shapely.points(circles[:, :2]), 0.25, quad_segs=16)),
        ]
    )
    tree = shapely.STRtree(lines)
    ours = index.scan(pose, laser.bearings, 50.0, circles)
    ref = scan_numpy(segs, circles, pose, laser.bearings, 50.0)
    assert np.allclose(ours, ref, atol=1e-9), "our scan disagrees with the numpy one"

    def per_call(fn, n):
        fn()
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        return 1e6 * (time.perf_counter() - t0) / n

    rows["scan_us_ours"] = per_call(lambda: index.scan(pose, laser.bearings, 50.0, circles), 2000)
    rows["scan_us_numpy"] = per_call(
        lambda: scan_numpy(segs, circles, pose, laser.bearings, 50.0), 20
    )
    rows["scan_us_shapely"] = per_call(
        lambda: scan_shapely(tree, lines, circles, pose, laser.bearings, 50.0), 20
    )
    report(rows, "simulator and laser, one core", args.out, number="{:,.1f}")


if __name__ == "__main__":
    main()
