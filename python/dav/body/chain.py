"""Trees and serial chains of revolute joints in Denavit-Hartenberg form (thesis 2.2, eqs.
2.9-2.11, 2.15), computed by the Rust core (``dav_core::body::tree``).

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

A :class:`Tree` hangs each link from a parent link (or from its root frame) through a fixed
mount: Dav's upper body, where both arms and the neck hang from the torso. A :class:`Chain` is
the tree of one branch, from its base frame.

>>> import math
>>> two = Chain("two", [Link("j1", 1.0, 0.0, 0.0), Link("j2", 1.0, 0.0, 0.0)])
>>> two.fkine([0.0, math.pi / 2])[:2, 3].round(6).tolist()
[1.0, 1.0]
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from dav._core import BodyTreeCore


@dataclass(frozen=True)
class Link:
    """One D-H row: the joint that turns it, a (m), alpha (rad), d (m)."""

    joint: str
    a: float
    alpha: float
    d: float


def fixed_part(link: Link) -> np.ndarray:
    """Tz(d) Tx(a) Rx(alpha): the part of A_i that does not turn with the joint."""
    ca, sa = np.cos(link.alpha), np.sin(link.alpha)
    return np.array(
        [[1.0, 0.0, 0.0, link.a], [0.0, ca, -sa, 0.0], [0.0, sa, ca, link.d], [0, 0, 0, 1.0]]
    )


def core_of(tree: Tree, inertias=None, gravity=(0.0, 0.0, 0.0)) -> BodyTreeCore:
    """The Rust model of a tree's geometry with one inertia (mass, com, 3 x 3 tensor) a link
    (massless links without them)."""
    n = tree.n
    if inertias is None:
        mass, com, tensor = np.zeros(n), np.zeros((n, 3)), np.zeros((n, 9))
    else:
        mass = np.array([k.mass for k in inertias], dtype=np.float64)
        com = np.array([k.com for k in inertias], dtype=np.float64)
        tensor = np.array([k.inertia for k in inertias], dtype=np.float64).reshape(n, 9)
    return BodyTreeCore(
        list(tree.parents),
        np.ascontiguousarray(tree.mounts.reshape(n, 16)),
        np.array([[k.a, k.alpha, k.d] for k in tree.links], dtype=np.float64),
        mass,
        com,
        tensor,
        tuple(float(g) for g in gravity),
    )


class Tree:
    """Links turned by named joints, each hanging from ``parents[i]`` (an earlier link, or -1
    for the root frame) through the fixed 4 x 4 ``mounts[i]`` (identity when not given).

    Joint values are given in the order of :attr:`joints` or as a mapping from joint names
    (a name the tree does not have is an error; a joint left out is 0).
    """

    def __init__(self, name: str, links: Sequence[Link], parents: Sequence[int], mounts=None):
        if not links:
            raise ValueError(f"{name!r} has no links")
        self.name = name
        self.links = tuple(links)
        self.joints = tuple(link.joint for link in self.links)
        if len(set(self.joints)) != len(self.joints):
            raise ValueError(f"{name!r} turns a joint twice: {self.joints}")
        if len(parents) != len(self.links):
            raise ValueError(f"{name!r} needs a parent a link, got {len(parents)}")
        self.parents = tuple(int(p) for p in parents)
        n = len(self.links)
        self.mounts = (
            np.tile(np.eye(4), (n, 1, 1))
            if mounts is None
            else np.array(mounts, dtype=np.float64).reshape(n, 4, 4)
        )
        self._core = core_of(self)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r}, {self.n} joints)"

    @property
    def n(self) -> int:
        return len(self.links)

    def values(self, q: Sequence[float] | Mapping[str, float]) -> np.ndarray:
        """The joint values as an array in the tree's order."""
        if isinstance(q, Mapping):
            unknown = set(q) - set(self.joints)
            if unknown:
                raise ValueError(
                    f"{self.name!r} has no joint {sorted(unknown)[0]!r}; "
                    f"its joints: {', '.join(self.joints)}"
                )
            q = [float(q.get(j, 0.0)) for j in self.joints]
        q = np.asarray(q, dtype=np.float64)
        if q.shape != (self.n,) or not np.isfinite(q).all():
            raise ValueError(f"{self.name!r} needs {self.n} finite joint values, got {q.tolist()}")
        return q

    def raw(self, q) -> np.ndarray:
        """:meth:`values` for the Rust core, which checks an array's length and finiteness
        itself (a microsecond saved a call)."""
        if type(q) is np.ndarray and q.dtype == np.float64 and q.ndim == 1:
            return q
        return self.values(q)

    def link_frames(self, q) -> np.ndarray:
        """Every link's frame, (n, 4, 4), in the root frame."""
        return self._core.frames(self.raw(q))[1]

    def link(self, name: str) -> int:
        """The index of the link a joint turns."""
        if name not in self.joints:
            raise ValueError(f"{self.name!r} has no joint {name!r}")
        return self.joints.index(name)

    def fkine_jacobian(self, q, link: int = -1) -> tuple[np.ndarray, np.ndarray]:
        """(the link's frame 4 x 4, the geometric Jacobian 6 x n of its origin) in one pass;
        the last link by default."""
        return self._core.fkine_jacobian(self.raw(q), range(self.n)[link])


class Chain(Tree):
    """A serial chain: its links, each turned by a named joint, and the pose of its base frame
    in the frame it is mounted in (``base``, 4 x 4)."""

    def __init__(self, name: str, links: Sequence[Link], base: np.ndarray | None = None):
        self.base = np.eye(4) if base is None else np.asarray(base, dtype=np.float64)
        n = len(links)
        super().__init__(name, links, range(-1, n - 1), [self.base] + [np.eye(4)] * (n - 1))

    def frames(self, q) -> np.ndarray:
        """The base frame and every link's frame, (n + 1, 4, 4), in the mount's frame."""
        return np.concatenate([self.base[None], self.link_frames(q)])

    def fkine(self, q) -> np.ndarray:
        """The end frame T (eqs. 2.10, 2.11), 4 x 4, metres."""
        return self.fkine_jacobian(q)[0]

    def jacobian(self, q) -> np.ndarray:
        """The geometric Jacobian at the end frame, 6 x n (eq. 2.15), in the mount's frame."""
        return self.fkine_jacobian(q)[1]
