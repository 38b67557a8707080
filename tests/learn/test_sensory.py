"""The sensory mapping (thesis 3.5.1, Fig. 3.10) and attention selection (3.3.2)."""

import numpy as np
import pytest
from sklearn.decomposition import PCA

from dav.learn.sensory import Area, AttentionSelector, DelayLine, SensoryMapping, masked


def test_an_attention_square_keeps_its_elements_and_blanks_the_rest():
    sel = AttentionSelector(4, [[0, 1], [2, 3]])
    x = np.array([1.0, 2.0, 3.0, 4.0])
    assert sel(x, 0).tolist() == [1.0, 2.0, 0.0, 0.0]
    assert sel(x, 1, fill=9.0).tolist() == [9.0, 9.0, 3.0, 4.0]
    assert masked(x, [1, 0, 0, 1], fill=[5, 6, 7, 8]).tolist() == [1.0, 6.0, 7.0, 4.0]
    with pytest.raises(ValueError, match="not one of 0..1"):
        sel(x, 2)
    with pytest.raises(ValueError, match="outside 0..3"):
        AttentionSelector(4, [[4]])


def test_the_delay_line_shifts_each_frame_one_line_on():
    line = DelayLine(2, 3)
    line.shift([1, 1])
    out = line.shift([2, 2])
    assert out.tolist() == [[2, 2], [1, 1], [0, 0]]  # newest first, zeros not yet filled
    assert line.shift([3, 3]).tolist() == [[3, 3], [2, 2], [1, 1]]
    assert line.shift([4, 4])[-1].tolist() == [2, 2]  # the oldest fell out


def test_a_fields_filters_are_the_principal_components_of_what_it_sees():
    rng = np.random.default_rng(1)
    direction = np.array([3.0, 1.0, -2.0, 0.5]) / np.linalg.norm([3.0, 1.0, -2.0, 0.5])
    X = rng.normal(size=(6000, 1)) * 2.0 * np.tile(direction, 2) + 0.2 * rng.normal(size=(6000, 8))
    shm = SensoryMapping(8, [Area(size=4, stride=4, components=1)])
    for x in X:
        shm.learn_one(x)
    for j, lo in enumerate((0, 4)):
        ours = shm.filters[0][j].components_[0]
        ref = PCA(1).fit(X[:, lo : lo + 4]).components_[0]
        assert abs(ours @ ref) > 0.99


def test_higher_areas_see_larger_receptive_fields_and_spans_see_the_past():
    shm = SensoryMapping(12, [Area(4, 2, span=2, components=2), Area(3, 1, components=1)])
    assert len(shm.fields[0]) == 5 and len(shm.fields[1]) == 3
    assert shm.receptive_field(0, 1).tolist() == [2, 3, 4, 5]
    assert shm.receptive_field(1, 0).tolist() == list(range(0, 8))  # fields 0, 1, 2 below
    assert shm.n_outputs == 5 * 2 + 3 * 1
    shm.learn_one(np.arange(12.0))
    shm.learn_one(np.arange(12.0) + 100)
    line = shm.lines[0].line
    seen = shm._inputs(0, line, 1)  # field 1 over two frames: the newest, then the one before
    assert seen.tolist() == [102, 103, 104, 105, 2, 3, 4, 5]


def test_attending_fields_keeps_only_their_responses():
    rng = np.random.default_rng(2)
    shm = SensoryMapping(8, [Area(4, 4, components=2)])
    for _ in range(50):
        out = shm.learn_one(rng.normal(size=8))
    m = shm.field_mask(0, [1])
    assert m.tolist() == [0, 0, 1, 1]
    np.testing.assert_array_equal(masked(out, m)[2:], out[2:])
    with pytest.raises(ValueError, match="fields 0..1, not 2"):
        shm.field_mask(0, [2])
    with pytest.raises(ValueError, match="8 finite values"):
        shm.learn_one(np.ones(7))
