"""IHDRRegressor: accuracy on known functions, invariants, persistence and bad input."""

import pickle

import numpy as np
import pytest
from sklearn.exceptions import NotFittedError
from sklearn.utils.estimator_checks import parametrize_with_checks

from dav.datasets import cross_grid, make_cross, nmse
from dav.learn import CCIPCA, IHDRRegressor
from dav.persist import BrainFileError


@parametrize_with_checks([IHDRRegressor(), CCIPCA(n_components=1)])
def test_scikit_learn_conformance(estimator, check):
    check(estimator)


@pytest.fixture(scope="module")
def cross_model():
    rng = np.random.default_rng(7)
    X, y = make_cross(8000, 2, rng=rng)
    return IHDRRegressor().fit(X, y), rng


def test_learns_the_2d_cross_function(cross_model):
    model, rng = cross_model
    Xg, yg = cross_grid(2, rng=rng)
    assert nmse(yg, model.predict(Xg)) < 0.03
    stats = model.tree_stats()
    assert stats["depth"] >= 2 and stats["leaves"] >= 8


def test_tree_stats_are_consistent(cross_model):
    model, _ = cross_model
    s = model.tree_stats()
    assert s["samples"] == 8000
    assert s["leaves"] < s["nodes"]
    assert 0 < s["prototypes"] <= s["samples"]
    assert s["bytes"] > s["prototypes"] * (2 + 1) * 8


def test_local_regression_is_exact_on_an_affine_function_and_nearest_neighbour_is_not():
    rng = np.random.default_rng(0)
    X = rng.uniform(-1, 1, size=(3000, 2))
    y = 0.5 + 2.0 * X[:, 0] - X[:, 1]
    Xt = rng.uniform(-0.9, 0.9, size=(200, 2))
    yt = 0.5 + 2.0 * Xt[:, 0] - Xt[:, 1]
    lwr = IHDRRegressor(ridge=0.0).fit(X, y)
    nn = IHDRRegressor(leaf_model="nn").fit(X, y)
    assert np.abs(lwr.predict(Xt) - yt).max() < 1e-8
    assert np.abs(nn.predict(Xt) - yt).max() > 1e-3


def test_vector_quantisation_bounds_memory_on_a_stationary_stream():
    rng = np.random.default_rng(1)
    points = rng.uniform(-1, 1, size=(50, 3))
    idx = rng.integers(0, 50, size=20000)
    model = IHDRRegressor(n_f=16).fit(points[idx], points[idx].sum(axis=1))
    s = model.tree_stats()
    assert s["samples"] == 20000
    assert s["prototypes"] == 50


def test_vector_quantisation_off_stores_every_sample():
    rng = np.random.default_rng(1)
    X = rng.uniform(-1, 1, size=(500, 2))
    model = IHDRRegressor(vq_radius=0.0).fit(X, X[:, 0])
    assert model.tree_stats()["prototypes"] == 500


def test_predict_then_learn_equals_the_single_sample_loop():
    rng = np.random.default_rng(2)
    X, y = make_cross(1500, 2, rng=rng)
    batch = IHDRRegressor(n_f=32).predict_then_learn(X, y)
    single = IHDRRegressor(n_f=32)
    got = []
    for i, (x, t) in enumerate(zip(X, y, strict=True)):
        got.append(single.predict_one(x)[0] if i else 0.0)
        single.learn_one(x, t)
    np.testing.assert_array_equal(batch, np.array(got))


def test_multi_output_regression():
    rng = np.random.default_rng(3)
    X = rng.uniform(-1, 1, size=(6000, 2))
    Y = np.column_stack([np.sin(2 * X[:, 0]), X[:, 0] * X[:, 1]])
    model = IHDRRegressor().fit(X, Y)
    Xt = rng.uniform(-0.9, 0.9, size=(300, 2))
    Yt = np.column_stack([np.sin(2 * Xt[:, 0]), Xt[:, 0] * Xt[:, 1]])
    P = model.predict(Xt)
    assert P.shape == (300, 2)
    assert np.abs(P - Yt).max() < 0.05


def test_retrieve_returns_the_nearest_prototypes_in_order():
    rng = np.random.default_rng(4)
    X = rng.uniform(-1, 1, size=(40, 3))
    model = IHDRRegressor(vq_radius=0.0).fit(X, X[:, 0])  # 40 < n_f: all in the root leaf
    q = np.array([0.1, -0.2, 0.3])
    primed = model.retrieve(q, k=5)
    want = np.sort(np.linalg.norm(X - q, axis=1))[:5]
    np.testing.assert_allclose([p.distance for p in primed], want, rtol=1e-12)
    for p in primed:
        np.testing.assert_allclose(np.linalg.norm(p.x - q), p.distance, rtol=1e-12)
        assert p.y[0] == p.x[0] and p.count == 1


