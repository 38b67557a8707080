"""The motor mapping of thesis 3.5.4 (Figs. 3.18, 3.19): gating, subsumption, motor primitives.

* Gating: a primed action passes to its effector only with enough *action thrust*, "how
  consistently the action is issued". The thrust of effector j is the share of the primed
  contexts, weighted by nearness, whose action for j agrees (within ``width``) with the one
  chosen: a matched prototype whose neighbours all say the same is a consistent generator,
  one contradicted by them is not, and is held.
* Subsumption: among offers for one effector from sources of different priority, the highest
  priority that passed its gate wins (a higher, more integrating level over a lower one).
* Motor primitives: frequently practised action sequences (windows of ``window`` frames of all
  motors) span a low-dimensional subspace; CCIPCA finds it on line, a primitive is a point in
  it, and the mapping reconstructs the raw motor signals from it, working backwards like the
  sensory mapping.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from dav.learn.ccipca import CCIPCA


def thrust(action, primed_actions, distances, width) -> np.ndarray:
    """Per-effector action thrust in [0, 1] of ``action`` among the primed actions (rows),
    each weighted 1 / (1 + d / d_mean) by its distance d to the last context (scale-free, and
    an exact match does not silence its neighbours)."""
    a = np.asarray(action, dtype=np.float64)
    P = np.atleast_2d(np.asarray(primed_actions, dtype=np.float64))
    d = np.asarray(distances, dtype=np.float64)
    if P.shape[1:] != a.shape or len(d) != len(P):
        raise ValueError(
            f"{len(P)} primed actions of shape {P.shape[1:]} and {len(d)} distances "
            f"do not go with an action of shape {a.shape}"
        )
    scale = max(float(d.mean()), 1e-12)
    w = 1.0 / (1.0 + d / scale)
    agree = np.abs(P - a) <= np.broadcast_to(np.asarray(width, dtype=np.float64), a.shape)
    return (w[:, None] * agree).sum(axis=0) / w.sum()


@dataclass(frozen=True)
class Gate:
    """The gating system of Fig. 3.19: effector j releases only at thrust >= ``threshold``.

    ``width`` is the agreement tolerance per effector (one value or one per effector); a
    threshold of 0 releases everything (no gating)."""

    threshold: float = 0.5
    width: float | tuple[float, ...] = 0.1

    def __post_init__(self) -> None:
        if not 0.0 <= self.threshold <= 1.0:
            raise ValueError(f"a gate threshold is a thrust in [0, 1], got {self.threshold}")
        if np.any(np.asarray(self.width, dtype=np.float64) < 0):
            raise ValueError(f"agreement widths must not be negative, got {self.width}")

    def passes(self, action, primed_actions, distances) -> tuple[np.ndarray, np.ndarray]:
        """(released, thrust): which effectors pass, and the thrust of each."""
        t = thrust(action, primed_actions, distances, self.width)
        return t >= self.threshold, t


@dataclass(frozen=True)
class Offer:
    """An action offered to an effector by a source of some priority (higher wins)."""

    priority: int
    action: np.ndarray | None  # None: the source's gate held it
    source: str = ""


def subsume(offers: Sequence[Offer]) -> Offer | None:
    """The offer of the highest priority that carries an action (Fig. 3.19, right): a higher
    level subsumes a lower one, and a held higher offer leaves the lower one through. Equal
    priorities with different actions are refused: subsumption needs an order."""
    live = [o for o in offers if o.action is not None]
    if not live:
        return None
    top = max(o.priority for o in live)
    best = [o for o in live if o.priority == top]
    if any(not np.array_equal(best[0].action, o.action) for o in best[1:]):
        names = ", ".join(o.source or "?" for o in best)
        raise ValueError(f"sources {names} offer different actions at one priority {top}")
    return best[0]


class MotorPrimitives:
    """Motor primitives from practised action sequences (the attached block of Fig. 3.9).

    :meth:`practise` takes the raw motor frame of each cycle; every full window of the last
    ``window`` frames is a sample of CCIPCA. :meth:`encode` maps a window to its primitive (its
    ``n_components`` projections); :meth:`decode` reconstructs the raw signals of all motors
    over the window from a primitive.
    """

    def __init__(self, n_motors: int, window: int = 10, n_components: int = 3):
        if n_motors < 1 or window < 1:
            raise ValueError(f"need at least one motor and one frame, got {n_motors}, {window}")
        if not 1 <= n_components <= n_motors * window:
            raise ValueError(
                f"n_components must lie in [1, {n_motors * window}], got {n_components}"
            )
        self.n_motors, self.window = int(n_motors), int(window)
        self.pca = CCIPCA(n_components=int(n_components))
        self._frames: deque[np.ndarray] = deque(maxlen=self.window)

    def practise(self, frame) -> None:
        f = np.asarray(frame, dtype=np.float64)
        if f.shape != (self.n_motors,) or not np.isfinite(f).all():
            raise ValueError(f"a motor frame is {self.n_motors} finite values, got {f!r}")
        self._frames.append(f)
        if len(self._frames) == self.window:
            self.pca.learn_one(np.concatenate(self._frames))

    def _flat(self, sequence) -> np.ndarray:
        s = np.asarray(sequence, dtype=np.float64)
        if s.shape != (self.window, self.n_motors):
            raise ValueError(f"a sequence is ({self.window}, {self.n_motors}), got {s.shape}")
        return s.reshape(1, -1)

    def encode(self, sequence) -> np.ndarray:
        """The primitive of a (window, n_motors) action sequence."""
        return self.pca.transform(self._flat(sequence))[0]

    def decode(self, primitive) -> np.ndarray:
        """The raw (window, n_motors) motor signals a primitive stands for."""
        p = np.asarray(primitive, dtype=np.float64).reshape(1, -1)
        return self.pca.inverse_transform(p)[0].reshape(self.window, self.n_motors)

    def error(self, sequence) -> float:
        """RMS reconstruction error of a sequence through its primitive."""
        s = np.asarray(sequence, dtype=np.float64)
        return float(np.sqrt(np.mean((self.decode(self.encode(s)) - s) ** 2)))
