"""The Rust boundary: bad input to the private extension is a ValueError, never a panic; the
IHDR parameters are said once (in Rust) and passed by name; files of another layout are
refused by their version."""

import numpy as np
import pytest

from dav import _core, persist
from dav.learn import CCIPCA, IHDRRegressor

F = np.float64
SCHEDULE = (20.0, 500.0, 2.0, 2000.0)


def grid(rows, cols):
    return np.zeros((rows, cols), dtype=F), np.zeros((rows, cols), dtype=bool)


BAD_CALLS = {
    "stats of zero dimensions": lambda: _core.AmnesicStats(0, *SCHEDULE),
    "stats rows of the wrong length": lambda: _core.AmnesicStats(3, *SCHEDULE).update_many(
        np.zeros((2, 2), dtype=F)
    ),
    "ccipca k > dim": lambda: _core.CcipcaCore(2, 3, *SCHEDULE),
    "ccipca k = 0": lambda: _core.CcipcaCore(2, 0, *SCHEDULE),
    "ccipca x of the wrong length": lambda: _core.CcipcaCore(3, 1, *SCHEDULE).update_one(
        np.zeros(5, dtype=F)
    ),
    "ccipca rows of the wrong length": lambda: _core.CcipcaCore(3, 1, *SCHEDULE).update_many(
        np.zeros((2, 2), dtype=F)
    ),
    "ccipca garbage bytes": lambda: _core.CcipcaCore.from_bytes(b"\x05\x01garbage"),
    "ihdr zero inputs": lambda: _core.IhdrCore(0, 1),
    "ihdr unknown parameter": lambda: _core.IhdrCore(2, 1, {"depth": 3}),
    "ihdr parameter of the wrong type": lambda: _core.IhdrCore(2, 1, {"q": "four"}),
    "ihdr negative size": lambda: _core.IhdrCore(2, 1, {"n_f": -1}),
    "ihdr x of the wrong length": lambda: _core.IhdrCore(2, 1).add_pattern(
        np.zeros(3, dtype=F), np.zeros(1, dtype=F)
    ),
    "ihdr query of the wrong length": lambda: _core.IhdrCore(2, 1).predict_one(
        np.zeros(5, dtype=F)
    ),
    "ihdr rows of the wrong length": lambda: _core.IhdrCore(2, 1).predict_many(
        np.zeros((2, 3), dtype=F)
    ),
    "ihdr truncated bytes": lambda: _core.IhdrCore.from_bytes(_core.IhdrCore(2, 1).to_bytes()[:-3]),
    "segments of the wrong width": lambda: _core.SegmentIndexCore(np.zeros((2, 3), dtype=F), 1.0),
    "scan noise of the wrong length": lambda: _core.SegmentIndexCore(
        np.array([[0.0, 0.0, 1.0, 0.0]]), 1.0
    ).scan((0.5, 0.5, 0.0), np.zeros(3), 5.0, np.zeros((0, 3)), np.zeros(2)),
    "crowd of paths and speeds that differ in number": lambda: _core.CrowdCore(
        np.zeros((4, 2)), np.zeros((2, 2)), np.ones(2), [True, True], np.ones(1), *[np.ones(2)] * 2
    ),
    "crowd of a non-finite speed": lambda: _core.CrowdCore(
        np.zeros((2, 2)),
        np.zeros((1, 2)),
        np.ones(1),
        [True],
        np.full(1, np.nan),
        *[np.ones(1)] * 2,
    ),
    "base blocked by people of 2 columns": lambda: _core.KinematicBaseCore(
        (0.35, 0.35), (1.0, 1.0, 6.0), (0.09, 0.22, 0.05)
    ).blocked(_core.SegmentIndexCore(np.zeros((0, 4)), 1.0), np.zeros((1, 2)), (0.0, 0.0, 0.0)),
    "planner cell outside the grid": lambda: _core.GridPlannerCore(*grid(3, 3), 1.0, 0.0).plan(
        5, 0
    ),
    "planner shapes that differ": lambda: _core.GridPlannerCore(
        np.zeros((3, 3), dtype=F), np.zeros((2, 3), dtype=bool), 1.0, 0.0
    ),
}


@pytest.mark.parametrize("call", BAD_CALLS.values(), ids=BAD_CALLS.keys())
def test_bad_input_to_the_extension_is_a_value_error_not_a_panic(call):
    with pytest.raises(ValueError):  # a Rust panic would be a pyo3 PanicException instead
        call()


def test_ihdr_parameters_are_named_and_validated_once_in_rust():
    with pytest.raises(ValueError, match='unknown IHDR parameter "depth"'):
        _core.IhdrCore(2, 1, {"depth": 3})
    with pytest.raises(ValueError, match="^q: "):
        _core.IhdrCore(2, 1, {"q": "four"})
    with pytest.raises(ValueError, match="n_f must be at least q = 8"):
        IHDRRegressor(q=8, n_f=4).fit(np.zeros((3, 2)), np.zeros(3))
    # every parameter the estimator exposes is one the core knows, under the same name
    names = set(IHDRRegressor().get_params()) - {"amnesic"}
    assert names == set(_core.IhdrCore.default_params()) - {"amnesic"}


def test_constructors_are_keyword_only():
    with pytest.raises(TypeError):
        IHDRRegressor(4)
    with pytest.raises(TypeError):
        CCIPCA(3)


def test_one_verb_pair_learns_and_predicts_one_sample():
    model = IHDRRegressor(n_f=8)
    rng = np.random.default_rng(0)
    for x in rng.uniform(-1, 1, (200, 2)):
        model.learn_one(x, [x[0] + 2 * x[1]])
    assert model.predict_one([0.5, 0.25]) == pytest.approx([1.0], abs=0.1)
    pca = CCIPCA(n_components=1)
    for t in rng.normal(size=500):
        pca.learn_one([t, 2 * t])
    assert abs(pca.components_[0] @ np.array([1, 2]) / np.sqrt(5)) == pytest.approx(1, abs=1e-3)


def test_a_file_of_another_payload_layout_is_refused_naming_both_versions(tmp_path):
    model = IHDRRegressor().fit(np.zeros((3, 2)), np.zeros(3))
    meta, payload = model.to_record()
    assert meta["payload_version"] == _core.IHDR_FORMAT_VERSION
    meta["payload_version"] = 99
    path = tmp_path / "future.dav"
    persist.save(path, "IHDRRegressor", meta, payload)
    want = rf"future.dav: .*version 99.*reads version {_core.IHDR_FORMAT_VERSION}"
    with pytest.raises(persist.BrainFileError, match=want):
        IHDRRegressor.load(path)
