"""World files: the format, its errors, built-in worlds, the BARN worlds, ROS maps."""

import numpy as np
import pytest
from PIL import Image

from dav.world import WorldError, builtin_worlds, load_world, parse_world
from dav.world.grid import rasterise
from dav.world.rosmap import read_ros_map
from dav.world.sim import Simulator

BOX = """\
name: box
size: [10.0, 6.0]
walls: [[[0, 0], [10, 0], [10, 6], [0, 6], [0, 0]]]
obstacles:
  - {polygon: [[6, 2], [7, 2], [7, 3], [6, 3]], known: false}
start: [2.0, 1.5, 0.0]
goals: {G1: [9.0, 3.0]}
"""


def test_a_world_round_trips_its_fields():
    w = parse_world(BOX, "box.yaml")
    assert w.size == (10.0, 6.0) and w.start == (2.0, 1.5, 0.0) and w.goals == {"G1": (9.0, 3.0)}
    assert w.segments().shape == (4 + 4, 4)
    assert w.segments(unknown=False).shape == (4, 4)


@pytest.mark.parametrize(
    ("change", "match"),
    [
        (("size: [10.0, 6.0]", "size: [10.0, 'wide']"), r"box.yaml:2: size: expected 2 finite"),
        (("name: box\n", ""), r"box.yaml: name: missing required key"),
        (
            ("[[6, 2], [7, 2], [7, 3], [6, 3]]", "[[6, 2], [7, 3], [7, 2], [6, 3]]"),
            r"box.yaml:5: obstacles\[0\].polygon: not a simple polygon \(Self-intersection",
        ),
        (("known: false", "known: maybe"), r"obstacles\[0\].known: expected true or false"),
        (("goals:", "colour: red\ngoals:"), r"colour: unknown key"),
        (("size", "size: [1, 2]\nsize"), r"not valid YAML|size"),
    ],
)
def test_bad_worlds_are_named_by_file_line_and_key(change, match):
    with pytest.raises(WorldError, match=match):
        parse_world(BOX.replace(*change), "box.yaml")


