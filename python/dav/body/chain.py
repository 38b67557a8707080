"""Serial chains of revolute joints in Denavit-Hartenberg form (thesis 2.2, eqs. 2.9-2.11, 2.15).

A link is the standard D-H transform A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i):

    [cos th   -sin th cos al    sin th sin al    a cos th]
    [sin th    cos th cos al   -cos th sin al    a sin th]
    [  0          sin al            cos al           d   ]
    [  0            0                 0              1   ]

The printed eq. 2.9 has two typos in its first row: its (1, 3) entry reads sin al for
sin th sin al, and its (1, 4) entry a sin th for a cos th (the second row, and eq. 2.9's own
definitions of the parameters, fix both). T = A_1 ... A_n (eq. 2.10) is the end frame in the
chain's base frame; the geometric Jacobian (eq. 2.15 at the end frame) has the columns
[z_{k-1} x (o_n - o_{k-1}); z_{k-1}], linear velocity over angular, in the base frame.

>>> import math
>>> two = Chain("two", [Link("j1", 1.0, 0.0, 0.0), Link("j2", 1.0, 0.0, 0.0)])
>>> two.fkine([0.0, math.pi / 2])[:2, 3].round(6).tolist()
[1.0, 1.0]
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Link:
    """One D-H row: the joint that turns it, a (m), alpha (rad), d (m)."""

    joint: str
    a: float
    alpha: float
    d: float


def link_transform(theta, link: Link) -> np.ndarray:
    """A_i of the module docstring (theta may be complex: the dynamics differentiate through
    it by complex steps)."""
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = math.cos(link.alpha), math.sin(link.alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, link.a * ct],
            [st, ct * ca, -ct * sa, link.a * st],
            [0.0, sa, ca, link.d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


class Chain:
    """A serial chain: its links, each turned by a named joint, and the pose of its base frame
    in the frame it is mounted in (``base``, 4 x 4).

    Joint values are given in the order of :attr:`joints` or as a mapping from joint names
    (a name the chain does not have is an error; a joint left out is 0).
    """

    def __init__(self, name: str, links: Sequence[Link], base: np.ndarray | None = None):
        if not links:
            raise ValueError(f"chain {name!r} has no links")
        self.name = name
        self.links = tuple(links)
        self.base = np.eye(4) if base is None else np.asarray(base, dtype=np.float64)
        self.joints = tuple(link.joint for link in self.links)
        if len(set(self.joints)) != len(self.joints):
            raise ValueError(f"chain {name!r} turns a joint twice: {self.joints}")

    def __repr__(self) -> str:
        return f"Chain({self.name!r}, {len(self.links)} joints)"

    @property
    def n(self) -> int:
        return len(self.links)

    def values(self, q: Sequence[float] | Mapping[str, float]) -> np.ndarray:
        """The joint values as an array in the chain's order."""
        if isinstance(q, Mapping):
            unknown = set(q) - set(self.joints)
            if unknown:
                raise ValueError(
                    f"chain {self.name!r} has no joint {sorted(unknown)[0]!r}; "
                    f"its joints: {', '.join(self.joints)}"
                )
            q = [float(q.get(j, 0.0)) for j in self.joints]
        q = np.asarray(q, dtype=np.float64)
        if q.shape != (self.n,) or not np.isfinite(q).all():
            raise ValueError(
                f"chain {self.name!r} needs {self.n} finite joint values, got {q.tolist()}"
            )
        return q

    def frames(self, q) -> np.ndarray:
        """The base frame and every link's frame, (n + 1, 4, 4), in the mount's frame."""
        return self.frames_of(self.values(q))

    def frames_of(self, q: np.ndarray) -> np.ndarray:
        """:meth:`frames` for an array already checked, of floats or of complex numbers."""
        out = np.empty((self.n + 1, 4, 4), dtype=np.result_type(q, np.float64))
        out[0] = self.base
        for i, (theta, link) in enumerate(zip(q, self.links, strict=True)):
            out[i + 1] = out[i] @ link_transform(theta, link)
        return out

    def fkine(self, q) -> np.ndarray:
        """The end frame T (eqs. 2.10, 2.11), 4 x 4, metres."""
        return self.frames(q)[-1]

    def jacobian(self, q) -> np.ndarray:
        """The geometric Jacobian at the end frame, 6 x n (eq. 2.15), in the mount's frame."""
        f = self.frames(q)
        o_n = f[-1, :3, 3]
        z = f[:-1, :3, 2]
        o = f[:-1, :3, 3]
        return np.vstack([np.cross(z, o_n - o).T, z.T])
