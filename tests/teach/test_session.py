"""The teaching session, its recording and replay, and the value system it feeds."""

import numpy as np
import pytest

from dav.learn import IHDRRegressor
from dav.learn.value import ValueSystem
from dav.nav.arcs import arc_command
from dav.nav.navigator import Brain
from dav.teach import recording
from dav.teach.session import HOLD, Session


@pytest.fixture
def session(tmp_path):
    s = Session("msu-floor2", folder=tmp_path)
    yield s
    s.recorder.close()


def test_a_click_imposes_the_arc_through_it_and_trains_the_brain(session):
    session.set_teacher(False)
    now = [100.0]
    session.clock = lambda: now[0]  # wall-clock time, advanced by hand
    v, w = session.impose_point(2.0, 0.5)
    assert (v, w) == pytest.approx(arc_command(2.0, 0.5))
    assert w == pytest.approx(v * 2 * 0.5 / (2.0**2 + 0.5**2))  # omega = v / r, r = d^2 / 2y
    c = session.cycle()
    assert c.source == "person" and c.action == pytest.approx([v, w])
    assert session.brain.samples == 1
    # The action stays imposed for HOLD seconds of wall-clock time, however many cycles run.
    assert [session.cycle().source for _ in range(20)] == ["person"] * 20
    now[0] += HOLD + 0.01
    assert session.cycle().source == "brain"


def test_the_scripted_teacher_trains_while_the_robot_performs(session):
    for _ in range(300):
        session.cycle()
    snap = session.snapshot()
    assert 0 < snap["samples"] < 300  # it intervened, not on every cycle
    assert snap["collisions"] == 0 and snap["laps"] > 0.05
    assert snap["samples"] == session.brain.tree.tree_stats()["samples"]
    assert len(snap["scan"]) == len(snap["attention"]) == len(snap["primed"]) == 361


def test_bad_input_names_the_problem_and_keeps_what_was_learned(session, tmp_path):
    with pytest.raises(ValueError, match="nothing has been learned"):
        session.reward(-1)
    for _ in range(50):
        session.cycle()
    before = session.brain.samples
    with pytest.raises(ValueError, match="finite"):
        session.impose(float("nan"), 0.0)
    bad = tmp_path / "junk.dav"
    bad.write_bytes(b"not a brain")
    with pytest.raises(ValueError):
        session.load(bad)
    assert session.brain.samples == before and session.episode.brain is session.brain


def test_a_reward_reaches_the_value_system_and_changes_the_choice():
    brain = Brain.for_teaching()
    rng = np.random.default_rng(0)
    z0 = np.full(361, 3.0)
    for i in range(40):  # neighbouring contexts, two different actions
        z = z0 + rng.normal(0, 0.05, 361)
        brain.learn_one(z, (0.5, 0.0), 0.0, (0.8, 0.3) if i % 2 else (0.8, -0.3))
    x = brain.features(z0, (0.5, 0.0), 0.0)[0]
    action, primed = brain.decide(x)
    assert action == pytest.approx(brain.tree.predict_one(x))  # no reward: the tree's estimate
    brain.reward(-1.0)
    assert brain.values.value(primed[0].id) == pytest.approx(-1.0)
    chosen, again = brain.decide(x)
    assert [p.id for p in again] == [p.id for p in primed]
    best = next(p for p in primed if brain.values.value(p.id) == 0.0)  # eq. 4.3, nearest first
    assert chosen == pytest.approx(best.y)


def test_the_value_update_follows_the_amnesic_rule():
    v = ValueSystem(gamma=0.5, queue=3)
    for proto in (1, 2, 3):
        v.observe(proto)
    v.reward(1.0)
    assert [v.value(p) for p in (3, 2, 1)] == pytest.approx([1.0, 0.5, 0.25])
    v.reward(-1.0)  # second update, n = 2, mu(2) = 0: the plain mean of the two targets
    assert v.value(3) == pytest.approx((1.0 - 1.0) / 2)
    assert v.value(2) == pytest.approx((0.5 + 0.5 * 0.0) / 2)
    back = ValueSystem.from_meta(v.to_meta())
    assert back.q == v.q and back.rewards == 2
    with pytest.raises(ValueError, match="finite"):
        v.reward(float("inf"))
    with pytest.raises(ValueError, match="gamma"):
        ValueSystem(gamma=1.0)