def _bytes(model):
    return pickle.dumps(model)


GOOD_X = [[0.0, 0.0], [0.5, 0.1], [0.2, -0.3], [0.9, 0.9]]


@pytest.mark.parametrize(
    ("X", "y", "match"),
    [
        (GOOD_X[:2] + [[0.1, np.nan]] + GOOD_X[3:], [0.5] * 4, "NaN"),
        (GOOD_X, [0.5, 0.5, np.inf, 0.5], "infinity"),
        ([row + [0.0] for row in GOOD_X], [0.5] * 4, "expecting 2 features"),
        (GOOD_X, [[0.5, 1.0]] * 4, "2 outputs"),
    ],
)
def test_bad_batches_raise_and_leave_the_tree_exactly_as_it_was(cross_model, X, y, match):
    model = pickle.loads(pickle.dumps(cross_model[0]))
    before = _bytes(model)
    with pytest.raises(ValueError, match=match):
        model.partial_fit(X, y)
    assert _bytes(model) == before


def test_bad_single_samples_raise_and_leave_the_tree_unchanged(cross_model):
    model, _ = cross_model
    model = pickle.loads(pickle.dumps(model))
    before = _bytes(model)
    with pytest.raises(ValueError, match="not a finite number: x\\[1\\]"):
        model.learn_one([0.0, np.nan], 1.0)
    with pytest.raises(ValueError, match="vector of 2 values"):
        model.learn_one([0.0, 1.0, 2.0], 1.0)
    with pytest.raises(ValueError, match="y must be a vector of 1 values"):
        model.learn_one([0.0, 1.0], [1.0, 2.0])
    with pytest.raises(ValueError, match="not a finite number"):
        model.predict_one([np.inf, 0.0])
    assert _bytes(model) == before


@pytest.mark.parametrize(
    ("params", "match"),
    [
        (dict(q=1), "q must be at least 2"),
        (dict(n_f=2), "n_f must be at least q"),
        (dict(w_x=0.0), "w_x must lie in"),
        (dict(leaf_model="tree"), "leaf_model must be"),
        (dict(h_t=-1.0), "h_t must be"),
        (dict(n_q=1.5), "n_q must be a positive integer"),
    ],
)
def test_bad_parameters_are_named(params, match):
    with pytest.raises(ValueError, match=match):
        IHDRRegressor(**params).fit(np.zeros((3, 2)), np.zeros(3))


def test_predicting_before_fitting_is_an_error():
    with pytest.raises(NotFittedError):
        IHDRRegressor().predict_one([0.0, 0.0])


def test_save_and_load_round_trip_and_continue_identically(tmp_path, cross_model):
    model, rng = cross_model
    model = pickle.loads(pickle.dumps(model))
    path = tmp_path / "brain.dav"
    model.save(path)
    loaded = IHDRRegressor.load(path)
    assert loaded.get_params() == model.get_params()
    Xg, _ = cross_grid(2, rng=rng)
    np.testing.assert_array_equal(loaded.predict(Xg), model.predict(Xg))
    X, y = make_cross(600, 2, rng=np.random.default_rng(9))
    model.partial_fit(X, y)
    loaded.partial_fit(X, y)
    np.testing.assert_array_equal(loaded.predict(Xg), model.predict(Xg))
    assert loaded.tree_stats() == model.tree_stats()


def test_damaged_or_foreign_files_give_clear_errors(tmp_path, cross_model):
    model, _ = cross_model
    path = tmp_path / "brain.dav"
    model.save(path)
    data = path.read_bytes()
    (tmp_path / "short").write_bytes(data[: len(data) // 2])
    with pytest.raises(BrainFileError, match="truncated"):
        IHDRRegressor.load(tmp_path / "short")
    flipped = bytearray(data)
    flipped[len(data) // 2] ^= 0xFF
    (tmp_path / "flipped").write_bytes(bytes(flipped))
    with pytest.raises(BrainFileError, match="corrupt"):
        IHDRRegressor.load(tmp_path / "flipped")
    (tmp_path / "foreign").write_bytes(b"\x89PNG\r\n\x1a\n" + data[8:])
    with pytest.raises(BrainFileError, match="not a Dav file"):
        IHDRRegressor.load(tmp_path / "foreign")
    with pytest.raises(BrainFileError, match="no such file"):
        IHDRRegressor.load(tmp_path / "missing")
