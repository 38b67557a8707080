"""CCIPCA against numpy's eigendecomposition of the true covariance."""

import pickle

import numpy as np
import pytest

from dav.learn import CCIPCA


def spectrum_stream(rng, n, d, k=20, noise_var=0.1):
    """x = mu + Q diag(sqrt(lambda)) z + noise, lambda_i = 100 * 0.8^i; returns true cov too."""
    Q, _ = np.linalg.qr(rng.normal(size=(d, k)))
    lam = 100 * 0.8 ** np.arange(k)
    mu = rng.normal(0, 5.0, size=d)
    X = mu + (rng.normal(size=(n, k)) * np.sqrt(lam)) @ Q.T
    X += rng.normal(0, np.sqrt(noise_var), size=(n, d))
    cov = (Q * lam) @ Q.T + noise_var * np.eye(d)
    return X, cov, mu


@pytest.fixture(scope="module")
def fitted():
    rng = np.random.default_rng(42)
    X, cov, mu = spectrum_stream(rng, 10_000, 500)
    return CCIPCA(n_components=5).fit(X), cov, mu


def test_top_eigenvectors_converge_to_those_of_the_true_covariance(fitted):
    pca, cov, _ = fitted
    evals, evecs = np.linalg.eigh(cov)
    top = evecs[:, ::-1][:, :5]
    cos = np.abs(np.sum(pca.components_ * top.T, axis=1))
    assert cos.min() >= 0.95, cos


def test_eigenvalue_estimates_converge(fitted):
    pca, cov, _ = fitted
    evals = np.linalg.eigvalsh(cov)[::-1][:5]
    np.testing.assert_allclose(pca.explained_variance_, evals, rtol=0.1)


def test_the_mean_is_estimated_on_line(fitted):
    pca, _, mu = fitted
    # the amnesic mean of 10k samples: within a few standard errors of the true mean
    assert np.abs(pca.mean_ - mu).max() < 0.5


def test_components_are_orthonormal_and_transform_projects(fitted):
    pca, _, mu = fitted
    C = pca.components_
    np.testing.assert_allclose(C @ C.T, np.eye(5), atol=0.05)
    X = mu + 3.0 * C[0]
    Z = pca.transform(X[None, :])
    np.testing.assert_allclose(Z[0, 0], 3.0 + C[0] @ (mu - pca.mean_), atol=1e-9)
    np.testing.assert_allclose(pca.inverse_transform(Z), (Z @ C + pca.mean_))


def test_single_sample_path_equals_the_batch_path():
    rng = np.random.default_rng(1)
    X = rng.normal(size=(300, 8)) * np.arange(1, 9)
    batch = CCIPCA(n_components=3).partial_fit(X)
    single = CCIPCA(n_components=3)
    for x in X:
        single.learn_one(x)
    np.testing.assert_array_equal(single.components_, batch.components_)
    np.testing.assert_array_equal(single.mean_, batch.mean_)


def test_pickle_round_trip_continues_identically():
    rng = np.random.default_rng(2)
    X = rng.normal(size=(400, 6))
    a = CCIPCA(n_components=2).partial_fit(X[:200])
    b = pickle.loads(pickle.dumps(a))
    a.partial_fit(X[200:])
    b.partial_fit(X[200:])
    np.testing.assert_array_equal(a.components_, b.components_)


def test_bad_input_is_refused_and_leaves_the_estimates_unchanged():
    pca = CCIPCA(n_components=2).fit(np.random.default_rng(0).normal(size=(50, 4)))
    before = pca.components_.copy()
    with pytest.raises(ValueError, match="NaN"):
        pca.partial_fit(np.full((3, 4), np.nan))
    with pytest.raises(ValueError, match="4 values"):
        pca.learn_one([1.0, 2.0])
    with pytest.raises(ValueError, match="expecting 4 features"):
        pca.transform(np.zeros((1, 3)))
    with pytest.raises(ValueError, match="n_components"):
        CCIPCA(n_components=9).fit(np.zeros((5, 4)))
    np.testing.assert_array_equal(pca.components_, before)
    assert pca.n_samples_seen_ == 50