def test_replace_outputs_makes_an_imposed_action_override_the_stored_one():
    x = np.zeros(3)
    spread = np.array([[1.0, 0, 0], [-1.0, 0, 0], [0, 1.0, 0], [0, -1.0, 0]])
    for replace, expected in [(True, 9.0), (False, 5.0)]:
        m = IHDRRegressor(vq_radius=0.2, replace_outputs=replace, relevance=False)  # as taught
        m.partial_fit(spread, np.zeros(4))
        m.learn_one(x, 1.0).learn_one(x + 1e-4, 9.0)
        assert m.retrieve(x, 1)[0].y[0] == pytest.approx(expected)


def test_recording_and_replay_give_the_same_tree(session, tmp_path):
    session.set_teacher(True)
    for i in range(250):
        if i == 120:
            session.impose_point(1.5, -0.4)
        if i == 200:
            session.reward(-1.0)
        session.cycle()
    session.close()
    events = list(recording.read(session.recording))
    samples = [e for e in events if e.topic == recording.SAMPLE]
    assert len(samples) == session.brain.samples
    assert {e.data["source"] for e in samples} == {"person", "teacher"}
    assert recording.info(session.recording)["world"] == "msu-floor2"
    again = recording.replay(session.recording)
    assert again.tree.to_record()[1] == session.brain.tree.to_record()[1]
    assert again.values.rewards == 1
    # A recording cut short by a crash still replays what it holds.
    data = session.recording.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    partial = recording.replay(cut)
    assert 0 < partial.samples < session.brain.samples


def test_a_recording_holds_foxglove_laser_scans_and_poses(tmp_path):
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    rec = recording.Recorder(tmp_path / "r.mcap", angles=(-1.5, 1.5))
    ranges = np.array([1.0, 0.1 + 0.2, 30.0])  # 0.30000000000000004: kept exactly
    rec.sample(2.5, ranges, (0.3, 0.0), 0.1, (0.2, 0.1), "person", pose=(1.0, 2.0, np.pi / 2))
    rec.close()
    with open(tmp_path / "r.mcap", "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        by_topic = {c.topic: (s, m) for s, c, _, m in reader.iter_decoded_messages(
            topics=[recording.SCAN, recording.TF])}  # fmt: skip
    schema, scan = by_topic[recording.SCAN]
    assert schema.name == "foxglove.LaserScan" and schema.encoding == "protobuf"
    assert list(scan.ranges) == ranges.tolist() and scan.frame_id == "base_link"
    assert (scan.start_angle, scan.end_angle) == (-1.5, 1.5)
    assert (scan.timestamp.seconds, scan.timestamp.nanos) == (2, 500_000_000)
    schema, tf = by_topic[recording.TF]
    assert schema.name == "foxglove.FrameTransform"
    assert (tf.translation.x, tf.translation.y) == (1.0, 2.0)
    assert (tf.rotation.z, tf.rotation.w) == pytest.approx((2**-0.5, 2**-0.5))
    (event,) = recording.read(tmp_path / "r.mcap")
    assert event.data["ranges"] == ranges.tolist() and event.data["action"] == [0.2, 0.1]


def test_a_recording_of_format_1_still_replays(tmp_path):
    """Format 1 kept the scan inside the JSON; such files must still teach a brain."""
    import json

    from mcap.writer import Writer

    path = tmp_path / "old.mcap"
    scan = np.full(361, 4.0)
    scan[170:190] = 1.0
    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        w.add_metadata("dav", {"world": "msu-floor2", "loop": "0"})
        sid = w.register_schema(recording.SAMPLE, "jsonschema", b"{}")
        ch = w.register_channel(recording.SAMPLE, "json", sid)
        for k in range(5):
            d = {"t": 0.1 * k, "ranges": scan.tolist(), "velocity": [0.2, 0.0],
                 "heading": 0.0, "action": [0.1 * k, 0.0], "source": "teacher"}  # fmt: skip
            w.add_message(ch, k, json.dumps(d).encode(), k)
        w.finish()
    brain = recording.replay(path)
    assert brain.samples == 5


def test_sessions_never_overwrite_each_others_recordings(session, tmp_path):
    other = Session("msu-floor2", folder=tmp_path)
    try:
        assert other.recording != session.recording and other.recording.exists()
    finally:
        other.recorder.close()


def test_a_saved_brain_comes_back_with_its_teaching_state(session, tmp_path):
    for i in range(200):
        session.cycle()
        if i == 150:
            session.reward(1.0)
    path = session.save(tmp_path / "b.dav")
    back = Brain.load(path)
    assert back.samples == session.brain.samples
    assert back.values.q == session.brain.values.q
    assert back.context.weights == session.brain.context.weights == {"r": 1, "v": 0.2, "theta": 0}
    assert back.tree.replace_outputs
    x = session.last.primed[0].x
    assert back.act(x) == pytest.approx(session.brain.act(x))
