"""The teacher, the brain and the on-line loop: learning works, and only learning makes it."""

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from dav.cli import app
from dav.nav import presets
from dav.nav.drive import drive
from dav.nav.navigator import Brain, navigator_tree
from dav.persist import BrainFileError
from dav.world import parse_world
from dav.world.laser import Laser
from dav.world.load import DATA_DIR
from dav.world.robot import RobotSpec
from dav.world.sim import Simulator

RING = (DATA_DIR / "ring.yaml").read_text()  # the built-in ring, as a world file's text
TEACHER = presets.goal_teacher()


@pytest.fixture(scope="module")
def taught():
    """A navigation brain taught for 150 s in the ring as the attention experiment teaches one
    (its brain and its teacher)."""
    world = parse_world(RING, "ring.yaml")
    brain = presets.avoidance_brain()
    result = drive(
        Simulator(world, seed=0), brain, seconds=150, teacher=presets.avoidance_teacher()
    )
    return world, brain, result


def test_the_teacher_keeps_the_robot_safe_while_it_learns(taught):
    _, brain, result = taught
    assert result.collisions == 0 and result.imposed == brain.samples > 100
    assert result.path_length > 15 and result.min_clearance > 0.05


def test_a_taught_brain_drives_on_its_own_and_an_untaught_one_does_not(taught):
    world, brain, _ = taught
    alone = drive(Simulator(world, seed=1), brain, seconds=90)
    assert alone.collisions == 0 and alone.path_length > 8.0
    untaught = drive(Simulator(world, seed=1), Brain(), seconds=90)
    assert untaught.path_length == 0.0


def test_the_teacher_intervenes_only_when_the_robot_is_wrong():
    world = parse_world(RING)
    sim = Simulator(world, robot=RobotSpec.dav().with_(laser=Laser(noise_sd=0.0)), seed=0)
    scan = sim.reset().scan
    good = TEACHER.action(scan, sim.laser.bearings, sim.laser.max_range, 0.0)
    assert good[0] > 0  # a free corridor ahead: it drives
    assert TEACHER.intervene(good, scan, sim.laser.bearings, sim.laser.max_range, 0.0) is None
    wrong = np.array([1.0, math.pi / 2])  # hard left into the inner wall
    lesson = TEACHER.intervene(wrong, scan, sim.laser.bearings, sim.laser.max_range, 0.0)
    assert lesson is not None and abs(lesson[1]) < math.pi / 2


def test_brains_round_trip_and_act_the_same(taught, tmp_path):
    world, brain, _ = taught
    brain.save(tmp_path / "b.dav")
    back = Brain.load(tmp_path / "b.dav")
    scan = Simulator(world, seed=3).reset().scan
    x1, _, _ = brain.features(scan, (0.3, 0.1), 0.2)
    x2, _, _ = back.features(scan, (0.3, 0.1), 0.2)
    np.testing.assert_array_equal(x1, x2)
    np.testing.assert_array_equal(brain.act(x1), back.act(x2))
    with pytest.raises(ValueError, match="untrained brain"):
        Brain().save(tmp_path / "empty.dav")
    (tmp_path / "junk.dav").write_bytes(b"junk")
    with pytest.raises(BrainFileError, match="not a Dav file"):
        Brain.load(tmp_path / "junk.dav")


def test_train_and_navigate_from_the_command_line(tmp_path):
    (tmp_path / "ring.yaml").write_text(RING)
    runner = CliRunner()
    world, brain = str(tmp_path / "ring.yaml"), str(tmp_path / "ring.dav")
    r = runner.invoke(app, ["train", "--world", world, "--out", brain, "--minutes", "1"])
    assert r.exit_code == 0, r.output
    r = runner.invoke(
        app,
        ["navigate", "--world", world, "--brain", brain, "--wander", "--minutes", "0.5", "--json"],
    )
    assert r.exit_code == 0, r.output
    figures = json.loads(r.output)
    assert set(figures) >= {"success", "collisions", "time", "path_length", "min_clearance"}
    assert 0 < figures["time"] <= 30.0 + 1e-6
    assert figures["success"] == (figures["collisions"] == 0)
    r = runner.invoke(app, ["navigate", "--world", world, "--brain", brain, "--goal", "nowhere"])
    assert r.exit_code != 0 and "far" in r.output


