"""The 300 BARN worlds (Perille et al., the BARN navigation challenge), shipped in the package.

Every BARN world is 181-365 cylinders of radius 0.075 m on a 0.15 m lattice of 30 columns by
64 rows, so a world is its lattice bitmask and its path length; ``data/barn.npz`` holds all
300 (MIT licence, ``data/BARN-LICENSE.md``). :func:`barn_world` rebuilds a world by the
conversion rules of that notice: each cylinder a 12-gon circumscribed about its circle, an
added bounding box, the Gazebo frame shifted by (5.5, 1.0), the start of ``run.py`` facing +y
and the goal 10 m ahead. :func:`import_barn` converts a checkout of the-barn-challenge
(``world_N.world``, ``path_N.npy``) into world files by the same rules, for newer releases.

>>> w = barn_world(0)
>>> w.name, len(w.obstacles), w.start, w.goals["G1"]
('barn-000', 209, (3.25, 4.0, 1.57), (3.25, 14.0))
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from functools import cache
from importlib import resources
from pathlib import Path

import numpy as np

from dav.world.model import Obstacle, World, WorldError

COUNT = 300  # the static worlds 0-299 (DynaBARN's 300-359 move)
COLUMNS, ROWS = 30, 64
PITCH = 0.15  # m between lattice points
RADIUS = 0.075  # m, every cylinder's
X0, Y0 = -0.075, 0.075  # Gazebo position of column 0 (x decreases with the column) and row 0
SHIFT = (5.5, 1.0)  # ours = Gazebo + SHIFT
SIZE = (6.5, 16.0)
START = (3.25, 4.0, 1.57)  # Gazebo (-2.25, 3), run.py's INIT_POSITION, facing +y
GOAL = (3.25, 14.0)  # the start + (0, 10)
SOURCE = "Daffan/the-barn-challenge"
NAME = re.compile(r"barn-(\d{3})$")


def name_of(index: int) -> str:
    return f"barn-{index:03d}"


def index_of(name: str) -> int | None:
    """The index of a BARN world's name (``barn-007`` -> 7), None for any other name."""
    m = NAME.fullmatch(name)
    return int(m.group(1)) if m and int(m.group(1)) < COUNT else None


def cylinder_polygon(cx: float, cy: float) -> np.ndarray:
    """The 12-gon circumscribed about a cylinder (first vertex at +x, counter-clockwise),
    rounded to 0.1 mm: it contains the cylinder and exceeds it by at most 2.6 mm."""
    r = RADIUS / math.cos(math.pi / 12)
    a = np.arange(12) * (math.pi / 6)
    return np.round(np.column_stack([cx + r * np.cos(a), cy + r * np.sin(a)]), 4)


def lattice_centres(mask: np.ndarray) -> np.ndarray:
    """Our coordinates of the cylinders of a (ROWS, COLUMNS) mask, by row, then by column."""
    rows, cols = np.nonzero(mask)
    x = X0 - PITCH * cols + SHIFT[0]
    y = Y0 + PITCH * rows + SHIFT[1]
    return np.round(np.column_stack([x, y]), 4)


def lattice_mask(centres_gazebo: np.ndarray, source: str) -> np.ndarray:
    """The (ROWS, COLUMNS) mask of cylinder centres given in the Gazebo frame; a centre off the
    lattice is an error naming ``source``."""
    c = np.asarray(centres_gazebo, dtype=np.float64).reshape(-1, 2)
    col = (X0 - c[:, 0]) / PITCH
    row = (c[:, 1] - Y0) / PITCH
    ci, ri = np.rint(col).astype(int), np.rint(row).astype(int)
    off = (np.abs(col - ci) > 1e-3) | (np.abs(row - ri) > 1e-3)
    off |= (ci < 0) | (ci >= COLUMNS) | (ri < 0) | (ri >= ROWS)
    if off.any():
        x, y = c[np.argmax(off)]
        raise WorldError(f"{source}: a cylinder at ({x}, {y}) is off the BARN lattice")
    mask = np.zeros((ROWS, COLUMNS), dtype=bool)
    mask[ri, ci] = True
    return mask


def world_from_lattice(index: int, mask: np.ndarray, path_length: float) -> World:
    """A BARN world from its lattice mask and path length, by the conversion rules."""
    x0, y0 = 0.0, 0.0
    (w, h) = SIZE
    box = np.array([[x0, y0], [w, y0], [w, h], [x0, h], [x0, y0]])
    obstacles = tuple(Obstacle(cylinder_polygon(x, y), True) for x, y in lattice_centres(mask))
    benchmark = {
        "index": index,
        "success_radius": 1.0,
        "timeout_s": 100,
        "path_length_m": round(float(path_length), 4),
        "shift": list(SHIFT),
        "source": f"{SOURCE} world_{index}.world",
    }
    return World(
        name=name_of(index),
        size=SIZE,
        walls=(box,),
        obstacles=obstacles,
        start=START,
        goals={"G1": GOAL},
        benchmarks={"barn": benchmark},
        source=f"dav/world/data/barn.npz:{name_of(index)}",
    )


