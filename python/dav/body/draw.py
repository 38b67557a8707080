"""The body's kinematic skeleton in 3-D (matplotlib): the D-H frames as a robot.

Each whole-body chain is drawn through its frame origins, with small x/y/z axes (red, green,
blue) at the hands and cameras; the base is its 0.7 m square footprint on the floor.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from dav.body.model import chains, joints, whole_body
from dav.plotting import figure, save

# The D-H tables give no joint offsets: at theta = 0 the torso's 0.32 m link lies forward, so
# the upright robot of Fig. 2.1 is torso_pitch = pi/2 (an offset we add in the poses only).
UPRIGHT = {"torso_pitch": math.pi / 2}
POSES: dict[str, dict[str, float]] = {
    "upright": UPRIGHT,
    "zero": {},
    "reach": UPRIGHT | {"left_arm_1": -0.6, "left_arm_4": -1.2, "neck_pitch": 0.4},
}


def pose(name: str) -> dict[str, float]:
    if name not in POSES:
        raise ValueError(f"unknown pose {name!r}; poses: {', '.join(POSES)}")
    return POSES[name]


def draw_body(q: Mapping[str, float], out: str | Path, title: str = "") -> Path:
    """Draws the skeleton at the joint values ``q`` (by name; others 0) to a PNG file."""
    unknown = set(q) - set(joints())
    if unknown:
        raise ValueError(f"Dav has no joint {sorted(unknown)[0]!r}")
    fig, _ = figure(width=6.0, height=6.0)
    fig.clf()
    ax = fig.add_subplot(projection="3d")
    half = 0.35
    square = np.array([[half, half], [-half, half], [-half, -half], [half, -half], [half, half]])
    ax.plot(square[:, 0], square[:, 1], 0 * square[:, 0], color="0.4", label="base footprint")
    colours = {
        "left_hand": "tab:blue",
        "right_hand": "tab:orange",
        "left_camera": "tab:green",
        "right_camera": "tab:purple",
    }
    for end in whole_body():
        c = chains()[end]
        f = c.frames({j: q.get(j, 0.0) for j in c.joints})
        o = f[:, :3, 3]
        ax.plot(*o.T, "-o", ms=3, color=colours[end], label=end.replace("_", " "))
        for axis, colour in zip(range(3), ("red", "green", "blue"), strict=True):
            tip = o[-1] + 0.08 * f[-1, :3, axis]
            ax.plot(*np.stack([o[-1], tip]).T, color=colour, lw=1.5)
    ax.set(xlabel="x (m), forward", ylabel="y (m), left", zlabel="z (m), up")
    ax.set_xlim(-0.6, 0.9)
    ax.set_ylim(-0.75, 0.75)
    ax.set_zlim(0.0, 1.5)
    ax.set_box_aspect((1.5, 1.5, 1.5))
    ax.set_title(title or "Dav's kinematic skeleton (D-H frames of Tables 2.2-2.4)", fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    return save(fig, Path(out))
