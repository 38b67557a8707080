"""The priming mapping F of thesis 3.4.3: a second IHDR that primes the far future.

The reality mapping R predicts the next frame; F predicts the context ``horizon`` frames ahead
(10 in the thesis's example) from the same last context. It learns through a queue of the last
``horizon`` last contexts (the prototype updating queue of Fig. 3.9): when the context of frame
t arrives, the last context of frame t - horizon, at the head of the queue, learns it as its
far primed context. The alternative of 3.4.3, F fed by R's primed context, is the same class
given R's output as its input.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from dav.learn.ihdr import IHDRRegressor, PrimedContext


class PrimingMapping:
    """F: last context l(t) -> primed context of frame t + ``horizon``."""

    def __init__(self, horizon: int = 10, tree: IHDRRegressor | None = None):
        if int(horizon) < 1:
            raise ValueError(f"the priming horizon is at least one frame, got {horizon}")
        self.horizon = int(horizon)
        self.tree = tree if tree is not None else IHDRRegressor()
        self._queue: deque[np.ndarray] = deque(maxlen=self.horizon)
        self.learned = 0

    def learn(self, last_context, context) -> None:
        """The context of this frame arrives: the last context ``horizon`` frames ago learns
        it, and this frame's last context joins the queue."""
        context = np.asarray(context, dtype=np.float64)
        if len(self._queue) == self.horizon:
            self.tree.learn_one(self._queue[0], context)
            self.learned += 1
        self._queue.append(np.array(last_context, dtype=np.float64))

    def prime(self, last_context) -> np.ndarray | None:
        """The far primed context, or None before anything was learned."""
        return None if not self.learned else self.tree.predict_one(last_context)

    def retrieve(self, last_context, k: int = 5) -> list[PrimedContext]:
        return [] if not self.learned else self.tree.retrieve(last_context, k)
