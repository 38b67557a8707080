"""Caution in the unfamiliar: a brain's speed kept by how far its context lies from what it was
taught, and by whether its nearest lessons agree on the turn, computed by hand here."""

import math

import numpy as np
import pytest

from dav.learn.ihdr import PrimedContext
from dav.nav import presets
from dav.nav.caution import Caution
from dav.nav.drive import Episode
from dav.world import parse_world
from dav.world.sim import Simulator

ROOM = """\
name: room
size: [8.0, 6.0]
walls: [[[0, 0], [8, 0], [8, 6], [0, 6], [0, 0]]]
obstacles: [{polygon: [[4.6, 3.0], [5.4, 3.0], [5.4, 3.8], [4.6, 3.8]]}]
start: [1.5, 3.0, 0.0]
"""


def test_the_taught_speed_is_kept_near_and_scaled_by_the_distance_far():
    caution = Caution(distance=0.6, slowest=0.2)
    assert caution.factor(0.3) == 1.0 and caution.factor(0.6) == 1.0
    assert caution.factor(1.2) == pytest.approx(0.5)
    assert caution.factor(6.0) == 0.2  # 0.1, below the slowest kept
    # a match 2.4 away keeps a quarter of the speed, and the whole turn
    np.testing.assert_allclose(caution(np.array([2.0, -1.0]), primed(2.4)), [0.5, -1.0])


def primed(d: float, *turns: float) -> list[PrimedContext]:
    """Primed contexts, the nearest ``d`` away, turning ``turns`` (rad/s; one going straight
    without them)."""
    return [
        PrimedContext(np.zeros(3), np.array([0.5, w]), d + i, 1, i)
        for i, w in enumerate(turns or (0.0,))
    ]


def test_neighbours_that_turn_both_ways_cost_the_torn_fraction_too():
    caution = Caution(distance=0.6, neighbours=3, torn=0.5)
    action = np.array([1.0, 0.2])
    # near, and agreeing (straight on counts as neither way): the taught speed
    np.testing.assert_allclose(caution(action, primed(0.3, 0.4, 0.0, 0.04)), [1.0, 0.2])
    # near, and torn: half of it
    np.testing.assert_allclose(caution(action, primed(0.3, 0.4, 0.0, -0.4)), [0.5, 0.2])
    # a fourth neighbour is not asked
    np.testing.assert_allclose(caution(action, primed(0.3, 0.4, 0.3, 0.2, -0.4)), [1.0, 0.2])
    # torn and 1.2 away: half of half
    np.testing.assert_allclose(caution(action, primed(1.2, -0.1, 0.3)), [0.25, 0.2])
    # one neighbour is never torn
    np.testing.assert_allclose(Caution(neighbours=1)(action, primed(0.3, 0.4, -0.4)), action)


@pytest.mark.parametrize(
    ("settings", "message"),
    [
        ({"distance": 0.0}, "distance must be positive"),
        ({"distance": math.nan}, "distance must be positive"),
        ({"slowest": 0.0}, r"slowest must lie in \(0, 1\]"),
        ({"slowest": 1.5}, r"slowest must lie in \(0, 1\]"),
        ({"neighbours": 0}, "neighbours must be at least 1"),
        ({"neighbours": 2.5}, "neighbours must be a count"),
        ({"torn": 0.0}, r"torn must lie in \(0, 1\]"),
    ],
)
def test_bad_settings_are_named(settings, message):
    with pytest.raises(ValueError, match=message):
        Caution(**settings)


def test_an_episode_slows_the_brain_by_its_distance_from_what_it_was_taught():
    # A brain taught one scene (the start, one action) drives on: each cycle's executed action
    # is that action, its speed scaled by the distance of the cycle's context to the one
    # prototype, computed here from the two vectors.
    world = parse_world(ROOM, "room.yaml")
    sim = Simulator(world, seed=0)
    brain = presets.new_brain(presets.THRESHOLD)
    taught = np.array([0.8, 0.3])
    brain.learn_one(sim.last.scan, (0.0, 0.0), 0.0, taught)
    caution = Caution(distance=0.6)
    run = Episode(sim, brain, caution=caution)
    factors = []
    for _ in range(40):
        before = run.result
        cycle = run.cycle()
        velocity = (float(before.velocity[0]), float(before.velocity[2]))
        x = brain.features(before.scan, velocity, 0.0)[0]
        d = float(np.linalg.norm(x - brain.primed(x, 1)[0].x))
        factors.append(caution.factor(d))
        np.testing.assert_allclose(cycle.action, [taught[0] * factors[-1], taught[1]])
    assert factors[0] == 1.0 and min(factors) < 0.9  # where it was taught, and away from it


def test_an_episode_halves_the_speed_where_its_two_lessons_turn_both_ways():
    # Two lessons at the start, turning left when told heading 0 and right when told 1. Driven
    # with heading 0, the left one is the nearer; with both asked every cycle is torn, and the
    # speed is the left lesson's, scaled by its distance and halved; with one asked, not halved.
    world = parse_world(ROOM, "room.yaml")
    left, right = np.array([0.8, 0.3]), np.array([0.6, -0.3])
    for neighbours, halved in ((2, 0.5), (1, 1.0)):
        sim = Simulator(world, seed=0)
        brain = presets.new_brain(presets.THRESHOLD)
        brain.learn_one(sim.last.scan, (0.0, 0.0), 0.0, left)
        brain.learn_one(sim.last.scan, (0.0, 0.0), 1.0, right)
        taught = {
            tuple(p.y): p.x for p in brain.primed(brain.features(sim.last.scan, (0, 0), 0)[0])
        }
        assert set(taught) == {tuple(left), tuple(right)}  # both kept, apart
        caution = Caution(distance=0.6, neighbours=neighbours)
        run = Episode(sim, brain, caution=caution)
        for _ in range(20):
            before = run.result
            cycle = run.cycle()
            velocity = (float(before.velocity[0]), float(before.velocity[2]))
            x = brain.features(before.scan, velocity, 0.0)[0]
            d_left, d_right = (float(np.linalg.norm(x - taught[tuple(y)])) for y in (left, right))
            assert d_left < d_right
            expected = [left[0] * caution.factor(d_left) * halved, left[1]]
            np.testing.assert_allclose(cycle.action, expected)
