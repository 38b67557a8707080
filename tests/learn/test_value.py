"""The innate value system (thesis 3.5.5): the update queue, innate rewards, persistence."""

import json

import pytest

from dav.learn import Amnesic
from dav.learn.value import ValueSystem

PLAIN = Amnesic(n1=1e9, n2=2e9, b=0.0, d=1.0)  # mu(n) = 0: q is the plain running mean


def test_a_reward_propagates_back_through_the_queue_discounted_by_gamma():
    v = ValueSystem(gamma=0.5, queue=3, amnesic=PLAIN)
    for key in ("a", "b", "c", "d"):  # the queue holds the last three: b, c, d
        v.observe(key)
    v.reward(2.0)
    assert (v.value("d"), v.value("c"), v.value("b")) == (2.0, 1.0, 0.5)
    assert v.value("a") == 0.0  # out of the queue: not reached
    v.reward(0.0)  # second update of each: the running mean of the two targets
    assert v.value("d") == pytest.approx(1.0)
    assert v.value("c") == pytest.approx((1.0 + 0.5 * 1.0) / 2)


def test_innate_sensors_give_rewards_without_a_teacher():
    v = ValueSystem(queue=1, amnesic=PLAIN, innate={"collision": -1.0, "sweet": 0.5})
    v.observe(7)
    assert v.feel({"collision": 1.0, "sweet": 0.0}) == -1.0
    assert v.value(7) == -1.0 and v.rewards == 1
    assert v.feel({"collision": 0.0}) == 0.0 and v.rewards == 1  # nothing felt, no update
    with pytest.raises(ValueError, match=r"internal sensors \['pain'\]"):
        v.feel({"pain": 1.0})
    assert v.value(7) == -1.0  # the refused reading changed nothing


def test_bootstrapping_moves_the_newest_towards_gamma_times_the_next_value():
    v = ValueSystem(gamma=0.8, queue=2, amnesic=PLAIN, bootstrap=True)
    v.observe(1)
    v.propagate(0.5)
    assert v.value(1) == pytest.approx(0.4)
    off = ValueSystem(gamma=0.8, amnesic=PLAIN)
    off.observe(1)
    off.propagate(0.5)
    assert off.value(1) == 0.0


def test_the_primed_sensation_adds_its_innate_value():
    v = ValueSystem(judge=lambda s: -1.0 if s[0] <= 0 else 0.0)
    assert v.worth(3, [0.2]) == 0.0 and v.worth(3, [-0.1]) == -1.0 and v.worth(3) == 0.0


def test_values_of_tuple_keys_survive_a_json_round_trip():
    v = ValueSystem(gamma=0.5, queue=2, innate={"bump": -1.0})
    v.observe((4, 1))
    v.observe(9)
    v.reward(1.0)
    back = ValueSystem.from_meta(json.loads(json.dumps(v.to_meta())))
    assert back.q == v.q and back.innate == v.innate and back.rewards == 1
    with pytest.raises(ValueError, match="finite"):
        v.reward(float("nan"))
