"""The motor mapping (thesis 3.5.4): thrust and gating, subsumption, motor primitives."""

import numpy as np
import pytest

from dav.learn.motor import Gate, MotorPrimitives, Offer, subsume, thrust


def test_thrust_is_the_nearness_weighted_share_that_agrees():
    # weights 1 / (1 + d / d_mean), d_mean = 2: 2/3 for d = 1, 1/2 for d = 2, 2/5 for d = 3
    t = thrust([0.0, 1.0], [[0.0, 1.0], [1.0, 1.05], [0.05, 5.0]], [1.0, 2.0, 3.0], 0.1)
    total = 2 / 3 + 1 / 2 + 2 / 5
    np.testing.assert_allclose(t, [(2 / 3 + 2 / 5) / total, (2 / 3 + 1 / 2) / total])


def test_the_gate_blocks_effectors_below_threshold():
    primed, d = [[0.0, 1.0], [1.0, 1.0], [1.0, 1.0]], [1.0, 1.0, 1.0]
    passed, t = Gate(threshold=0.5, width=0.1).passes([0.0, 1.0], primed, d)
    assert passed.tolist() == [False, True]  # one in three agree on the first effector
    np.testing.assert_allclose(t, [1 / 3, 1.0])
    assert Gate(threshold=0.0).passes([0.0, 1.0], primed, d)[0].all()
    with pytest.raises(ValueError, match="thrust in"):
        Gate(threshold=1.5)


def test_subsumption_gives_the_higher_priority_and_lets_a_held_one_through():
    low, high = Offer(0, np.array([1.0]), "reflex"), Offer(2, np.array([-1.0]), "plan")
    assert subsume([low, high]) is high
    assert subsume([low, Offer(2, None, "plan")]) is low
    assert subsume([Offer(1, None)]) is None
    with pytest.raises(ValueError, match="one priority 2"):
        subsume([high, Offer(2, np.array([0.5]), "other")])


def test_primitives_of_practised_sequences_reconstruct_the_motor_signals():
    rng = np.random.default_rng(0)
    mix = np.array([[1.0, 0.5, -0.3], [0.2, -1.0, 0.7]])  # two rhythms driving three motors

    def rhythm(t, a, b):  # (len(t), 3) frames of a practised rhythm of period 10
        return np.outer(a * np.sin(2 * np.pi * t / 10), mix[0]) + np.outer(
            b * np.cos(2 * np.pi * t / 10), mix[1]
        )

    m = MotorPrimitives(3, window=10, n_components=4)  # a shift mixes sin and cos: 4 shapes
    t = 0
    for _ in range(100):  # stretches of 200 frames, each of its own amplitudes
        a, b = rng.normal(size=2)
        for frame in rhythm(np.arange(t, t + 200), a, b):
            m.practise(frame)
        t += 200
    practised = rhythm(np.arange(3, 13), *rng.normal(size=2))
    assert m.encode(practised).shape == (4,)
    assert m.error(practised) < 0.1 * np.sqrt(np.mean(practised**2))
    novel = rng.normal(size=(10, 3))  # outside the practised subspace
    assert m.error(novel) > 0.5 * np.sqrt(np.mean(novel**2))
    with pytest.raises(ValueError, match="3 finite values"):
        m.practise([0.0, np.nan, 1.0])
