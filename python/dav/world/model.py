"""Worlds: walls, obstacles, walking people, landmarks, a start and goals, in metres.

A world file is YAML (see the README)::

    name: unknown-obstacles
    size: [43.0, 30.0]
    walls: [[[0, 0], [43, 0], [43, 30], [0, 30], [0, 0]]]   # polylines
    obstacles:                                             # polygons; known: false = not on the map
      - {polygon: [[10, 5], [12, 5], [12, 9]], known: false}
    people:                                                # moving obstacles
      - {path: [[5, 2], [20, 2]], speed: 0.8, radius: 0.25, loop: true}
    landmarks: [[0, 0], [43, 0]]                           # beacons for localisation
    start: [4.8, 3.0, 0.0]                                 # x, y, yaw
    goals: {G1: [37.1, 25.0]}

Unknown top-level keys are errors, except the metadata blocks ``meta`` and benchmark blocks
(``barn``). Every error names the file, the line and the key. A start whose footprint, or a
goal whose every footprint (its inscribed disc), touches a wall or an obstacle, known or not,
cannot be simulated and is an error too; the footprint is the world's robot's
(``meta.robot``, a :class:`~dav.world.robot.RobotSpec` preset; the Jackal for BARN worlds, else
Dav).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely
import yaml
from shapely.validation import explain_validity

from dav.world.robot import RobotSpec

METADATA_KEYS = frozenset({"meta", "barn"})
REQUIRED = ("name", "size")
OPTIONAL = ("walls", "obstacles", "people", "landmarks", "start", "goals")


class WorldError(ValueError):
    """A world file that cannot be used, with the place and the problem."""


@dataclass(frozen=True)
class Obstacle:
    polygon: np.ndarray  # (n, 2), not closed
    known: bool = True


@dataclass(frozen=True)
class Person:
    path: np.ndarray  # (m, 2) waypoints
    speed: float
    radius: float = 0.25
    loop: bool = True
    sidestep: float = 0.0  # m a person blocked by the robot steps aside to pass it (0: waits)


@dataclass(frozen=True)
class World:
    name: str
    size: tuple[float, float]
    walls: tuple[np.ndarray, ...] = ()
    obstacles: tuple[Obstacle, ...] = ()
    people: tuple[Person, ...] = ()
    landmarks: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))
    start: tuple[float, float, float] | None = None
    goals: dict[str, tuple[float, float]] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)
    benchmarks: dict[str, Any] = field(default_factory=dict)  # e.g. the BARN block
    source: str = "<memory>"

    def segments(self, *, unknown: bool = True) -> np.ndarray:
        """All wall and obstacle edges as an (n, 4) array of (x0, y0, x1, y1); obstacles with
        ``known: false`` only when ``unknown`` is true."""
        parts = [np.hstack([w[:-1], w[1:]]) for w in self.walls if len(w) >= 2]
        for ob in self.obstacles:
            if ob.known or unknown:
                p = ob.polygon
                parts.append(np.hstack([p, np.roll(p, -1, axis=0)]))
        return np.vstack(parts) if parts else np.empty((0, 4))


class _Place:
    """Where each value of a YAML document came from, for error messages."""

    def __init__(self, source: str):
        self.source = source
        self.lines: dict[str, int] = {}

    def error(self, key: str, problem: str) -> WorldError:
        line = self.lines.get(key)
        where = f"{self.source}:{line}" if line else self.source
        return WorldError(f"{where}: {key}: {problem}")


def _record_lines(node: yaml.Node, key: str, place: _Place) -> None:
    place.lines[key] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        names = [str(k.value) for k, _ in node.value]
        for k, _ in node.value:
            if names.count(str(k.value)) > 1:
                full = f"{key}.{k.value}" if key else str(k.value)
                place.lines[full] = k.start_mark.line + 1
                raise place.error(full, "duplicate key")
        for k, v in node.value:
            _record_lines(v, f"{key}.{k.value}" if key else str(k.value), place)
    elif isinstance(node, yaml.SequenceNode):
        for i, v in enumerate(node.value):
            _record_lines(v, f"{key}[{i}]", place)


def _points(value: Any, key: str, place: _Place, min_len: int) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise place.error(key, "expected a list of [x, y] points") from None
    if a.ndim != 2 or a.shape[1] != 2 or len(a) < min_len:
        raise place.error(key, f"expected a list of at least {min_len} [x, y] points")
    if not np.isfinite(a).all():
        raise place.error(key, "coordinates must be finite numbers")
    return a


def _numbers(value: Any, key: str, place: _Place, n: int) -> tuple[float, ...]:
    ok = isinstance(value, list) and len(value) == n
    ok = ok and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
    if not ok or not all(math.isfinite(v) for v in value):
        raise place.error(key, f"expected {n} finite numbers, got {value!r}")
    return tuple(float(v) for v in value)


def _number(mapping: dict, name: str, key: str, place: _Place, default=None) -> float:
    if name not in mapping:
        if default is None:
            raise place.error(key, f"missing field '{name}'")
        return default
    v = mapping[name]
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or v <= 0:
        raise place.error(f"{key}.{name}", f"expected a positive number, got {v!r}")
    return float(v)


def _obstacle(item: Any, key: str, place: _Place) -> Obstacle:
    if not isinstance(item, dict) or "polygon" not in item:
        raise place.error(key, "expected {polygon: [[x, y], ...], known: true|false}")
    extra = set(item) - {"polygon", "known"}
    if extra:
        raise place.error(key, f"unknown field(s) {sorted(extra)}")
    poly = _points(item["polygon"], f"{key}.polygon", place, 3)
    if np.allclose(poly[0], poly[-1]) and len(poly) > 3:
        poly = poly[:-1]
    shape = shapely.Polygon(poly)
    if not shape.is_valid:
        reason = explain_validity(shape)
        raise place.error(f"{key}.polygon", f"not a simple polygon ({reason})")
    if shape.area <= 0:
        raise place.error(f"{key}.polygon", "polygon has no area")
    known = item.get("known", True)
    if not isinstance(known, bool):
        raise place.error(f"{key}.known", f"expected true or false, got {known!r}")
    return Obstacle(poly, known)


def _person(item: Any, key: str, place: _Place) -> Person:
    if not isinstance(item, dict):
        raise place.error(
            key, "expected {path: [[x, y], ...], speed: m/s, radius: m, loop: bool, sidestep: m}"
        )
    extra = set(item) - {"path", "speed", "radius", "loop", "sidestep"}
    if extra:
        raise place.error(key, f"unknown field(s) {sorted(extra)}")
    if "path" not in item:
        raise place.error(key, "missing field 'path'")
    path = _points(item["path"], f"{key}.path", place, 1)
    loop = item.get("loop", True)
    if not isinstance(loop, bool):
        raise place.error(f"{key}.loop", f"expected true or false, got {loop!r}")
    sidestep = _number(item, "sidestep", key, place, 0.0)
    if sidestep < 0:
        raise place.error(f"{key}.sidestep", f"must be >= 0, got {sidestep}")
    return Person(
        path,
        _number(item, "speed", key, place),
        _number(item, "radius", key, place, 0.25),
        loop,
        sidestep,
    )


def world_from_dict(doc: Any, place: _Place) -> World:
    """Validates a parsed world document."""
    if not isinstance(doc, dict):
        raise place.error("(top level)", "a world file is a mapping of keys")
    unknown = set(doc) - set(REQUIRED) - set(OPTIONAL) - METADATA_KEYS
    if unknown:
        raise place.error(
            sorted(unknown)[0],
            f"unknown key (allowed: "
            f"{', '.join(REQUIRED + OPTIONAL + tuple(sorted(METADATA_KEYS)))})",
        )
    for k in REQUIRED:
        if k not in doc:
            raise place.error(k, "missing required key")
    if not isinstance(doc["name"], str) or not doc["name"]:
        raise place.error("name", "expected a non-empty string")
    size = _numbers(doc["size"], "size", place, 2)
    if min(size) <= 0:
        raise place.error("size", "width and height must be positive")
    walls = tuple(_points(w, f"walls[{i}]", place, 2) for i, w in enumerate(doc.get("walls") or []))
    obstacles = tuple(
        _obstacle(o, f"obstacles[{i}]", place) for i, o in enumerate(doc.get("obstacles") or [])
    )
    people = tuple(_person(p, f"people[{i}]", place) for i, p in enumerate(doc.get("people") or []))
    marks = doc.get("landmarks") or []
    landmarks = _points(marks, "landmarks", place, 1) if marks else np.empty((0, 2))
    start = _numbers(doc["start"], "start", place, 3) if doc.get("start") is not None else None
    goals_doc = doc.get("goals") or {}
    if not isinstance(goals_doc, dict):
        raise place.error("goals", "expected a mapping of names to [x, y]")
    goals = {str(k): _numbers(v, f"goals.{k}", place, 2) for k, v in goals_doc.items()}
    meta = doc.get("meta") or {}
    if not isinstance(meta, dict):
        raise place.error("meta", "expected a mapping")
    benchmarks = {k: doc[k] for k in METADATA_KEYS - {"meta"} if k in doc}
    world = World(
        doc["name"],
        size,
        walls,
        obstacles,
        people,
        landmarks,
        start,
        goals,
        meta,
        benchmarks,
        place.source,
    )
    _check_clear(world, place)
    return world


def robot_of(world: World) -> RobotSpec:
    """The robot a world is made for: ``meta.robot`` (a preset's name), the Jackal for a BARN
    world, else Dav."""
    default = "jackal" if "barn" in world.benchmarks else "dav"
    return RobotSpec.preset(str(world.meta.get("robot", default)))


def _check_clear(world: World, place: _Place) -> None:
    """Refuses a start whose footprint, or a goal whose inscribed disc (inside the footprint
    at every heading), touches a wall or an obstacle."""
    solids = [shapely.LineString(w) for w in world.walls]
    solids += [shapely.Polygon(o.polygon) for o in world.obstacles]
    if not solids or (world.start is None and not world.goals):
        return
    try:
        robot = robot_of(world)
    except ValueError as e:
        raise place.error("meta.robot", str(e)) from None
    index = shapely.STRtree(solids)

    def touches(shape) -> bool:
        return len(index.query(shape, predicate="intersects")) > 0

    foot = robot.footprint
    if world.start is not None and touches(shapely.Polygon(foot.corners(world.start))):
        raise place.error(
            "start",
            f"the {robot.name} footprint ({foot.length} m x {foot.width} m) at {world.start} "
            "touches a wall or an obstacle",
        )
    disc = min(foot.length, foot.width) / 2
    for name, goal in world.goals.items():
        if touches(shapely.Point(goal).buffer(disc)):
            raise place.error(
                f"goals.{name}",
                f"{goal} is closer than {disc} m to a wall or an obstacle: "
                f"no heading fits the {robot.name} footprint there",
            )


def parse_world(text: str, source: str = "<string>") -> World:
    place = _Place(source)
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)(text)
    try:
        node = loader.get_single_node()
        if node is None:
            raise WorldError(f"{source}: the file is empty")
        doc = loader.construct_document(node)
    except yaml.YAMLError as e:
        raise WorldError(f"{source}: not valid YAML: {e}") from None
    finally:
        loader.dispose()
    _record_lines(node, "", place)
    return world_from_dict(doc, place)