def test_a_start_inside_an_obstacle_is_refused_when_loading(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(BOX.replace("start: [2.0, 1.5, 0.0]", "start: [6.5, 2.5, 0.0]"))
    with pytest.raises(WorldError, match=r"bad.yaml:6: start: .* at \(6.5, 2.5, 0.0\) touches"):
        load_world(path)
    # ... and by the simulator, for a pose given at run time
    with pytest.raises(WorldError, match=r"box.yaml: start: the footprint at \(6.5, 2.5, 0.0\)"):
        Simulator(parse_world(BOX, "box.yaml")).reset((6.5, 2.5, 0.0))


def test_every_builtin_world_loads_and_its_start_is_free():
    names = builtin_worlds()
    assert {
        "msu-floor2",
        "msu-floor3",
        "scenarios-16",
        "corridor-obstacles",
        "unknown-obstacles",
        "tuning-obstacles",
        "tuning-corridors",
        "tuning-narrows",
        "tuning-shuttles",
        "tuning-floor",
        "ring",
        "planner-30x25",
        "corner-37x24",
        "crowd",
        "tuning-crowd",
        "tuning-crowd-drive",
    } <= set(names)
    for name in names:
        w = load_world(name)
        sim = Simulator(w, seed=0)
        assert sim.clearance() > 0.0, name
    scen = load_world("scenarios-16").meta["scenarios"]
    assert len(scen) == 16
    w = load_world("unknown-obstacles")
    assert w.start == (4.8, 3.0, 0.0) and w.goals["G3"] == (18.6, 27.6)
    assert all(not ob.known for ob in w.obstacles)


def test_the_navigate_tuning_world_shares_nothing_with_the_reported_one():
    tuning, reported = load_world("tuning-obstacles"), load_world("unknown-obstacles")
    assert tuning.size == reported.size
    assert all(not ob.known for ob in tuning.obstacles)
    assert tuning.start[:2] != reported.start[:2]
    assert not set(tuning.goals.values()) & set(reported.goals.values())
    assert not polygons(tuning) & polygons(reported)


def polygons(world) -> set:
    """The world's obstacles as hashable vertex tuples."""
    return {tuple(map(tuple, ob.polygon)) for ob in world.obstacles}


def widest_lanes(world) -> list[float]:
    """The widest free lane across the corridor beside each obstacle (m), the corridor being
    the loop's side the obstacle stands on, 3 m wide."""
    loop = np.asarray(world.meta["loop"], dtype=float)
    (x0, y0), (x1, y1) = loop.min(axis=0), loop.max(axis=0)
    lanes = []
    for ob in world.obstacles:
        p = np.asarray(ob.polygon)
        cx, cy = p.mean(axis=0)
        if abs(cy - y0) <= 1.5 or abs(cy - y1) <= 1.5:
            low, (a, b) = (y0 if abs(cy - y0) <= 1.5 else y1) - 1.5, (p[:, 1].min(), p[:, 1].max())
        else:
            low, (a, b) = (x0 if abs(cx - x0) <= 1.5 else x1) - 1.5, (p[:, 0].min(), p[:, 0].max())
        lanes.append(max(a - low, low + 3.0 - b))
    return lanes


@pytest.mark.parametrize("name", ["tuning-corridors", "tuning-narrows", "tuning-shuttles"])
def test_the_attention_tuning_worlds_are_corridor_loops_of_other_obstacles(name):
    tuning, reported = load_world(name), load_world("corridor-obstacles")
    assert tuning.size != reported.size and tuning.meta["loop"] != reported.meta["loop"]
    assert not polygons(tuning) & polygons(reported)
    # its obstacles stand in the corridors (within the loop's outer wall, 1.5 m beyond its
    # centreline), as Fig. 5.9's do, each leaving a lane of at least 1 m free across the
    # corridor (a point 0.5 m clear of everything) beside it
    sim = Simulator(tuning, seed=0)
    loop = np.asarray(tuning.meta["loop"], dtype=float)
    low, high = loop.min(axis=0) - 1.5, loop.max(axis=0) + 1.5
    assert all(((low < ob.polygon) & (ob.polygon < high)).all() for ob in tuning.obstacles)
    for a, b in zip(loop, loop[1:], strict=False):
        u = (b - a) / np.linalg.norm(b - a)
        for t in np.linspace(0.0, 1.0, 200):
            across = [a + (b - a) * t + s * np.array([-u[1], u[0]]) for s in np.linspace(-1, 1, 21)]
            assert max(sim.index.clearance(x, y, 1.0) for x, y in across) >= 0.5, (a, b, t)


def test_the_second_attention_tuning_world_narrows_its_corridors_as_the_reported_one_does():
    # corridor-obstacles stands four of its ten obstacles mid-corridor, 1.1-1.2 m free beside
    # them; tuning-corridors stands all but one against a wall, 1.3 m or more beside them
    narrow = lambda name: sum(w < 1.25 for w in widest_lanes(load_world(name)))  # noqa: E731
    assert narrow("corridor-obstacles") == 4
    assert narrow("tuning-corridors") == 0
    assert narrow("tuning-narrows") == 4
    assert sorted(widest_lanes(load_world("corridor-obstacles")))[:4] == pytest.approx(
        [1.1, 1.1, 1.2, 1.2]
    )


def test_the_third_attention_tuning_world_cuts_its_loop_as_the_reported_one_does():
    # obstacles with under 1.65 m beside them, which the avoidance teacher (0.5 m a side of the
    # 0.7 m body) does not drive past: seven of corridor-obstacles', six of tuning-shuttles',
    # two of tuning-corridors'
    blocks = lambda name: sum(w < 1.65 for w in widest_lanes(load_world(name)))  # noqa: E731
    assert blocks("corridor-obstacles") == 7
    assert blocks("tuning-shuttles") == 6
    assert blocks("tuning-corridors") == 2


def test_the_crowd_is_taught_among_other_walkers_than_it_is_tested_among():
    tuning, reported = load_world("tuning-crowd"), load_world("crowd")
    assert tuning.size[1] == reported.size[1] and tuning.size[0] != reported.size[0]
    walker = lambda p: (tuple(map(tuple, p.path)), p.speed)  # noqa: E731
    assert not {walker(p) for p in tuning.people} & {walker(p) for p in reported.people}
    # its tuning drives go to a third corridor, like the reported one in kind (eight walkers
    # in its two lanes), sharing no walker with either
    driven = load_world("tuning-crowd-drive")
    assert len(driven.people) == len(reported.people) and driven.size[1] == reported.size[1]
    assert {p.path[0][1] for p in driven.people} == {p.path[0][1] for p in reported.people}
    assert len({driven.size[0], tuning.size[0], reported.size[0]}) == 3
    others = {walker(p) for p in tuning.people + reported.people}
    assert not {walker(p) for p in driven.people} & others
    # the robot turns 0.6 m from each end wall; where it is taught, as where it is tuned, some
    # walkers turn back 0.9 m short of those turns, so it learns to turn beside a waiting person
    for world in (tuning, driven):
        turns = (0.6, world.size[0] - 0.6)
        ends = {float(x) for p in world.people for x in p.path[:, 0]}
        assert all(any(abs(abs(x - t) - 0.9) < 1e-9 for x in ends) for t in turns), world.name


def test_unknown_world_names_the_built_in_ones():
    with pytest.raises(WorldError, match="built-in: .*msu-floor2"):
        load_world("nonesuch")


def test_rasterise_marks_walls_and_respects_the_unknown_flag():
    w = parse_world(BOX)
    prior = rasterise(w, 0.1)
    truth = rasterise(w, 0.1, unknown=True)
    assert prior.shape == (60, 100)
    assert prior.occupied[0, :].all() and prior.occupied[:, 0].all() and prior.occupied[-1].all()
    assert not prior.occupied[25, 65] and truth.occupied[25, 65]  # inside the unknown box
    assert not truth.occupied[15, 20]  # free floor near the start
    # The box covers 1 m^2 = 100 cells, plus the cells its edges touch.
    extra = truth.occupied.sum() - prior.occupied.sum()
    assert 100 <= extra <= 144


def free_map(rows: int = 20, cols: int = 30) -> np.ndarray:
    return np.full((rows, cols), 254, dtype=np.uint8)  # free: p = 1/255 < free_thresh


def write_ros_map(folder, pixels: np.ndarray, resolution: float, origin: str, extra: str = ""):
    """A map_server map (PGM + YAML, trinary thresholds) in ``folder``; returns the YAML."""
    Image.fromarray(pixels).save(folder / "map.pgm")
    (folder / "map.yaml").write_text(
        f"image: map.pgm\nresolution: {resolution}\norigin: {origin}\n"
        f"occupied_thresh: 0.65\nfree_thresh: 0.196\n{extra}"
    )
    return folder / "map.yaml"


def test_ros_map_server_maps_are_read(tmp_path):
    pixels = free_map()
    pixels[0, :] = 0  # top row occupied (image row 0 is the map's top)
    pixels[:, 29] = 0
    write_ros_map(tmp_path, pixels, 0.05, "[-1.0, -2.0, 0.0]", "negate: 0\n")
    grid, unknown = read_ros_map(tmp_path / "map.yaml")
    assert unknown == 0
    assert grid.shape == (20, 30) and grid.origin == (-1.0, -2.0)
    assert grid.occupied[19, :].all() and grid.occupied[:, 29].all()
    assert grid.occupied.sum() == 30 + 20 - 1
    world = load_world(tmp_path / "map.yaml")
    assert world.size == pytest.approx((1.5, 1.0))
    back = rasterise(world, 0.05)
    assert back.occupied[19, 5] and back.occupied[5, 29] and not back.occupied[5, 5]


def test_ros_map_errors_name_the_key(tmp_path):
    (tmp_path / "m.yaml").write_text("image: missing.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")
    with pytest.raises(WorldError, match="image: cannot read"):
        load_world(tmp_path / "m.yaml")


def test_unknown_cells_of_a_ros_map_are_solid_not_free(tmp_path):
    pixels = free_map()
    pixels[5:10, 10:20] = 205  # map_saver's unknown grey: p = 0.196..0.65
    pixels[0, 0] = 0  # one occupied cell
    write_ros_map(tmp_path, pixels, 0.1, "[0.0, 0.0, 0.0]")
    grid, unknown = read_ros_map(tmp_path / "map.yaml")
    assert unknown == 50
    assert grid.occupied.sum() == 51
    # image rows 5-9 are grid rows 10-14 (grid row 0 is the image's bottom row)
    assert grid.occupied[10:15, 10:20].all() and not grid.occupied[9, 10]
    world = load_world(tmp_path / "map.yaml")
    assert world.meta["ros_map"]["unknown_cells"] == 50
    # The world's walls enclose the unknown region (rows 10-14, columns 10-19) on every side.
    back = rasterise(world, 0.1).occupied
    assert back[9:11, 15].any() and back[14:16, 15].any()  # bottom and top edges
    assert back[12, 9:11].any() and back[12, 19:21].any()  # left and right edges
    assert not back[5, 5] and not back[12, 5]
    (tmp_path / "bad.yaml").write_text(
        "image: map.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nfree_thresh: 0.9\n"
    )
    with pytest.raises(WorldError, match="free_thresh"):
        load_world(tmp_path / "bad.yaml")


BLOCKED = """\
name: blocked
size: [10.0, 6.0]
walls: [[[0, 0], [10, 0], [10, 6], [0, 6], [0, 0]]]
obstacles:
  - {{polygon: [[4, 2], [6, 2], [6, 4], [4, 4]], known: false}}
start: {start}
goals: {{G1: {goal}}}
"""


@pytest.mark.parametrize(
    ("start", "goal", "key", "line"),
    [
        ("[3.8, 3.0, 0.0]", "[8, 3]", "start", 6),  # the front of the 0.7 m square is inside
        ("[0.2, 3.0, 0.0]", "[8, 3]", "start", 6),  # through the wall
        ("[2.0, 3.0, 0.0]", "[6.2, 3.0]", "goals.G1", 7),  # 0.2 m from the unknown box
        ("[2.0, 3.0, 0.0]", "[9.8, 3.0]", "goals.G1", 7),  # 0.2 m from the wall
    ],
)
def test_a_start_or_goal_the_robot_cannot_stand_at_is_refused(tmp_path, start, goal, key, line):
    path = tmp_path / "w.yaml"
    path.write_text(BLOCKED.format(start=start, goal=goal))
    with pytest.raises(WorldError, match=rf"w.yaml:{line}: {key}: .*wall or an obstacle"):
        load_world(path)


def test_a_start_and_goal_with_room_are_accepted_and_the_robot_is_the_worlds_own(tmp_path):
    path = tmp_path / "w.yaml"
    path.write_text(BLOCKED.format(start="[3.5, 3.0, 0.0]", goal="[6.5, 3.0]"))
    assert load_world(path).start == (3.5, 3.0, 0.0)  # 0.15 m of room in front
    # The same start is too close for Dav but not for a robot declared smaller...
    text = BLOCKED.format(start="[3.7, 3.0, 0.0]", goal="[8, 3]")
    with pytest.raises(WorldError, match="dav footprint"):
        parse_world(text, "w.yaml")
    assert parse_world(text + "meta: {robot: jackal}\n", "w.yaml").start[0] == 3.7
    with pytest.raises(WorldError, match="meta.robot: unknown robot 'r2d2'"):
        parse_world(text + "meta: {robot: r2d2}\n", "w.yaml")
