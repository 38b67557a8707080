"""The sensorimotor cycle (thesis 3.5.6), the priming mapping (3.4.3) and types 1-6 (3.3)."""

import numpy as np
import pytest

from dav.learn import IHDRRegressor
from dav.learn.architecture import PARTS, Levels, build
from dav.learn.motor import Gate
from dav.learn.priming import PrimingMapping
from dav.learn.sensorimotor import MentalCycle, SensorimotorSystem
from dav.learn.sensory import Area, AttentionSelector, SensoryMapping
from dav.learn.value import ValueSystem


def test_type_k_has_exactly_the_parts_of_its_definition():
    shm = SensoryMapping(4, [Area(2, 2, components=1)])
    got = {k: build(k, 4, 1, **({"sensory": shm} if k == 5 else {})).parts for k in range(1, 6)}
    assert got == PARTS
    assert PARTS[2] - PARTS[1] == {"T"} and PARTS[3] - PARTS[2] == {"M"}
    assert PARTS[4] - PARTS[3] == {"S_i"}
    with pytest.raises(ValueError, match="Type-1 architecture has no M, T"):
        build(1, 4, 1, gate=Gate(), attention=AttentionSelector(4, [[0]]))
    with pytest.raises(ValueError, match="Type-3 architecture has no S_i"):
        build(3, 4, 1, internal=True)
    with pytest.raises(ValueError, match="needs its sensory mapping"):
        build(5, 4, 1)


def test_an_imposed_action_overrides_and_is_primed_next_time():
    s = build(1, 2, 1)
    step = s.step([0.0, 1.0], action=[0.7])
    assert step.imposed and step.action.tolist() == [0.7]
    again = s.step([0.0, 1.0])
    assert again.chosen.source == "tree" and again.action.tolist() == [0.7]
    listed = build(1, 2, 1, repertoire=[[0.7], [0.1]])
    listed.step([0.0, 1.0], action=[0.7])
    assert listed.lists[0][0].action.tolist() == [0.7]  # the action joined the primed list
    with pytest.raises(ValueError, match="1 finite values"):
        s.step([0.0, 1.0], action=[np.nan])
    assert s.step([0.0, 1.0]).action.tolist() == [0.7]  # the refused lesson changed nothing


def test_the_gate_holds_an_action_its_neighbours_contradict():
    tree = IHDRRegressor(vq_radius=0.0)
    X = np.array([[0.0], [0.1], [0.2], [0.3]])
    tree.fit(X, np.array([[1.0], [-1.0], [-1.0], [-1.0]]))
    strict = SensorimotorSystem(1, 1, reality=tree, gate=Gate(threshold=0.6), self_training=False)
    step = strict.step([0.0])  # matched prototype says 1, its three neighbours -1
    assert step.action is None and step.thrust[0] < 0.6
    loose = SensorimotorSystem(1, 1, reality=tree, gate=Gate(threshold=0.0), self_training=False)
    assert loose.step([0.0]).action is not None


def test_a_value_below_the_release_value_is_held_and_the_next_best_released():
    v = ValueSystem(queue=1, innate={"bump": -1.0})
    s = build(3, 1, 1, values=v, gate=Gate(threshold=0.0), repertoire=[[0.0], [1.0]],
              release_value=-0.5)  # fmt: skip
    s.step([0.5], action=[1.0])
    s.step([0.5], feel={"bump": 1.0})  # the bump punishes the action of the cycle before
    for _ in range(10):
        assert s.step([0.5]).action.tolist() == [0.0]


def test_type_4_rehearses_and_declines_a_consequence_it_never_suffered():
    """Taught only safe moves (d' = d - a, d > 0), a Type-4 agent primes the sensation a held
    action would bring and declines the one that primes contact; Type-2 has to try it."""

    def judge(s):  # contact is innately bad
        return -1.0 if s[0] <= 0.0 else 0.0

    rng = np.random.default_rng(0)
    agents = {
        k: build(k, 1, 1, values=ValueSystem(judge=judge), repertoire=[[0.0], [0.3]], seed=k)
        for k in (2, 4)
    }
    for s in agents.values():
        d = 1.0
        for _ in range(300):
            a = rng.choice([0.0, 0.1, 0.3]) if d > 0.35 else 0.0
            s.step([d], action=[a])
            d = d - a if d - a > 0.35 else rng.uniform(0.5, 1.0)
    tries = {k: sum(s.step([0.15], learn=False).action[0] == 0.3 for _ in range(20))
             for k, s in agents.items()}  # fmt: skip
    assert tries[4] == 0 and tries[2] > 0


