"""CCIPCA: candid covariance-free incremental PCA (thesis 3.5.2, Fig. 3.11, eq. 3.9)."""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, ClassNamePrefixFeaturesOutMixin, TransformerMixin
from sklearn.utils.validation import check_is_fitted, validate_data

from dav import _core
from dav.learn._checks import as_vector
from dav.learn._pickling import PicklesCore
from dav.learn.amnesic import Amnesic

DEFAULT_AMNESIC = Amnesic(b=4.0)


class CCIPCA(PicklesCore, ClassNamePrefixFeaturesOutMixin, TransformerMixin, BaseEstimator):
    """Incremental principal components of a stream, without a covariance matrix.

    Each sample updates an amnesic mean (eq. 3.11) and then, on its deviation from that mean,
    the k eigenvector estimates v_i of Fig. 3.11: v_i(n) tends to lambda_i e_i, so the unit
    vectors are the components and the norms the variances. The thesis assumes zero-mean
    data; here the stream is centred on line, so the first sample only sets the mean.

    Parameters
    ----------
    n_components : int
        k, the number of leading components estimated.
    amnesic : Amnesic or None
        The amnesic schedule of eq. 3.13 for both the mean and the eigenvectors (eq. 3.9 with
        l = mu(n)). None takes ``Amnesic(b=4.0)``: the thesis gives l "typically from 2 to 4",
        and the upper end converged faster (``docs/benchmarks.md``).

    Attributes
    ----------
    components_ : ndarray of shape (n_components, n_features)
        Unit eigenvector estimates, by decreasing variance.
    explained_variance_ : ndarray of shape (n_components,)
        Their eigenvalue estimates |v_i|.
    mean_ : ndarray of shape (n_features,)
        The amnesic mean.
    n_samples_seen_ : int

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(5000, 3)) * [3.0, 1.0, 0.1] + 10.0
    >>> pca = CCIPCA(n_components=2).fit(X)
    >>> np.abs(pca.components_[0]).round(2).tolist()
    [1.0, 0.0, 0.0]
    >>> pca.transform(X).shape
    (5000, 2)

    References
    ----------
    Weng, Zhang & Hwang, "Candid covariance-free incremental principal component analysis",
    IEEE PAMI 25(8), 2003; thesis Fig. 3.11.
    """

    _core_class = _core.CcipcaCore

    def __init__(self, *, n_components: int = 10, amnesic: Amnesic | None = None) -> None:
        self.n_components = n_components
        self.amnesic = amnesic

    def _reset(self, n_features: int) -> None:
        k = self.n_components
        if not isinstance(k, int | np.integer) or not 1 <= k <= n_features:
            raise ValueError(
                f"n_components must be an integer in [1, n_features={n_features}], got {k!r}"
            )
        sched = self.amnesic if self.amnesic is not None else DEFAULT_AMNESIC
        if not isinstance(sched, Amnesic):
            raise ValueError(f"amnesic must be an Amnesic or None, got {sched!r}")
        self._core = _core.CcipcaCore(n_features, int(k), *sched.as_tuple())

    def fit(self, X, y=None):
        """Forgets everything and learns the rows of X in order."""
        X = validate_data(self, X, reset=True, dtype=np.float64, order="C")
        self._reset(X.shape[1])
        self._core.update_many(X)
        return self

    def partial_fit(self, X, y=None):
        """Learns the rows of X in order, continuing from the current estimates."""
        first = not hasattr(self, "_core")
        X = validate_data(self, X, reset=first, dtype=np.float64, order="C")
        if first:
            self._reset(X.shape[1])
        self._core.update_many(X)
        return self

    def learn_one(self, x) -> CCIPCA:
        """Learns one sample with little overhead (the single-sample path)."""
        if not hasattr(self, "_core"):
            v = np.asarray(x, dtype=np.float64).ravel()
            self.partial_fit(v[None, :])
            return self
        v = as_vector(x, self.n_features_in_, "x")
        if not np.isfinite(v).all():
            raise ValueError("x contains NaN or infinity")
        self._core.update_one(v)
        return self

    def _sorted(self) -> tuple[np.ndarray, np.ndarray]:
        check_is_fitted(self)
        v = self._core.vectors
        norms = np.linalg.norm(v, axis=1)
        order = np.argsort(-norms, kind="stable")
        safe = np.where(norms > 0, norms, 1.0)
        return (v / safe[:, None])[order], norms[order]

    @property
    def components_(self) -> np.ndarray:
        return self._sorted()[0]

    @property
    def explained_variance_(self) -> np.ndarray:
        return self._sorted()[1]

    @property
    def mean_(self) -> np.ndarray:
        check_is_fitted(self)
        return self._core.mean

    @property
    def n_samples_seen_(self) -> int:
        check_is_fitted(self)
        return self._core.n

    @property
    def _n_features_out(self) -> int:
        return self.n_components

    def transform(self, X) -> np.ndarray:
        """Projections (X - mean_) @ components_.T."""
        check_is_fitted(self)
        X = validate_data(self, X, reset=False, dtype=np.float64)
        return (X - self.mean_) @ self.components_.T

    def inverse_transform(self, Z) -> np.ndarray:
        check_is_fitted(self)
        Z = np.asarray(Z, dtype=np.float64)
        return Z @ self.components_ + self.mean_