@cache
def _packed() -> tuple[np.ndarray, np.ndarray]:
    with resources.files("dav.world").joinpath("data/barn.npz").open("rb") as f:
        data = np.load(f)
        masks = np.unpackbits(data["masks"], axis=-1, count=COLUMNS).astype(bool)
        return masks.reshape(COUNT, ROWS, COLUMNS), data["path_length_m"].copy()


def barn_world(index: int) -> World:
    """BARN world ``index`` (0-299), from the package's data."""
    if not 0 <= index < COUNT:
        raise WorldError(f"barn-{index}: the BARN worlds are barn-000 to barn-{COUNT - 1:03d}")
    masks, lengths = _packed()
    return world_from_lattice(index, masks[index], float(lengths[index]))


def path_length(path_cells: np.ndarray) -> float:
    """``run.py``'s path length: the polyline from the start through the path's cells
    (mapped by ``path_coord_to_gazebo_coord``) to the goal, in metres."""
    cells = np.asarray(path_cells, dtype=np.float64).reshape(-1, 2)
    gazebo = np.column_stack([0.15 * cells[:, 0] - 4.575, 0.15 * cells[:, 1] + 5.075])
    start = np.array(START[:2]) - SHIFT
    goal = np.array(GOAL) - SHIFT
    points = np.vstack([start, gazebo, goal])
    return float(np.hypot(*np.diff(points, axis=0).T).sum())


def cylinders_of_sdf(path: Path) -> np.ndarray:
    """The (x, y) poses of the ``unit_cylinder*`` models of a Gazebo world file."""
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as e:
        raise WorldError(f"{path}: not a readable Gazebo world: {e}") from None
    world = root.find("world")
    if world is None:
        raise WorldError(f"{path}: no <world> element")
    centres = []
    for model in world.findall("model"):
        if not model.get("name", "").startswith("unit_cylinder"):
            continue
        pose = (model.findtext("pose") or "").split()
        if len(pose) < 2:
            raise WorldError(f"{path}: model {model.get('name')}: no <pose>")
        centres.append((float(pose[0]), float(pose[1])))
    if not centres:
        raise WorldError(f"{path}: no unit_cylinder models")
    return np.array(centres)


def world_yaml(world: World) -> str:
    """A BARN world as a world file, in the layout of the converted files."""
    b = world.benchmarks["barn"]

    def pts(a) -> str:
        return "[" + ", ".join(f"[{_num(x)}, {_num(y)}]" for x, y in a) + "]"

    lines = [
        f"name: {world.name}",
        f"size: [{_num(world.size[0])}, {_num(world.size[1])}]",
        f"walls: [{pts(world.walls[0])}]",
        "obstacles:",
        *(f"  - {{polygon: {pts(o.polygon)}, known: true}}" for o in world.obstacles),
        "landmarks: []",
        f"start: [{', '.join(_num(v) for v in world.start)}]",
        f"goals: {{G1: [{_num(GOAL[0])}, {_num(GOAL[1])}]}}",
        f"barn: {{index: {b['index']}, success_radius: 1.0, timeout_s: 100, "
        f"path_length_m: {_num(b['path_length_m'])}, shift: [5.5, 1.0], "
        f'source: "{b["source"]}"}}',
    ]
    return "\n".join(lines) + "\n"


def _num(v: float) -> str:
    return repr(round(float(v), 4))


def import_barn(checkout: str | Path, out_dir: str | Path) -> list[Path]:
    """Converts ``jackal_helper/worlds/BARN/world_N.world`` and ``path_files/path_N.npy`` of a
    the-barn-challenge checkout (or of a folder holding them) into ``OUT/barn-NNN.yaml``."""
    checkout = Path(checkout)
    folder = checkout / "jackal_helper" / "worlds" / "BARN"
    folder = folder if folder.is_dir() else checkout
    paths_dir = folder / "path_files" if (folder / "path_files").is_dir() else folder
    found = sorted(
        (int(m.group(1)), p)
        for p in folder.glob("world_*.world")
        if (m := re.fullmatch(r"world_(\d+)\.world", p.name)) and int(m.group(1)) < COUNT
    )
    if not found:
        raise WorldError(f"{checkout}: no BARN world_N.world files (N < {COUNT}) found")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for index, sdf in found:
        npy = paths_dir / f"path_{index}.npy"
        if not npy.exists():
            raise WorldError(f"{sdf}: its path file {npy} is missing")
        mask = lattice_mask(cylinders_of_sdf(sdf), str(sdf))
        world = world_from_lattice(index, mask, path_length(np.load(npy)))
        target = out / f"{name_of(index)}.yaml"
        target.write_text(world_yaml(world))
        written.append(target)
    return written
