"""Lagrange-Euler dynamics of a tree of links (thesis 2.3, eqs. 2.13-2.18), computed by the
Rust core (``dav_core::body::tree``).

    D(q) q'' + C(q, q') q' + g(q) = tau                                       (2.18)

D(q) = sum_i m_i Jv_i^T Jv_i + Jw_i^T R_i I_i R_i^T Jw_i (eq. 2.16), with the Jacobians of each
link's centre of mass of eq. 2.15; g(q) = dP/dq, the gradient of the potential energy
P = -sum_i m_i g0 . r_ci; C(q, q') = sum_i m_i Jv_i^T Jv_i' + Jw_i^T I_i Jw_i' +
Jw_i^T S(w_i) I_i Jw_i, a factorisation for which D' - 2C is skew-symmetric (as for the
Christoffel symbols' C; both give the same C q'). The inverse dynamics take the recursive
Newton-Euler road, O(n), to the same torques.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from dav.body.chain import Tree, core_of

GRAVITY = (0.0, 0.0, -9.81)  # m/s^2, along the base frame's -z


@dataclass(frozen=True)
class LinkInertia:
    """A link's mass (kg), centre of mass in the link's frame i (m) and inertia tensor about
    that centre, in frame i (kg m^2)."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray

    def __post_init__(self) -> None:
        com, inertia = np.asarray(self.com, float), np.asarray(self.inertia, float)
        if inertia.shape == (3,):
            inertia = np.diag(inertia)
        object.__setattr__(self, "com", com)
        object.__setattr__(self, "inertia", inertia)
        if not (np.isfinite(self.mass) and self.mass >= 0):
            raise ValueError(f"a link's mass must be finite and >= 0, got {self.mass}")
        if com.shape != (3,) or inertia.shape != (3, 3):
            raise ValueError("a link's centre of mass is 3 numbers, its inertia 3 or 3 x 3")
        if not np.allclose(inertia, inertia.T) or np.linalg.eigvalsh(inertia).min() < 0:
            raise ValueError("a link's inertia tensor must be symmetric positive semi-definite")


class Dynamics:
    """The dynamic model of a tree (or chain) with one :class:`LinkInertia` per link."""

    def __init__(self, tree: Tree, links: Sequence[LinkInertia], gravity=GRAVITY):
        if len(links) != tree.n:
            raise ValueError(f"{tree.name!r} has {tree.n} links, got {len(links)}")
        self.tree, self.links = tree, tuple(links)
        self.gravity = np.asarray(gravity, dtype=np.float64)
        self._core = core_of(tree, self.links, self.gravity)
        self._mass = np.array([k.mass for k in self.links])
        self._com = np.array([k.com for k in self.links])

    @property
    def n(self) -> int:
        return self.tree.n

    def inertia(self, q) -> np.ndarray:
        """D(q), n x n (eq. 2.16)."""
        return self._core.mass_matrix(self.tree.raw(q))

    def coriolis(self, q, qd) -> np.ndarray:
        """C(q, q'), n x n (module docstring)."""
        return self._core.coriolis(self.tree.raw(q), self.tree.raw(qd))

    def gravity_torques(self, q) -> np.ndarray:
        """g(q): the torques that hold the tree still against gravity."""
        return self._core.gravity_torques(self.tree.raw(q))

    def terms(self, q, qd) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(D, C, g) at (q, q') in one call."""
        return self._core.terms(self.tree.raw(q), self.tree.raw(qd))

    def potential(self, q) -> float:
        """P(q) = -sum_i m_i g0 . r_ci, zero at the root frame's origin."""
        f = self.tree.link_frames(q)
        r_c = f[:, :3, 3] + np.einsum("iab,ib->ia", f[:, :3, :3], self._com)
        return float(-np.einsum("i,a,ia->", self._mass, self.gravity, r_c))

    def kinetic(self, q, qd) -> float:
        """K = 1/2 q'^T D(q) q' (eq. 2.16)."""
        qd = self.tree.values(qd)
        return float(0.5 * qd @ self.inertia(q) @ qd)

    def inverse(self, q, qd, qdd) -> np.ndarray:
        """tau = D q'' + C q' + g (eq. 2.18), by recursive Newton-Euler."""
        t = self.tree
        return self._core.inverse_dynamics(t.raw(q), t.raw(qd), t.raw(qdd))

    def forward(self, q, qd, tau) -> np.ndarray:
        """q'' = D^-1 (tau - C q' - g)."""
        rhs = self.tree.values(tau) - self.inverse(q, qd, np.zeros(self.n))
        return np.linalg.solve(self.inertia(q), rhs)
