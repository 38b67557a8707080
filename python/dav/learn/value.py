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
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence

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

    Examples
    --------
    >>> v = ValueSystem(gamma=0.5, queue=2)
    >>> v.observe(7); v.observe(8)
    >>> v.reward(-1.0)
    >>> v.value(8), v.value(7)
    (-1.0, -0.5)
    """

    def __init__(self, gamma: float = 0.9, queue: int = 5, amnesic: Amnesic | None = None):
        if not 0.0 < gamma < 1.0:
            raise ValueError(f"gamma must lie in (0, 1), got {gamma}")
        if int(queue) < 1:
            raise ValueError(f"queue must be at least 1, got {queue}")
        self.gamma = float(gamma)
        self.amnesic = amnesic or Amnesic()
        self.q: dict[int, tuple[float, int]] = {}  # id -> (q, times updated)
        self._queue: deque[int] = deque(maxlen=int(queue))
        self.rewards = 0

    def value(self, proto: int) -> float:
        return self.q.get(proto, (0.0, 0))[0]

    def observe(self, proto: int) -> None:
        """Pushes this cycle's matched prototype into the update queue (step 12 of 3.5.6)."""
        if not self._queue or self._queue[-1] != proto:
            self._queue.append(proto)

    def reward(self, r: float) -> None:
        """Applies a reward to the newest queued prototype and propagates it back."""
        r = float(r)
        if r != r or abs(r) == float("inf"):
            raise ValueError(f"a reward must be a finite number, got {r}")
        self.rewards += 1
        follower = None
        for proto in reversed(self._queue):
            target = r if follower is None else self.gamma * self.value(follower)
            q, n = self.q.get(proto, (0.0, 0))
            n += 1
            mu = self.amnesic.mu(n)
            self.q[proto] = ((n - 1 - mu) / n * q + (1 + mu) / n * target, n)
            follower = proto

    def forget(self, proto: int) -> None:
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
        return {
            "gamma": self.gamma,
            "queue": self._queue.maxlen,
            "amnesic": list(self.amnesic.as_tuple()),
            "q": [[k, q, n] for k, (q, n) in self.q.items()],
            "rewards": self.rewards,
        }

    @classmethod
    def from_meta(cls, meta: dict) -> ValueSystem:
        v = cls(meta["gamma"], meta["queue"], Amnesic(*meta["amnesic"]))
        v.q = {int(k): (float(q), int(n)) for k, q, n in meta["q"]}
        v.rewards = int(meta["rewards"])
        return v
