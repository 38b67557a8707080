"""Starts and goals in a world's own frame: a ROS map's map frame, with its origin."""

import numpy as np
import pytest

from dav.nav import presets
from dav.nav.drive import drive
from dav.world import WorldError, load_world
from dav.world.places import place
from dav.world.sim import Simulator
from tests.world.test_model import write_ros_map


def corridor_map(folder):
    """An L-shaped corridor 2 m wide in a 10 m x 8 m map at 5 cm, origin (-3.2, 4.1):
    along y = 5.1..7.1 (map frame) from x = -2.2 to 4.8, then up x = 2.8..4.8 to y = 11.1.
    An unknown patch at the far end of the first leg."""
    pixels = np.zeros((160, 200), dtype=np.uint8)  # image row 0 is the top (y = 12.1)

    def rows(y0, y1):
        return slice(160 - round((y1 - 4.1) / 0.05), 160 - round((y0 - 4.1) / 0.05))

    def cols(x0, x1):
        return slice(round((x0 + 3.2) / 0.05), round((x1 + 3.2) / 0.05))

    pixels[rows(5.1, 7.1), cols(-2.2, 4.8)] = 254
    pixels[rows(5.1, 11.1), cols(2.8, 4.8)] = 254
    pixels[rows(5.1, 7.1), cols(-2.2, -1.7)] = 205  # unknown
    return write_ros_map(folder, pixels, 0.05, "[-3.2, 4.1, 0.0]")


def test_a_map_frame_point_is_offset_by_the_maps_origin(tmp_path):
    world = load_world(corridor_map(tmp_path))
    assert place(world, (0.0, 6.1, 0.5), "start") == pytest.approx([3.2, 2.0, 0.5])
    assert place(world, (3.8, 10.0), "goal") == pytest.approx([7.0, 5.9])


@pytest.mark.parametrize(
    "where, problem",
    [
        ((0.0, 8.0), r"\(0, 8\) is in an occupied cell"),
        ((-2.0, 6.0), r"\(-2, 6\) is in an unknown cell"),
        ((7.0, 6.0), r"off the map, which spans x -3.2 to 6.8, y 4.1 to 12.1"),
        ((np.nan, 6.0), "expected finite"),
    ],
)
def test_a_place_in_an_occupied_or_unknown_cell_is_refused(tmp_path, where, problem):
    world = load_world(corridor_map(tmp_path))
    with pytest.raises(WorldError, match=problem):
        place(world, where, "goal")


def test_the_teacher_drives_from_a_map_frame_start_to_a_map_frame_goal(tmp_path):
    world = load_world(corridor_map(tmp_path))
    start, goal = place(world, (-0.5, 6.1, 0.0), "start"), place(world, (3.8, 10.3), "goal")
    sim = Simulator(world, seed=0, start=start)
    run = drive(
        sim,
        None,
        seconds=60,
        controller=presets.goal_teacher(),
        goal=tuple(goal),
        planner=presets.planner(world),
    )
    assert run.success and run.collisions == 0
    assert np.hypot(*(run.trajectory[-1, :2] - goal)) < 0.5


def test_a_world_files_frame_is_its_own(tmp_path):
    world = load_world("unknown-obstacles")
    assert place(world, (5.0, 5.0, 0.0), "start").tolist() == [5.0, 5.0, 0.0]
    with pytest.raises(WorldError, match="outside the world"):
        place(world, (-1.0, 5.0), "goal")