def _samples(n: int, seed: int = 0):
    """Scans of a wall at an angle and a distance that grows from sample to sample (the scenes
    of a teaching session change), with random velocities and actions."""
    rng = np.random.default_rng(seed)
    bearings = np.linspace(-math.pi / 2, math.pi / 2, 361)
    for i in range(n):
        d, tilt = 0.6 + 3.4 * i / n + rng.uniform(0, 0.3), rng.uniform(-0.5, 0.5)
        scan = np.minimum(d / np.maximum(np.cos(bearings - tilt), 1e-3), 8.0)
        yield scan, rng.uniform([0, -1], [1, 1]), 0.0, rng.uniform([0, -1], [1, 1])


def test_while_settling_every_sample_is_recalled_with_the_statistics_of_now():
    # A nearest-prototype tree recalls each distinct sample exactly when the stored
    # prototypes and the query are normalised alike; prototypes stored with the drifting
    # statistics of their moment (the brain's settling period switched off) do not.
    data = list(_samples(120))
    for settle, exact in ((200, True), (0, False)):
        brain = Brain(tree=navigator_tree(n_f=16, leaf_model="nn"), settle=settle)
        if settle == 0:  # learn as if never settling: statistics move, nothing is rebuilt
            for scan, v, h, y in data:
                _, z, _ = brain.features(scan, v, h)
                brain.context.update(z, v, h)
                brain.tree.learn_one(brain.features(scan, v, h)[0], y)
                brain.samples += 1
        else:
            for scan, v, h, y in data:
                brain.learn_one(scan, v, h, y)
        recalled = [np.allclose(brain.predict_one(s, v, h), y) for s, v, h, y in data]
        assert all(recalled) if exact else np.mean(recalled) < 0.9


def test_after_settling_the_statistics_are_held_and_the_early_samples_dropped(tmp_path):
    data = list(_samples(60, seed=1))
    brain = Brain(tree=navigator_tree(n_f=16, leaf_model="nn"), settle=40)
    for scan, v, h, y in data[:30]:
        brain.learn_one(scan, v, h, y)
    assert not brain.settled and len(brain.early) == 30
    brain.save(tmp_path / "half.dav")  # saved while settling: resumes where it was
    resumed = Brain.load(tmp_path / "half.dav")
    for b in (brain, resumed):
        for scan, v, h, y in data[30:]:
            b.learn_one(scan, v, h, y)
    assert brain.settled and brain.early == [] and resumed.early == []
    assert brain.context.parts["r"].n == 40  # learned from the first 40 samples only
    x = brain.features(data[0][0], data[0][1], 0.0)[0]
    np.testing.assert_array_equal(x, resumed.features(data[0][0], data[0][1], 0.0)[0])
    np.testing.assert_array_equal(brain.act(x), resumed.act(x))


def test_a_bad_action_is_refused_and_nothing_learned_is_lost():
    brain = Brain(tree=navigator_tree(n_f=16, leaf_model="nn"), settle=10)
    data = list(_samples(5))
    for scan, v, h, y in data:
        brain.learn_one(scan, v, h, y)
    before = (brain.samples, len(brain.early), brain.context.parts["r"].n)
    with pytest.raises(ValueError, match="finite"):
        brain.learn_one(data[0][0], data[0][1], 0.0, (np.nan, 0.0))
    with pytest.raises(ValueError, match=r"a scan must have shape \(361,\), got \(10,\)"):
        brain.learn_one(data[0][0][:10], data[0][1], 0.0, (0.5, 0.0))
    assert (brain.samples, len(brain.early), brain.context.parts["r"].n) == before


def test_a_brain_with_a_reach_senses_nothing_beyond_it(tmp_path):
    # Two open views (nothing within T = 2 m, so eq. 5.5 attends to every reading) that differ
    # only beyond 2 m: cut at reach = T they are the same context, so the heading alone
    # decides; as measured they are far apart.
    open_room = np.linspace(3.0, 40.0, 361)
    other_room = np.full(361, 12.0)
    data = list(_samples(50, seed=2))
    cut = Brain(tree=navigator_tree(n_f=16, leaf_model="nn"), settle=20, reach=2.0)
    full = Brain(tree=navigator_tree(n_f=16, leaf_model="nn"), settle=20)
    for brain in (cut, full):
        for scan, v, h, y in data:
            brain.learn_one(scan, v, h, y)
    x1, z1, _ = cut.features(open_room, (0.5, 0.0), 1.0)
    x2, _, _ = cut.features(other_room, (0.5, 0.0), 1.0)
    np.testing.assert_array_equal(x1, x2)
    np.testing.assert_array_equal(z1, np.full(361, 2.0))
    apart = (
        full.features(open_room, (0.5, 0.0), 1.0)[0] - full.features(other_room, (0.5, 0.0), 1.0)[0]
    )
    assert np.linalg.norm(apart) > 1.0
    cut.save(tmp_path / "cut.dav")
    assert Brain.load(tmp_path / "cut.dav").reach == 2.0
    with pytest.raises(ValueError, match="reach must be a positive distance, got -1"):
        Brain(reach=-1.0)


