"""Pictures of worlds, robots, scans and trajectories (matplotlib), used by the experiments."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.patches import Circle
from matplotlib.patches import Polygon as PolygonPatch

from dav.plotting import figure, save
from dav.world.model import World


def draw_world(ax, world: World, *, people_at: np.ndarray | None = None) -> None:
    """Walls (black), known obstacles (grey), unknown ones (hatched), landmarks, start, goals."""
    for w in world.walls:
        ax.plot(w[:, 0], w[:, 1], color="black", lw=1.2)
    for ob in world.obstacles:
        ax.add_patch(
            PolygonPatch(
                ob.polygon,
                closed=True,
                facecolor="0.6" if ob.known else "none",
                edgecolor="0.3",
                hatch=None if ob.known else "///",
                lw=0.8,
            )
        )
    circles = (
        people_at
        if people_at is not None
        else np.array([[*p.path[0], p.radius] for p in world.people]).reshape(-1, 3)
    )
    for cx, cy, r in circles:
        ax.add_patch(Circle((cx, cy), r, facecolor="tab:orange", edgecolor="none", alpha=0.8))
    if len(world.landmarks):
        ax.plot(*world.landmarks.T, "^", color="tab:green", ms=5, label="landmarks")
    if world.start is not None:
        ax.plot(*world.start[:2], "o", color="tab:blue", ms=6, label="start")
    for i, (name, (gx, gy)) in enumerate(world.goals.items()):
        ax.plot(gx, gy, "*", color="tab:red", ms=9, label="goals" if i == 0 else None)
        ax.annotate(name, (gx, gy), textcoords="offset points", xytext=(4, 4), fontsize=7)
    ax.set_xlim(-0.5, world.size[0] + 0.5)
    ax.set_ylim(-0.5, world.size[1] + 0.5)
    ax.set_aspect("equal")
    ax.set(xlabel="x (m)", ylabel="y (m)", title=world.name)


def draw_robot(ax, corners: np.ndarray, pose, color: str = "tab:blue") -> None:
    ax.add_patch(PolygonPatch(corners, closed=True, facecolor=color, alpha=0.5, edgecolor=color))
    x, y, yaw = pose
    ax.plot([x, x + 0.6 * np.cos(yaw)], [y, y + 0.6 * np.sin(yaw)], color=color, lw=1.5)


def draw_scan(ax, pose, ranges: np.ndarray, bearings: np.ndarray, max_range: float) -> None:
    x, y, yaw = pose
    hit = ranges < max_range
    a = yaw + bearings
    ax.scatter(
        x + ranges[hit] * np.cos(a[hit]), y + ranges[hit] * np.sin(a[hit]), s=1.5, color="tab:red"
    )


def draw_trajectory(ax, poses: np.ndarray, **kw) -> None:
    poses = np.asarray(poses)
    ax.plot(poses[:, 0], poses[:, 1], **({"color": "tab:blue", "lw": 1.0} | kw))


def show_world(world: World, out: str | Path) -> Path:
    """Draws a world to a PNG file."""
    w, h = world.size
    fig, (ax,) = figure(width=min(12.0, max(4.0, w / 4)), height=min(10.0, max(3.0, h / 4 + 1)))
    draw_world(ax, world)
    return save(fig, Path(out))
