"""The innate value system of thesis 3.5.5: q values on primed contexts, learned from rewards.

Every prototype of an IHDR tree (a primed context) carries a value q, zero until a reward
reaches it. The value system keeps the primed-context update queue of Fig. 3.9: the
prototypes matched in the last few mental cycles, newest last. A reward r (the "good" or
"bad" button) updates the newest with the amnesic rule

    q(l', n) = (n - 1 - mu(n)) / n * q(l', n - 1) + (1 + mu(n)) / n * (r + gamma V(p')),

and propagates back through the queue, each older prototype taking r = 0 and V(p') = the
value of the one that followed it. Updates happen when a reward arrives: applied with r = 0
on every cycle, as a literal reading would have it, the rule lets one press fade within a
few cycles.

Selection (Definition 3.5.1, eq. 4.3) picks the primed context with the best q; while the
values do not discriminate (the matched prototype is as good as any other), the tree's own
estimate stands, so an unrewarded value system changes nothing.

The system is the architecture's, not a learner's: a key is any hashable name of a primed
context (a prototype id of the reality mapping, a (mapping, id) pair, an entry of a
prototype's primed list), so one value system serves the reality and priming mappings alike.
Besides the teacher's good and bad it has innate rewards: ``innate`` weighs readings of
internal sensors (a collision, a bump) into a reward (:meth:`feel`), and ``judge`` gives the
innate value of a sensation, which a Type-4 agent applies to the sensation it primes. With
``bootstrap`` every cycle also moves the newest queued value towards gamma V(p') of what
followed it (one-step Q-learning, thesis [41]); without, values move only when a reward comes.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Hashable, Mapping, Sequence

import numpy as np

from dav.learn.amnesic import Amnesic
from dav.learn.ihdr import PrimedContext


class ValueSystem:
    """q values keyed by prototype id, with the update queue of thesis Fig. 3.9.

    Parameters
    ----------
    gamma : float
        Discount gamma in (0, 1) of the update rule.
    queue : int
        Length of the primed-context update queue (mental cycles a reward reaches back).
    amnesic : Amnesic or None
        mu(n) of the update rule; None takes ``Amnesic()``.
    innate : mapping of str to float or None
        Innate reward per unit reading of each internal sensor (e.g. ``{"collision": -1.0}``).
    judge : callable or None
        Innate value of a (primed) sensation vector; None values every sensation at 0.
    bootstrap : bool
        Also update on rewardless cycles (:meth:`propagate`).

    Examples
    --------
    >>> v = ValueSystem(gamma=0.5, queue=2)
    >>> v.observe(7); v.observe(8)
    >>> v.reward(-1.0)
    >>> v.value(8), v.value(7)
    (-1.0, -0.5)
    """

    def __init__(
        self,
        gamma: float = 0.9,
        queue: int = 5,
        amnesic: Amnesic | None = None,
        *,
        innate: Mapping[str, float] | None = None,
        judge: Callable[[np.ndarray], float] | None = None,
        bootstrap: bool = False,
    ):
        if not 0.0 < gamma < 1.0:
            raise ValueError(f"gamma must lie in (0, 1), got {gamma}")
        if int(queue) < 1:
            raise ValueError(f"queue must be at least 1, got {queue}")
        self.gamma = float(gamma)
        self.amnesic = amnesic or Amnesic()
        self.innate = {str(k): float(w) for k, w in (innate or {}).items()}
        self.judge, self.bootstrap = judge, bool(bootstrap)
        self.q: dict[Hashable, tuple[float, int]] = {}  # key -> (q, times updated)
        self._queue: deque[Hashable] = deque(maxlen=int(queue))
        self.rewards = 0

    def value(self, key: Hashable) -> float:
        return self.q.get(key, (0.0, 0))[0]

    def worth(self, key: Hashable, sensation=None) -> float:
        """q of a primed context plus the innate value of its primed sensation, if any."""
        innate = 0.0 if sensation is None or self.judge is None else self.judge(sensation)
        return self.value(key) + float(innate)

    @property
    def queued(self) -> list[Hashable]:
        """The update queue, oldest first."""
        return list(self._queue)

    def observe(self, key: Hashable) -> None:
        """Pushes this cycle's primed context into the update queue (step 12 of 3.5.6)."""
        if not self._queue or self._queue[-1] != key:
            self._queue.append(key)

    def _update(self, key: Hashable, target: float) -> None:
        q, n = self.q.get(key, (0.0, 0))
        n += 1
        mu = self.amnesic.mu(n)
        self.q[key] = ((n - 1 - mu) / n * q + (1 + mu) / n * target, n)

    def reward(self, r: float) -> None:
        """Applies a reward to the newest queued primed context and propagates it back."""
        r = float(r)
        if r != r or abs(r) == float("inf"):
            raise ValueError(f"a reward must be a finite number, got {r}")
        self.rewards += 1
        follower = None
        for key in reversed(self._queue):
            self._update(key, r if follower is None else self.gamma * self.value(follower))
            follower = key

    def feel(self, readings: Mapping[str, float]) -> float:
        """The innate reward of internal sensors' readings, applied when not zero (a bump is
        bad without a teacher). Unknown sensors are refused rather than ignored."""
        unknown = set(readings) - set(self.innate)
        if unknown:
            raise ValueError(f"no innate value for internal sensors {sorted(unknown)}")
        r = sum(self.innate[k] * float(v) for k, v in readings.items())
        if r:
            self.reward(r)
        return r

    def propagate(self, next_value: float) -> None:
        """One rewardless cycle with ``bootstrap``: the newest queued primed context moves
        towards gamma V(p'), ``next_value`` being the best value primed now."""
        if self.bootstrap and self._queue:
            self._update(self._queue[-1], self.gamma * float(next_value))

    def forget(self, proto: Hashable) -> None:
        """Drops a prototype's value (its stored action was replaced by an imposed one)."""
        self.q.pop(proto, None)

    def select(self, primed: Sequence[PrimedContext]) -> PrimedContext | None:
        """The primed context with the best q (eq. 4.3), or None when the matched one (the
        nearest, first) is already as good as any: then the tree's own estimate stands."""
        if not primed or not self.q:
            return None
        best = max(primed, key=lambda p: self.value(p.id))
        return best if self.value(best.id) > self.value(primed[0].id) else None

    # -- persistence ---------------------------------------------------------------------------

    def to_meta(self) -> dict:
        """The values as JSON (a tuple key as a list); ``judge`` is code and is not saved."""
        return {
            "gamma": self.gamma,
            "queue": self._queue.maxlen,
            "amnesic": list(self.amnesic.as_tuple()),
            "innate": self.innate,
            "bootstrap": self.bootstrap,
            "q": [[list(k) if isinstance(k, tuple) else k, q, n] for k, (q, n) in self.q.items()],
            "rewards": self.rewards,
        }

    @classmethod
    def from_meta(cls, meta: dict) -> ValueSystem:
        v = cls(
            meta["gamma"],
            meta["queue"],
            Amnesic(*meta["amnesic"]),
            innate=meta.get("innate"),
            bootstrap=meta.get("bootstrap", False),
        )
        v.q = {_key(k): (float(q), int(n)) for k, q, n in meta["q"]}
        v.rewards = int(meta["rewards"])
        return v


def _key(k) -> Hashable:
    """A saved key back as it was: a list was a tuple."""
    return tuple(_key(e) for e in k) if isinstance(k, list) else k
