"""The learned navigator of thesis 5.4.1: y(t+1) = f(z(t), v(t), theta(t)) by an IHDR tree.

Each mental cycle: attention on the scan (eqs. 5.3-5.5), the context vector (eq. 5.1), then
either the teacher imposes an action, which trains the tree (AddPattern) and is executed, or
the tree's retrieved action is executed: the robot performs while it learns. Rewards reach the
innate value system (thesis 3.5.5), which can overrule the tree's estimate with a better
valued primed context.

The brain is a Type-3 sensorimotor system of the developmental architecture
(:mod:`dav.learn.sensorimotor`): its reality mapping R is the tree, V the value system, T the
bottom-up selection effector :class:`~dav.learn.sensory.NearAttention` on the scan, and M a
release gate of threshold 0 (every primed action is released). It learns
from imposed actions only (``self_training=False``): its own would teach it nothing.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np
from scipy.ndimage import minimum_filter1d
from sklearn.base import clone

from dav import __version__, persist
from dav.learn import IHDRRegressor, PrimedContext
from dav.learn.motor import Gate
from dav.learn.sensorimotor import SensorimotorSystem
from dav.learn.sensory import NearAttention
from dav.learn.value import ValueSystem
from dav.nav.attention import attend
from dav.nav.context import Context

_KIND = "NavigatorBrain"


def navigator_tree(**params) -> IHDRRegressor:
    """A navigator's IHDR tree: appendix A's subspaces (``relevance=False``), with which the
    chapter-5 experiments were run and their settings chosen; the subspaces that find the
    inputs that matter (issue 17) wait for those experiments to be re-run with them."""
    return IHDRRegressor(**({"relevance": False} | params))


@dataclass
class Brain:
    """What a navigator learns and saves: the tree, the context statistics, the attention
    threshold and the value system.

    The context statistics (the means and scatters of eq. 5.1, and r-bar of eq. 5.3) are
    estimated over the first ``settle`` samples and then held. A prototype is a context
    normalised by the statistics of the moment it was stored, so statistics that kept moving
    would carry every stored prototype away from the contexts it stands for (the ablation is in
    ``docs/experiments/attention.md``). While the statistics settle,
    the brain keeps its samples and rebuilds its tree from them with every new one (a few
    milliseconds), so it performs while it learns from the first sample on.

    With a ``reach`` the brain senses no reading beyond it (a longer one reads ``reach``).
    With ``widen`` = k > 0 each reading reads the nearest of the 2k + 1 beams around it (an
    erosion of the scan, a departure from eq. 5.1): roughly how far the body could drive along
    the beam, as in a configuration space, so a gap the body cannot pass reads closed and
    contexts differ by where the body can go rather than by where the laser's points fall.
    """

    tree: IHDRRegressor = field(default_factory=navigator_tree)
    context: Context = field(default_factory=Context)
    attention: float | None = 2.0  # T of eq. 5.5 (metres); None feeds the raw scan
    samples: int = 0
    values: ValueSystem = field(default_factory=ValueSystem)
    settle: int = 300  # samples over which the context statistics are estimated
    early: list = field(default_factory=list, repr=False)  # (ranges, a, v, theta, y) till settled
    reach: float | None = None  # readings beyond it read ``reach`` (m); None: as measured
    widen: int = 0  # beams either side of a reading that it reads the nearest of

    def __post_init__(self) -> None:
        if self.reach is not None and not (math.isfinite(self.reach) and self.reach > 0):
            raise ValueError(f"a brain's reach must be a positive distance, got {self.reach}")
        if isinstance(self.widen, bool) or not isinstance(self.widen, int) or self.widen < 0:
            raise ValueError(f"a brain's widen is a count of beams >= 0, got {self.widen!r}")
        n = len(self.context.range_mean)
        self.mind = SensorimotorSystem(
            n + 3,
            2,
            reality=self.tree,
            values=self.values,
            attention=None if self.attention is None else NearAttention(self.attention),
            gate=Gate(threshold=0.0),
            self_training=False,
        )

    @classmethod
    def for_teaching(cls, loop: bool = False) -> Brain:
        """An empty brain for on-line teaching: imposed actions replace the stored ones of
        similar contexts (thesis 4.3.1).

        On a loop (wall following, thesis 4.3.1) there is no heading in the context; attention
        T = 4 m, so that the wall ahead is seen before the turn, and the velocity part weighs
        0.2, or the tree copies its last action and misses turns (the settings' measurements
        are in ``docs/experiments/wall-following.md``).
        """
        if not loop:
            return cls(tree=navigator_tree(replace_outputs=True))
        context = Context(weights={"v": 0.2, "theta": 0.0})
        return cls(tree=navigator_tree(replace_outputs=True), context=context, attention=4.0)

    def features(self, ranges: np.ndarray, velocity, heading: float):
        """(x, z, a): the context vector, the post-attentional scan and the attention vector.
        ``velocity`` is (v, omega); ``heading`` the planned heading in the robot frame."""
        return self._features(self._reached(ranges), velocity, heading)

    def _features(self, ranges: np.ndarray, velocity, heading: float):
        """:meth:`features` of a scan already as the brain senses it (:meth:`_reached`)."""
        if self.attention is None:
            z, a = ranges, np.ones(len(ranges), dtype=np.int8)
        else:
            mean = self.context.range_mean if self.context.parts["r"].n else None
            z, a = attend(ranges, self.attention, mean)
        v = np.asarray(velocity, dtype=np.float64)
        return self.context.vector(z, v, heading), z, a

    def _reached(self, ranges) -> np.ndarray:
        """The scan as the brain senses it: validated, cut at ``reach`` and widened."""
        ranges = np.asarray(ranges, dtype=np.float64)
        expected = self.context.range_mean.shape
        if ranges.shape != expected:
            raise ValueError(f"a scan must have shape {expected}, got {ranges.shape}")
        if self.reach is not None:
            ranges = np.minimum(ranges, self.reach)
        if self.widen:
            ranges = minimum_filter1d(ranges, 2 * self.widen + 1, mode="nearest")
        return ranges

    def act(self, x: np.ndarray) -> np.ndarray | None:
        """The retrieved action (v, omega) for a context, or None before anything was
        learned."""
        if self.samples == 0:
            return None
        return self.mind.reality.predict_one(x)

    def predict_one(self, ranges: np.ndarray, velocity, heading: float) -> np.ndarray | None:
        """The action (v, omega) for a raw scan, the current (v, omega) and a heading: the
        learned policy in one call (the counterpart of :meth:`learn_one`)."""
        return self.act(self.features(ranges, velocity, heading)[0])

    def primed(self, x: np.ndarray, k: int = 5) -> list[PrimedContext]:
        """The k primed contexts of a context vector, nearest first (none before anything was
        learned)."""
        return self.tree.retrieve(x, k) if self.samples else []

    def decide(self, x: np.ndarray, k: int = 5) -> tuple[np.ndarray | None, list[PrimedContext]]:
        """The action the value system chooses (eq. 4.3) and the k primed contexts it chose
        from, nearest first; the nearest is queued for the rewards to come."""
        if self.samples == 0:
            return None, []
        chosen, primed = self.mind.decide(x, k)
        return chosen.action, primed

    def reward(self, r: float) -> None:
        """A reward (good > 0, bad < 0) for what the robot did last (thesis 3.5.5)."""
        self.values.reward(r)

    @property
    def settled(self) -> bool:
        """Whether the context statistics are held (``settle`` samples were learned)."""
        return self.samples >= self.settle

    def learn_one(self, ranges: np.ndarray, velocity, heading: float, action) -> None:
        """AddPattern with an imposed action for the raw scan ``ranges``. Until the brain has
        settled, the context statistics learn the sample first and the tree is rebuilt from
        every sample so far. The value of the prototype that now holds the imposed action
        starts afresh."""
        ranges = self._reached(ranges)
        velocity = np.asarray(velocity, dtype=np.float64)
        action = np.asarray(action, dtype=np.float64)
        x, z, a = self._features(ranges, velocity, heading)
        if np.shape(action) != (2,) or not np.isfinite(action).all():
            raise ValueError(f"an action is a finite (v, omega), got {action!r}")
        if self.settled:
            self.tree.learn_one(x, action)
        else:
            self.context.update(z, velocity, heading)
            self.early.append((ranges, a, velocity, float(heading), action))
            x = self._rebuild()
        self.samples += 1
        if self.values.q:
            self.values.forget(self.tree.retrieve(x, 1)[0].id)

    def _rebuild(self) -> np.ndarray:
        """A new tree from the samples kept while settling, with the statistics of now; returns
        the newest sample's context. The attention vectors do not depend on the statistics
        (eq. 5.5), only the means that fill the unattended readings do (eq. 5.3)."""
        R, A, V, H, Y = (np.array(column) for column in zip(*self.early, strict=True))
        Z = np.where(A == 1, R, self.context.range_mean) if self.attention is not None else R
        X = self.context.vectors(Z, V, H)
        self.tree = self.mind.reality = clone(self.tree).fit(X, Y)
        if len(self.early) >= self.settle:
            self.early = []
        return X[-1]

    def ranges_of(self, x: np.ndarray) -> np.ndarray:
        """The range image (metres) of a context vector: eq. 5.1 undone for its scan part."""
        return self.context.ranges_of(x)

    # -- persistence ---------------------------------------------------------------------------

    def save(self, path: str | os.PathLike[str]) -> None:
        """Writes the brain atomically (format: :mod:`dav.persist`)."""
        if self.samples == 0:
            raise ValueError("an untrained brain has nothing to save")
        tree_meta, payload = self.tree.to_record()
        parts = {
            k: {"mean": p.mean.tolist(), "trace": p.trace, "n": p.n}
            for k, p in self.context.parts.items()
        }
        meta = {
            "dav_version": __version__,
            "tree": tree_meta,
            "context": parts,
            "attention": self.attention,
            "samples": self.samples,
            "values": self.values.to_meta(),
            "weights": self.context.weights,
            "nearness": self.context.nearness,
            "settle": self.settle,
            "reach": self.reach,
            "widen": self.widen,
            "early": [
                [r.tolist(), a.tolist(), v.tolist(), h, y.tolist()] for r, a, v, h, y in self.early
            ],
        }
        persist.save(path, _KIND, meta, payload)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Brain:
        meta, payload = persist.load(path, _KIND)
        try:
            tree = IHDRRegressor.from_record(meta["tree"], payload)
        except persist.BrainFileError as e:
            raise persist.BrainFileError(f"{os.fspath(path)}: {e}") from None
        n_ranges = len(meta["context"]["r"]["mean"])
        context = Context(n_ranges, weights=meta.get("weights"), nearness=meta.get("nearness", 0.0))
        for k, p in meta["context"].items():
            part = context.parts[k]
            part.mean, part.trace, part.n = np.array(p["mean"]), float(p["trace"]), int(p["n"])
        values = ValueSystem.from_meta(meta["values"]) if "values" in meta else ValueSystem()
        early = [
            (np.array(r), np.array(a, dtype=np.int8), np.array(v), float(h), np.array(y))
            for r, a, v, h, y in meta.get("early", [])
        ]
        return cls(
            tree,
            context,
            meta["attention"],
            int(meta["samples"]),
            values,
            meta.get("settle", 0),
            early,
            meta.get("reach"),
            meta.get("widen", 0),
        )