def test_the_brain_is_a_type_3_system_of_the_architectures_parts():
    from dav.learn.architecture import PARTS

    brain = Brain()
    assert brain.mind.parts == PARTS[3]  # R (the tree), V, T (attention), M (the release gate)
    assert brain.mind.reality is brain.tree and brain.mind.values is brain.values
    assert Brain(attention=None).mind.parts == PARTS[3] - {"T"}  # the raw scan: no selection


CLOSET = """\
name: closet
size: [3.0, 3.0]
walls: [[[1.0, 1.0], [2.0, 1.0], [2.0, 2.0], [1.0, 2.0], [1.0, 1.0]]]
start: [1.5, 1.5, 0.0]
"""


def test_a_teacher_s_stand_held_not_learned_is_still_executed():
    # A closet 1 m square round a 0.7 m body: the teacher turns where it can and stands
    # where it cannot; held, its stands move the robot as taught ones do.
    from dav.nav.drive import Episode
    from dav.nav.oracle import Oracle

    runs, lessons = {}, {}
    for learns in (True, False):
        learned = lessons[learns] = []
        run = runs[learns] = Episode(
            Simulator(parse_world(CLOSET), seed=0),
            Brain(),
            goal=(2.8, 2.8),
            teacher=Oracle(),
            learns_stands=learns,
            on_lesson=lambda scan, velocity, heading, action, out=learned: out.append(action),
        )
        for _ in range(20):
            assert run.cycle().source == "teacher"
    stands = sum(not a.any() for a in lessons[True])
    assert stands > 0 and runs[True].held == 0 and runs[True].brain.samples == 20
    assert not any(not a.any() for a in lessons[False])
    assert runs[False].held == stands and runs[False].imposed == 20 - stands
    assert runs[False].brain.samples == 20 - stands
    np.testing.assert_array_equal(np.array(runs[True].poses), np.array(runs[False].poses))


def test_a_brain_that_senses_nearness_recalls_what_it_was_taught_and_keeps_it_when_saved(
    tmp_path,
):
    # Settling rebuilds the tree from the kept scans with the statistics of now: in 1/r as
    # they were learned, or a taught sample would not be recalled; a saved brain senses alike.
    data = list(_samples(120, seed=3))
    brain = presets.new_brain(2.0, leaf=16, nearness=1.0)
    brain.settle = 80
    for scan, v, h, y in data:
        brain.learn_one(scan, v, h, y)
    assert brain.settled and brain.context.nearness
    assert all(np.allclose(brain.predict_one(s, v, h), y) for s, v, h, y in data)
    brain.save(tmp_path / "near.dav")
    back = Brain.load(tmp_path / "near.dav")
    scan, v, h, _ = data[7]
    x, z, _ = brain.features(scan, v, h)
    np.testing.assert_array_equal(back.features(scan, v, h)[0], x)
    np.testing.assert_allclose(back.ranges_of(x), z, rtol=1e-12)  # the attended scan, in m


def test_a_widened_brain_senses_a_gap_narrower_than_its_widening_closed(tmp_path):
    # Widened by 3 beams each reading is the nearest of the 7 around it: a gap of 5 open
    # beams in a wall 1 m away reads closed, one of 41 reads open over its middle 35.
    wall = np.full(361, 1.0)
    narrow, wide = wall.copy(), wall.copy()
    narrow[178:183] = wide[160:201] = 2.0
    brain = Brain(attention=None, widen=3)
    np.testing.assert_array_equal(brain.features(narrow, (0.0, 0.0), 0.0)[1], wall)
    expected = wall.copy()
    expected[163:198] = 2.0
    np.testing.assert_array_equal(brain.features(wide, (0.0, 0.0), 0.0)[1], expected)
    # taught, saved and loaded, it senses alike
    taught = presets.new_brain(2.0, leaf=16, widen=3)
    taught.settle = 80
    data = list(_samples(120, seed=4))
    for scan, v, h, y in data:
        taught.learn_one(scan, v, h, y)
    taught.save(tmp_path / "wide.dav")
    back = Brain.load(tmp_path / "wide.dav")
    scan, v, h, _ = data[9]
    assert back.widen == 3
    np.testing.assert_array_equal(back.features(scan, v, h)[0], taught.features(scan, v, h)[0])
    for bad in (-1, 1.5, True):
        with pytest.raises(ValueError, match="widen is a count of beams >= 0, got"):
            Brain(widen=bad)
