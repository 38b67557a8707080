"""The sensory mapping of thesis 3.5.1 (Fig. 3.10) and its attention selection effector (3.3.2).

* :func:`masked`: the attended input x' = x (x) m of 3.3.2, an unattended element reading
  ``fill`` (0 in the thesis; the navigator fills with the mean reading, eq. 5.3).
* :class:`AttentionSelector`: a set of admissible masks (Fig. 3.2's attention squares), one of
  which an internal action selects (top-down).
* :class:`NearAttention`: a bottom-up selection, the elements below a threshold, smoothed (the
  navigator's attention of eq. 5.5 is one).
* :class:`DelayLine`: the time shifter of Fig. 3.10, which moves each frame one line on at
  every instant so that a receptive field can span several frames.
* :class:`SensoryMapping`: a staggered hierarchical mapping (SHM, thesis [127]): receptive
  fields at several positions and sizes of the input and time spans, each with its own CCIPCA
  filters developed from the stream; a field of a higher area covers several fields of the
  area below, so that its receptive field is larger. Its output is the filter responses of
  every field of every area (a near-complete representation, item 2 of 3.5.1), and its
  attention effector keeps the responses of the selected fields only.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from dav.learn.ccipca import CCIPCA


def masked(x, mask, fill=0.0) -> np.ndarray:
    """x (x) m, with ``fill`` (a scalar or one value per element) where m is 0."""
    x = np.asarray(x, dtype=np.float64)
    m = np.asarray(mask)
    if m.shape != x.shape:
        raise ValueError(f"a mask must have the input's shape {x.shape}, got {m.shape}")
    return np.where(m != 0, x, np.broadcast_to(np.asarray(fill, dtype=np.float64), x.shape))


class AttentionSelector:
    """Admissible masks over an input of ``dim`` elements, chosen by an internal action.

    ``masks`` are index sets; choice i attends the elements of mask i. The trivial masks of
    3.3.2 (nothing, everything) are masks like any other when wanted.
    """

    def __init__(self, dim: int, masks: Sequence[Sequence[int]]):
        if not masks:
            raise ValueError("an attention selector needs at least one admissible mask")
        self.dim = int(dim)
        self.masks = np.zeros((len(masks), self.dim), dtype=np.int8)
        for i, idx in enumerate(masks):
            idx = np.asarray(idx, dtype=np.int64)
            if idx.size and (idx.min() < 0 or idx.max() >= self.dim):
                raise ValueError(f"mask {i} names elements outside 0..{self.dim - 1}")
            self.masks[i, idx] = 1

    def __len__(self) -> int:
        return len(self.masks)

    def __call__(self, x, choice: int, fill=0.0) -> np.ndarray:
        if not 0 <= int(choice) < len(self):
            raise ValueError(f"attention choice {choice} is not one of 0..{len(self) - 1}")
        return masked(x, self.masks[int(choice)], fill)


class NearAttention:
    """Attends the elements below ``threshold`` (all when none is), the 0/1 vector smoothed by a
    flat ``window`` with rounding to the nearest integer; at the two ends the window holds
    only the elements that exist, and a tie (a mean of exactly 1/2, which only an end window
    can give) rounds up. One admissible choice: the selection is the input's own."""

    def __init__(self, threshold: float, window: int = 11):
        if not (np.isfinite(threshold) and threshold > 0):
            raise ValueError(f"the attention threshold T must be positive, got {threshold}")
        if window < 1 or window % 2 == 0:
            raise ValueError(f"the smoothing window must be a positive odd width, got {window}")
        self.threshold, self.window = float(threshold), int(window)

    def __len__(self) -> int:
        return 1

    def vector(self, x) -> np.ndarray:
        """The smoothed 0/1 attention vector of x."""
        r = np.asarray(x, dtype=np.float64)
        if r.ndim != 1 or not np.isfinite(r).all():
            raise ValueError(f"ranges must be a finite 1-D scan, got shape {r.shape}")
        near = r < self.threshold
        raw = near if near.any() else np.ones(len(r), dtype=bool)
        kernel = np.ones(self.window)
        total = np.convolve(raw.astype(np.float64), kernel, mode="same")
        count = np.convolve(np.ones(len(r)), kernel, mode="same")
        return np.floor(total / count + 0.5).astype(np.int8)

    def __call__(self, x, choice: int = 0, fill=None) -> np.ndarray:
        """x attended, unattended elements reading ``fill`` (by default the mean of x)."""
        x = np.asarray(x, dtype=np.float64)
        return masked(x, self.vector(x), x.mean() if fill is None else fill)


class DelayLine:
    """The last ``span`` frames, newest first, zeros before they have arrived."""

    def __init__(self, dim: int, span: int):
        if span < 1:
            raise ValueError(f"a delay line spans at least one frame, got {span}")
        self.dim = int(dim)
        self._frames: deque[np.ndarray] = deque([np.zeros(self.dim)] * int(span), maxlen=int(span))

    def shift(self, frame) -> np.ndarray:
        """Pushes a frame in (the oldest falls out) and returns the line, newest first."""
        f = np.asarray(frame, dtype=np.float64)
        if f.shape != (self.dim,):
            raise ValueError(f"a frame has {self.dim} elements, got shape {f.shape}")
        self._frames.appendleft(f)
        return self.line

    @property
    def line(self) -> np.ndarray:
        return np.stack(self._frames)


