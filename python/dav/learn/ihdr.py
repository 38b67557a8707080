"""IHDR: incremental hierarchical discriminant regression (thesis 3.5.3, appendix A)."""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.utils.validation import check_is_fitted, validate_data

from dav import __version__, _core, persist
from dav.learn._checks import as_vector
from dav.learn._pickling import PicklesCore
from dav.learn.amnesic import Amnesic

_KIND = "IHDRRegressor"
# The defaults are the Rust core's (``IhdrParams::default``), said once there.
_DEFAULTS = _core.IhdrCore.default_params()


@dataclass(frozen=True)
class PrimedContext:
    """A stored prototype that matches a query (a primed context of eq. 3.2)."""

    x: np.ndarray
    y: np.ndarray
    distance: float
    count: int
    id: int  # stable identity of the prototype (the value system's key)


class IHDRRegressor(PicklesCore, RegressorMixin, BaseEstimator):
    """An on-line regressor that grows a tree of discriminant subspaces (appendix A).

    Every sample is learned in O(log n) by Procedure 1 (AddPattern): it descends the tree by
    the discriminant functions of eq. 3.10, updates the nearest cluster of its leaf in the
    augmented space X x Y (eq. A.1, A.3) and is stored as a prototype, or merged into a near
    one (incremental vector quantisation, thesis 4.3.1). A leaf holding more than ``n_f``
    prototypes spawns up to ``q`` children split by the most discriminating subspace of its
    clusters (A.4) and the distance matrices of step 7. Prediction (Procedure 2) descends the
    same way and fits a locally weighted linear model in the parent's subspace (A.6). The Rust
    module ``dav-core`` (``crates/dav-core/src/ihdr``) documents every deviation from the
    appendix.

    Parameters
    ----------
    q : int
        Clusters per node and children per split; subspaces have up to q - 1 dimensions.
    n_f : int
        Prototypes a leaf holds before it spawns.
    w_x : float
        Weight of the input part of the clustering distance (A.1); w_y = 1 - w_x.
    n_s : float
        Sample size from which a cluster's own covariance is trusted (step 7).
    rho2 : float or None
        Prior isotropic variance of step 7; None uses the node's mean prototype variance.
    new_cluster_distance : float
        A sample farther than this (A.1 units) from every cluster of a leaf with fewer than q
        clusters founds a new cluster.
    vq_radius : float
        Merge radius of incremental vector quantisation, in units of the input spread sigma_x.
    replace_outputs : bool
        A merged sample's output replaces the prototype's instead of being averaged into it
        (thesis 4.3.1: an imposed action overrides the one stored for a similar context).
    relevance : bool
        Find the inputs that matter from the stream: each node's subspace takes the axes of the
        inputs whose spread differs between output slices of its prototypes and its parent's,
        and drops centre differences in the others (issue 17; ``docs/ihdr.md``). False keeps
        appendix A's subspaces of centre differences, as the chapter-5 navigator was tuned on.
    denoise : float
        Shrinkage of noisy coordinates of the cluster-centre differences before step 6; 0
        follows appendix A literally.
    leaf_model : {"lwr", "nn"}
        Locally weighted regression (A.6) or the nearest prototype (A.5).
    n_q : int
        Below this many prototypes a leaf answers by nearest neighbour.
    lwr_neighbours : int
        The local regression uses this many nearest prototypes of the leaf and its siblings.
    h_t : float
        Kernel width relative to the mean distance of those prototypes, K(d) = exp(-d / h).
    ridge : float
        Scale-free ridge on the local slopes.
    amnesic : Amnesic or None
        The amnesic schedule of every running mean (eq. A.2); None takes ``Amnesic()``.

    Attributes
    ----------
    n_features_in_ : int
    n_outputs_ : int

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> X = rng.uniform(-1, 1, size=(5000, 2))
    >>> y = np.sin(3 * X[:, 0]) + X[:, 1] ** 2
    >>> model = IHDRRegressor().fit(X, y)
    >>> bool(model.score(X[:500], y[:500]) > 0.99)
    True
    >>> model.learn_one([0.1, 0.2], 0.33).predict_one([0.1, 0.2]).shape
    (1,)
    """

    _core_class = _core.IhdrCore

    def __init__(
        self,
        *,
        q: int = _DEFAULTS["q"],
        n_f: int = _DEFAULTS["n_f"],
        w_x: float = _DEFAULTS["w_x"],
        n_s: float = _DEFAULTS["n_s"],
        rho2: float | None = _DEFAULTS["rho2"],
        new_cluster_distance: float = _DEFAULTS["new_cluster_distance"],
        vq_radius: float = _DEFAULTS["vq_radius"],
        replace_outputs: bool = _DEFAULTS["replace_outputs"],
        relevance: bool = _DEFAULTS["relevance"],
        denoise: float = _DEFAULTS["denoise"],
        leaf_model: str = _DEFAULTS["leaf_model"],
        n_q: int = _DEFAULTS["n_q"],
        lwr_neighbours: int = _DEFAULTS["lwr_neighbours"],
        h_t: float = _DEFAULTS["h_t"],
        ridge: float = _DEFAULTS["ridge"],
        amnesic: Amnesic | None = None,
    ) -> None:
        self.q = q
        self.n_f = n_f
        self.w_x = w_x
        self.n_s = n_s
        self.rho2 = rho2
        self.new_cluster_distance = new_cluster_distance
        self.vq_radius = vq_radius
        self.replace_outputs = replace_outputs
        self.relevance = relevance
        self.denoise = denoise
        self.leaf_model = leaf_model
        self.n_q = n_q
        self.lwr_neighbours = lwr_neighbours
        self.h_t = h_t
        self.ridge = ridge
        self.amnesic = amnesic

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.target_tags.multi_output = True
        tags.target_tags.single_output = True
        return tags

    # -- building -----------------------------------------------------------------------------

    def _new_core(self, n_features: int, n_outputs: int):
        sched = self.amnesic if self.amnesic is not None else Amnesic()
        if not isinstance(sched, Amnesic):
            raise ValueError(f"amnesic must be an Amnesic or None, got {sched!r}")
        ints = {
            "q": self.q,
            "n_f": self.n_f,
            "n_q": self.n_q,
            "lwr_neighbours": self.lwr_neighbours,
        }
        for name, value in ints.items():
            if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
                raise ValueError(f"{name} must be a positive integer, got {value!r}")
        params = self.get_params() | {"amnesic": sched.as_tuple()}
        return _core.IhdrCore(n_features, n_outputs, params)

    def _targets(self, y) -> np.ndarray:
        Y = np.asarray(y, dtype=np.float64)
        return np.ascontiguousarray(Y.reshape(-1, 1) if Y.ndim == 1 else Y)

    def _prepare(self, X, y, reset: bool) -> tuple[np.ndarray, np.ndarray]:
        X, y = validate_data(
            self,
            X,
            y,
            reset=reset,
            dtype=np.float64,
            order="C",
            multi_output=True,
            y_numeric=True,
        )
        Y = self._targets(y)
        if reset:
            self._y_1d = np.ndim(y) == 1
            self.n_outputs_ = Y.shape[1]
            self._core = self._new_core(X.shape[1], self.n_outputs_)
        elif Y.shape[1] != self.n_outputs_:
            raise ValueError(
                f"y has {Y.shape[1]} outputs, but {type(self).__name__} "
                f"was trained with {self.n_outputs_}"
            )
        return X, Y

    def fit(self, X, y):
        """Forgets everything, then learns the rows of (X, y) in order."""
        X, Y = self._prepare(X, y, reset=True)
        self._core.add_patterns(X, Y)
        return self

    def partial_fit(self, X, y):
        """Learns the rows of (X, y) in order, continuing the current tree.

        The batch is checked as a whole first: a bad value anywhere in it raises ValueError
        and leaves the tree exactly as it was.
        """
        X, Y = self._prepare(X, y, reset=not hasattr(self, "_core"))
        self._core.add_patterns(X, Y)
        return self

    def predict_then_learn(self, X, y) -> np.ndarray:
        """For each row, the prediction made just before that row is learned.

        This is how a developmental robot is scored: it performs while it learns
        (progressive validation, one call into the core for the whole stream).
        """
        X, Y = self._prepare(X, y, reset=not hasattr(self, "_core"))
        return self._shape(self._core.predict_then_learn(X, Y))

    def learn_one(self, x, y) -> IHDRRegressor:
        """Learns one sample (AddPattern) with little overhead."""
        if not hasattr(self, "_core"):
            Y = np.asarray(y, dtype=np.float64)
            return self.partial_fit(np.atleast_2d(x), Y.reshape(1, -1) if Y.ndim else Y.reshape(1))
        self._core.add_pattern(
            as_vector(x, self.n_features_in_, "x"), as_vector(y, self.n_outputs_, "y")
        )
        return self

    # -- using --------------------------------------------------------------------------------

    def _shape(self, P: np.ndarray) -> np.ndarray:
        return P[:, 0] if self._y_1d else P

    def predict(self, X) -> np.ndarray:
        check_is_fitted(self)
        X = validate_data(self, X, reset=False, dtype=np.float64, order="C")
        return self._shape(self._core.predict_many(X))

    def predict_one(self, x) -> np.ndarray:
        """The estimate for one input vector, as a vector of n_outputs_ values."""
        check_is_fitted(self)
        return self._core.predict_one(as_vector(x, self.n_features_in_, "x"))

    def retrieve(self, x, k: int = 5) -> list[PrimedContext]:
        """The k prototypes of x's leaf nearest to x (the primed contexts of eq. 3.2)."""
        check_is_fitted(self)
        if int(k) < 1:
            raise ValueError(f"k must be at least 1, got {k}")
        found = self._core.retrieve(as_vector(x, self.n_features_in_, "x"), int(k))
        return [PrimedContext(*p) for p in found]

    def tree_stats(self) -> dict[str, int]:
        """depth, nodes, leaves, prototypes, samples and bytes of memory of the tree."""
        check_is_fitted(self)
        return self._core.stats()

    # -- persistence --------------------------------------------------------------------------

    def to_record(self) -> tuple[dict, bytes]:
        """(metadata, payload): the model as :mod:`dav.persist` stores it, for embedding in
        other files (a navigator's brain)."""
        check_is_fitted(self)
        return self._meta(), self._core.to_bytes()

    def _meta(self) -> dict:
        params = self.get_params()
        amn = params.pop("amnesic")
        return {
            "dav_version": __version__,
            "payload_version": _core.IHDR_FORMAT_VERSION,
            "params": params,
            "amnesic": None if amn is None else list(amn.as_tuple()),
            "n_features_in": int(self.n_features_in_),
            "n_outputs": int(self.n_outputs_),
            "y_1d": bool(self._y_1d),
        }

    @classmethod
    def from_record(cls, meta: dict, payload: bytes) -> IHDRRegressor:
        """The inverse of :meth:`to_record`; a payload of another layout is refused."""
        found = meta.get("payload_version", 1)  # files from before the field: layout 1
        if found != _core.IHDR_FORMAT_VERSION:
            raise persist.BrainFileError(
                f"the IHDR tree in this file has payload format version {found}; this Dav "
                f"reads version {_core.IHDR_FORMAT_VERSION} (retrain it, or use the Dav that "
                f"wrote it, {meta.get('dav_version', 'unknown')})"
            )
        amn = meta["amnesic"]
        model = cls(**meta["params"], amnesic=None if amn is None else Amnesic(*amn))
        model._core = _core.IhdrCore.from_bytes(payload)
        model.n_features_in_ = meta["n_features_in"]
        model.n_outputs_ = meta["n_outputs"]
        model._y_1d = meta["y_1d"]
        return model

    def save(self, path: str | os.PathLike[str]) -> None:
        """Writes the model atomically to ``path`` (format: :mod:`dav.persist`)."""
        check_is_fitted(self)
        persist.save(path, _KIND, *self.to_record())

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> IHDRRegressor:
        """Reads a model written by :meth:`save`; a damaged or foreign file raises ValueError."""
        meta, payload = persist.load(path, _KIND)
        try:
            return cls.from_record(meta, payload)
        except persist.BrainFileError as e:
            raise persist.BrainFileError(f"{os.fspath(path)}: {e}") from None