def test_attention_is_an_internal_action_fed_back_through_a_unit_delay():
    sel = AttentionSelector(4, [[0, 1], [2, 3]])
    s = build(2, 4, 1, attention=sel)
    x = np.array([1.0, 2.0, 3.0, 4.0])
    first = s.step(x, action=[0.0], attention=1)  # attends square 0, chooses square 1 next
    assert first.context.tolist() == [1.0, 2.0, 0.0, 0.0] and first.attention == 1
    second = s.step(x, action=[0.0], attention=0)
    assert second.context.tolist() == [0.0, 0.0, 3.0, 4.0]
    for _ in range(3):  # the taught saccade loop, then on its own
        s.step(x, action=[0.0], attention=1)
        s.step(x, action=[0.0], attention=0)
    alone = [s.step(x).attention for _ in range(4)]
    assert alone == [1, 0, 1, 0]


def test_the_gate_keeper_holds_the_last_context():
    s = SensorimotorSystem(1, 1, gate_keeper=True)
    s.step([1.0], action=[0.0], hold=True)
    assert s.step([5.0], action=[0.0], hold=False).context.tolist() == [1.0]
    assert s.step([7.0], action=[0.0]).context.tolist() == [7.0]


def test_the_priming_mapping_learns_the_context_horizon_frames_ahead():
    f = PrimingMapping(horizon=3, tree=IHDRRegressor(vq_radius=0.0))
    assert f.prime([0.0]) is None
    for t in range(40):
        f.learn([float(t)], [float(t)])
    assert f.learned == 37
    assert f.prime([10.0])[0] == pytest.approx(13.0, abs=0.3)
    with pytest.raises(ValueError, match="at least one frame"):
        PrimingMapping(0)


def test_attending_the_far_primed_context_acts_horizon_frames_ahead():
    """F learns (sensation, action) ``horizon`` frames on; the internal action ``far`` gives
    the motor mapping that action instead of the near one."""
    s = SensorimotorSystem(1, 1, priming=PrimingMapping(2, IHDRRegressor(vq_radius=0.0)))
    for t in range(60):  # a rhythm of four frames, each with its own taught action
        s.step([t % 4 / 4], action=[float(t % 4)])
    near, ahead = s.step([0.0], learn=False), s.step([0.0], far=True, learn=False)
    assert near.action[0] == pytest.approx(0.0, abs=0.05)
    assert ahead.chosen.source == "far" and ahead.action[0] == pytest.approx(2.0, abs=0.05)
    assert ahead.chosen.sensation[0] == pytest.approx(0.5, abs=0.05)


def test_the_mental_cycle_keeps_its_period_and_counts_overruns():
    now = [0.0]
    slept = []
    work = iter([0.3, 0.3, 1.5, 0.2, 0.2])  # cycle 3 overruns a period of 1

    def body(i):
        now[0] += next(work)

    def sleep(dt):
        slept.append(round(dt, 9))
        now[0] += dt

    report = MentalCycle(1.0, clock=lambda: now[0], sleep=sleep).run(body, 5)
    assert slept == [0.7, 0.7, 0.8, 0.8]  # after the overrun the schedule restarts from it
    assert report.overruns == 1 and report.cycles == 5 and report.busy_max == 1.5
    assert now[0] == pytest.approx(0.3 + 0.7 + 0.3 + 0.7 + 1.5 + 0.2 + 0.8 + 0.2 + 0.8)
    with pytest.raises(ValueError, match="positive period"):
        MentalCycle(0.0)


def test_type_6_feeds_the_lower_primed_contexts_to_the_higher_level():
    a, b = build(1, 2, 1), build(1, 2, 1)
    top = build(1, 3, 1)  # two lower primed actions and the one sensor no level takes
    levels = Levels([(a, [0, 1]), (b, [2, 3])], top, 5)
    levels.step(np.array([1.0, 0.0, 0.0, 1.0, 0.5]), actions=[[0.2], [0.8]], action=[1.0])
    won, step, lower = levels.step(np.array([1.0, 0.0, 0.0, 1.0, 0.5]))
    assert [s.action.tolist() for s in lower] == [[0.2], [0.8]]
    assert step.context.tolist() == [0.2, 0.8, 0.5]
    assert won.tolist() == [1.0]  # the higher level subsumes the lower ones
    with pytest.raises(ValueError, match="must take 3 inputs"):
        Levels([(a, [0, 1]), (b, [2, 3])], build(1, 2, 1), 5)