@dataclass(frozen=True)
class Area:
    """One area of the mapping: fields of ``size`` units of the area below (inputs for the
    first area) every ``stride`` units, over ``span`` frames, with ``components`` filters."""

    size: int
    stride: int
    span: int = 1
    components: int = 2


class SensoryMapping:
    """A staggered hierarchical mapping of a 1-D input (a scan, a flattened image row...).

    Each field of area 0 sees ``size`` neighbouring inputs over the last ``span`` frames; each
    field of area k sees ``size`` neighbouring fields of area k-1 (their responses, also over
    ``span`` frames). Every field develops ``components`` CCIPCA filters from what it sees.
    """

    def __init__(self, n_inputs: int, areas: Sequence[Area]):
        if not areas:
            raise ValueError("a sensory mapping needs at least one area")
        self.n_inputs, self.areas = int(n_inputs), tuple(areas)
        self.fields: list[list[np.ndarray]] = []  # per area: unit indices of each field
        self.filters: list[list[CCIPCA]] = []
        self.lines: list[DelayLine] = []
        units, width = self.n_inputs, 1  # units below, and the width of each
        for k, a in enumerate(self.areas):
            if a.size > units or a.size < 1 or a.stride < 1:
                raise ValueError(f"area {k}: fields of {a.size} units, stride {a.stride}, "
                                 f"over {units} units below")  # fmt: skip
            starts = range(0, units - a.size + 1, a.stride)
            self.fields.append([np.arange(s, s + a.size) for s in starts])
            self.filters.append(
                [CCIPCA(n_components=min(a.components, a.size * width * a.span)) for _ in starts]
            )
            self.lines.append(DelayLine(units * width, a.span))
            units, width = len(starts), a.components
        self._responses = [
            np.zeros(len(f) * a.components) for f, a in zip(self.fields, self.areas, strict=True)
        ]

    @property
    def n_outputs(self) -> int:
        return sum(len(r) for r in self._responses)

    def _inputs(self, k: int, line: np.ndarray, j: int) -> np.ndarray:
        """What field j of area k sees: its units' values over the span, as one vector."""
        width = 1 if k == 0 else self.areas[k - 1].components
        units = self.fields[k][j]
        cols = (units[:, None] * width + np.arange(width)).ravel()
        return line[:, cols].ravel()

    def _run(self, x, learn: bool) -> np.ndarray:
        below = np.asarray(x, dtype=np.float64)
        if below.shape != (self.n_inputs,) or not np.isfinite(below).all():
            raise ValueError(f"a sensory frame is {self.n_inputs} finite values, got {below.shape}")
        out = []
        for k, a in enumerate(self.areas):
            line = self.lines[k].shift(below) if learn else self._peek(k, below)
            resp = np.zeros((len(self.fields[k]), a.components))
            for j, pca in enumerate(self.filters[k]):
                u = self._inputs(k, line, j)
                if learn:
                    pca.learn_one(u)
                if hasattr(pca, "_core") and pca.n_samples_seen_ > 1:
                    resp[j, : pca.n_components] = pca.transform(u[None, :])[0]
            below = resp.ravel()
            out.append(below)
        self._responses = out
        return np.concatenate(out)

    def _peek(self, k: int, frame: np.ndarray) -> np.ndarray:
        line = self.lines[k].line.copy()
        line[1:], line[0] = line[:-1].copy(), frame
        return line

    def learn_one(self, x) -> np.ndarray:
        """Shifts a frame in, develops every field's filters, returns the responses."""
        return self._run(x, learn=True)

    def transform(self, x) -> np.ndarray:
        """The responses to a frame as if it came next, learning nothing."""
        return self._run(x, learn=False)

    def field_mask(self, area: int, fields: Sequence[int]) -> np.ndarray:
        """The 0/1 mask over the output that attends ``fields`` of ``area`` only."""
        if not 0 <= area < len(self.areas):
            raise ValueError(f"area {area} is not one of 0..{len(self.areas) - 1}")
        masks = [np.zeros(len(r), dtype=np.int8) for r in self._responses]
        c = self.areas[area].components
        for j in fields:
            if not 0 <= j < len(self.fields[area]):
                raise ValueError(f"area {area} has fields 0..{len(self.fields[area]) - 1}, not {j}")
            masks[area][j * c : (j + 1) * c] = 1
        return np.concatenate(masks)

    def receptive_field(self, area: int, field: int) -> np.ndarray:
        """The input elements field ``field`` of ``area`` sees, in the first area's terms."""
        units = self.fields[area][field]
        for k in range(area - 1, -1, -1):
            units = np.unique(np.concatenate([self.fields[k][u] for u in units]))
        return units
